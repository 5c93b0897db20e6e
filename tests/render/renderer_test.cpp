// The headless renderer against an independent oracle: a ray cast through the same OBJ meshes
// placed by the model's forward kinematics.
#include "hrisim/render/renderer.h"

#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/snapshot.h"

namespace hrisim::render {
namespace {

const std::string kAssets = HRISIM_ASSETS_DIR;
const std::string kOutputDir = HRISIM_TEST_OUTPUT_DIR;

struct Triangle {
  Eigen::Vector3d a, b, c;
};

// Triangles of a simple OBJ (v / f lines), in its own frame.
std::vector<Triangle> ReadObj(const std::string& path) {
  std::ifstream in(path);
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Triangle> triangles;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      Eigen::Vector3d v;
      s >> v.x() >> v.y() >> v.z();
      vertices.push_back(v);
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string token;
      while (s >> token) idx.push_back(std::stoi(token.substr(0, token.find('/'))) - 1);
      for (size_t k = 1; k + 1 < idx.size(); ++k) {
        triangles.push_back({vertices[static_cast<size_t>(idx[0])],
                             vertices[static_cast<size_t>(idx[k])],
                             vertices[static_cast<size_t>(idx[k + 1])]});
      }
    }
  }
  return triangles;
}

struct OracleHit {
  int link = -2;  // -1 base, 0..6
  Eigen::Vector3d point;
};

// The robot's visual meshes in the world at given link poses; first hit of a ray.
class Oracle {
 public:
  explicit Oracle(const std::array<Eigen::Isometry3d, control::kDof>& poses) {
    Add(-1, Eigen::Isometry3d::Identity(), "base_link.obj");
    for (int i = 0; i < control::kDof; ++i) {
      Add(i, poses[static_cast<size_t>(i)], "link_" + std::to_string(i + 1) + ".obj");
    }
    Add(6, poses[6], "tool.obj");  // fixed to link_7 with an identity origin
  }
  std::optional<OracleHit> Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const {
    double best = std::numeric_limits<double>::infinity();
    OracleHit hit;
    for (const auto& [link, t] : triangles_) {
      const Eigen::Vector3d e1 = t.b - t.a, e2 = t.c - t.a, p = dir.cross(e2);
      const double det = e1.dot(p);
      if (std::abs(det) < 1e-14) continue;
      const Eigen::Vector3d s = origin - t.a;
      const double u = s.dot(p) / det;
      if (u < 0 || u > 1) continue;
      const Eigen::Vector3d q = s.cross(e1);
      const double v = dir.dot(q) / det;
      if (v < 0 || u + v > 1) continue;
      const double d = e2.dot(q) / det;
      if (d > 1e-9 && d < best) {
        best = d;
        hit = {link, origin + d * dir};
      }
    }
    if (!std::isfinite(best)) return std::nullopt;
    return hit;
  }

 private:
  void Add(int link, const Eigen::Isometry3d& pose, const std::string& file) {
    for (const Triangle& t : ReadObj(kAssets + "/lwr4/meshes/" + file)) {
      triangles_.push_back({link, {pose * t.a, pose * t.b, pose * t.c}});
    }
  }
  std::vector<std::pair<int, Triangle>> triangles_;
};

// A minimal PNG writer (stored deflate blocks), for looking at test pictures.
void WritePng(const std::string& path, const std::vector<unsigned char>& rgb, int w, int h) {
  auto crc = [](const std::string& data) {
    unsigned c = 0xffffffffu;
    for (unsigned char byte : data) {
      c ^= byte;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
  };
  auto be32 = [](unsigned v) {
    return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                       static_cast<char>(v >> 8), static_cast<char>(v)};
  };
  std::string raw;
  for (int y = 0; y < h; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(rgb.data()) + static_cast<size_t>(y) * w * 3,
               static_cast<size_t>(w) * 3);
  }
  std::string z = "\x78\x01";
  unsigned a = 1, b = 0;
  for (unsigned char byte : raw) a = (a + byte) % 65521, b = (b + a) % 65521;
  for (size_t pos = 0; pos < raw.size(); pos += 65535) {
    const size_t n = std::min<size_t>(65535, raw.size() - pos);
    z.push_back(pos + n == raw.size() ? '\1' : '\0');
    z.push_back(static_cast<char>(n & 0xff)), z.push_back(static_cast<char>(n >> 8));
    z.push_back(static_cast<char>(~n & 0xff)), z.push_back(static_cast<char>((~n >> 8) & 0xff));
    z.append(raw, pos, n);
  }
  z += be32((b << 16) | a);
  std::string png = "\x89PNG\r\n\x1a\n";
  auto chunk = [&](const std::string& type, const std::string& data) {
    png += be32(static_cast<unsigned>(data.size())) + type + data + be32(crc(type + data));
  };
  chunk("IHDR", be32(static_cast<unsigned>(w)) + be32(static_cast<unsigned>(h)) +
                    std::string("\x08\x02\x00\x00\x00", 5));
  chunk("IDAT", z);
  chunk("IEND", "");
  std::ofstream(path, std::ios::binary) << png;
}

class RendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    renderer_ = Renderer::Create(RenderOptions{}, &error).release();
    if (renderer_ == nullptr) skip_reason_ = new std::string(error);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    renderer_ = nullptr;
  }
  void SetUp() override {
    if (renderer_ == nullptr) {
      if (std::getenv("HRISIM_REQUIRE_RENDER") != nullptr) FAIL() << *skip_reason_;
      GTEST_SKIP() << "no renderer: " << *skip_reason_;
    }
    model_ = std::make_unique<control::RobotModel>(
        control::RobotModel::FromUrdfFile(kAssets + "/lwr4/lwr4.urdf"));
    control::ModelData data;
    control::Vector7 q;
    q << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0;
    control::ForwardKinematics(*model_, data, q);
    auto scenario = std::make_shared<hri::Scenario>();
    scenario->scene.table = true;
    physics::ObstacleDesc box;
    box.name = "box";
    box.shape = physics::ObstacleShape::kBox;
    box.size = Eigen::Vector3d(0.08, 0.08, 0.16);
    box.position = Eigen::Vector3d(0.55, 0.35, 0.08);
    scenario->scene.obstacles.push_back(box);
    snapshot_.sequence = 42;
    snapshot_.sim_time = 1.25;
    snapshot_.q = q;
    snapshot_.link_poses = data.link_pose_world;
    snapshot_.tool_pose = data.tip_pose_world;
    snapshot_.scene = scenario;
    renderer_->ClearTrace();
  }

  // Pixel of a world point (must lie inside the picture).
  std::array<int, 2> PixelOf(const Eigen::Vector3d& world, const Camera& camera) const {
    const Eigen::Vector2d p = renderer_->Project(world, camera);
    EXPECT_TRUE(p.x() >= 0 && p.x() < renderer_->width() && p.y() >= 0 &&
                p.y() < renderer_->height())
        << p.transpose();
    return {static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y()))};
  }

  static std::array<int, 3> Rgb(const std::vector<unsigned char>& rgb, int x, int y) {
    const size_t i = (static_cast<size_t>(y) * 640 + static_cast<size_t>(x)) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }

  // The pixel's ray from the eye, as the renderer's Pick unprojects it (pixel centre).
  static Eigen::Vector3d RayThrough(const Camera& camera, const Eigen::Vector3d& world) {
    return (world - camera.Eye()).normalized();
  }

  // Pick at the projection of `world` agrees with the oracle's first hit along that ray.
  void ExpectPickMatchesOracle(const Eigen::Vector3d& world, const Camera& camera,
                               int expected_link, const char* what) {
    SCOPED_TRACE(what);
    renderer_->Draw(snapshot_, camera);
    const auto [x, y] = PixelOf(world, camera);
    const PickResult pick = renderer_->Pick(x, y);
    const Oracle oracle(snapshot_.link_poses);
    const std::optional<OracleHit> expected = oracle.Cast(camera.Eye(), RayThrough(camera, world));
    ASSERT_TRUE(expected.has_value());
    EXPECT_EQ(expected->link, expected_link);
    ASSERT_TRUE(pick.hit) << "pixel " << x << "," << y;
    EXPECT_EQ(pick.link_index, expected->link);
    EXPECT_LT((pick.point_world - expected->point).norm(), 0.02)
        << "pick " << pick.point_world.transpose() << " oracle " << expected->point.transpose();
    if (pick.link_index >= 0) {
      const Eigen::Vector3d back =
          snapshot_.link_poses[static_cast<size_t>(pick.link_index)] * pick.point_link;
      EXPECT_LT((back - pick.point_world).norm(), 1e-9);
    }
    std::vector<unsigned char> rgb;
    renderer_->ReadRgb(rgb);
    const auto c = Rgb(rgb, x, y);
    const auto bg = Rgb(rgb, 2, 2);
    EXPECT_GT(std::abs(c[0] - bg[0]) + std::abs(c[1] - bg[1]) + std::abs(c[2] - bg[2]), 60);
  }

  static Renderer* renderer_;
  static std::string* skip_reason_;
  std::unique_ptr<control::RobotModel> model_;
  hri::Snapshot snapshot_;
};

Renderer* RendererTest::renderer_ = nullptr;
std::string* RendererTest::skip_reason_ = nullptr;

Camera FrontLeft() {  // from -y, where link_4's housing faces the camera
  Camera camera;
  camera.target = Eigen::Vector3d(0.4, 0.0, 0.3);
  camera.distance = 2.0;
  camera.azimuth = -0.6;
  camera.elevation = 0.45;
  return camera;
}

Camera FrontRight() {  // from +y, where link_3's housing faces the camera
  Camera camera = FrontLeft();
  camera.azimuth = 0.6;
  return camera;
}

TEST_F(RendererTest, DescribesItsContext) {
  EXPECT_FALSE(renderer_->gl_description().empty());
  std::cout << "renderer: " << renderer_->gl_description() << "\n";
}

TEST_F(RendererTest, ToolTipAndElbowAreRobotPixelsWhereKinematicsPutsThem) {
  const Eigen::Vector3d tool_point = snapshot_.tool_pose * Eigen::Vector3d(0, 0, -0.01);
  const Eigen::Vector3d elbow = snapshot_.link_poses[3].translation();
  for (const Camera& camera : {Camera{}, FrontLeft(), FrontRight()}) {
    ExpectPickMatchesOracle(tool_point, camera, 6, "tool tip");
  }
  ExpectPickMatchesOracle(elbow, FrontRight(), 2, "elbow from +y: link_3's housing in front");
  ExpectPickMatchesOracle(elbow, FrontLeft(), 3, "elbow from -y: link_4");
}

TEST_F(RendererTest, ElbowPickGivesLink4AndItsSurfacePoint) {
  const Camera camera = FrontLeft();
  renderer_->Draw(snapshot_, camera);
  const auto [x, y] = PixelOf(snapshot_.link_poses[3].translation(), camera);
  const PickResult pick = renderer_->Pick(x, y);
  ASSERT_TRUE(pick.hit);
  EXPECT_EQ(pick.link_index, 3);
  // Link_4's housing: a cylinder of radius 0.06 along y from y = -0.094 to 0 (link frame); seen
  // through its axis from -y, the point lies on its end disk or on its side.
  const Eigen::Vector3d p = pick.point_link;
  const double radial = std::hypot(p.x(), p.z());
  const double to_disk = std::abs(p.y() + 0.094) + std::max(0.0, radial - 0.06);
  const double to_side = std::abs(radial - 0.06);
  EXPECT_LT(std::min(to_disk, to_side), 0.02) << p.transpose();
}

TEST_F(RendererTest, BackgroundTableAndObstacle) {
  const Camera camera = FrontRight();
  renderer_->Draw(snapshot_, camera);
  EXPECT_FALSE(renderer_->Pick(2, 2).hit);
  EXPECT_FALSE(renderer_->Pick(-1, 10).hit);
  EXPECT_FALSE(renderer_->Pick(640, 10).hit);
  // The table top in front of the robot, and the box obstacle's top face.
  const auto [tx, ty] = PixelOf(Eigen::Vector3d(0.9, -0.4, 0.0), camera);
  const PickResult table = renderer_->Pick(tx, ty);
  ASSERT_TRUE(table.hit);
  EXPECT_EQ(table.link_index, -2);
  EXPECT_NEAR(table.point_world.z(), 0.0, 0.01);
  const auto [bx, by] = PixelOf(Eigen::Vector3d(0.55, 0.35, 0.16), camera);
  const PickResult box = renderer_->Pick(bx, by);
  ASSERT_TRUE(box.hit);
  EXPECT_EQ(box.link_index, -2);
  EXPECT_NEAR(box.point_world.z(), 0.16, 0.01);
  // The base, picked through its side facing the camera.
  const Eigen::Vector3d base_side =
      Eigen::Vector3d(std::cos(0.6), std::sin(0.6), 0) * 0.081 + Eigen::Vector3d(0, 0, 0.05);
  const auto [sx, sy] = PixelOf(base_side, camera);
  const PickResult base = renderer_->Pick(sx, sy);
  ASSERT_TRUE(base.hit);
  EXPECT_EQ(base.link_index, -1);
  EXPECT_LT((base.point_world - base_side).norm(), 0.02);
}

TEST_F(RendererTest, PushDrawsAnArrowAlongItsForce) {
  const Camera camera = FrontLeft();
  std::vector<unsigned char> without, with;
  renderer_->Draw(snapshot_, camera);
  renderer_->ReadRgb(without);
  hri::PushView push;
  push.link_index = 3;
  push.point_world = snapshot_.link_poses[3].translation() + Eigen::Vector3d(0, 0, 0.06);
  push.force_world = Eigen::Vector3d(0, 0, -40);  // 40 N down: a 0.4 m arrow (capped)
  snapshot_.pushes.push_back(push);
  renderer_->Draw(snapshot_, camera);
  renderer_->ReadRgb(with);
  const Eigen::Vector3d tail = push.point_world + Eigen::Vector3d(0, 0, 0.4);
  int changed = 0, red = 0, samples = 0;
  for (double s = 0.05; s < 0.85; s += 0.05, ++samples) {  // along the shaft
    const auto [x, y] = PixelOf(tail + s * (push.point_world - tail), camera);
    const auto a = Rgb(without, x, y), b = Rgb(with, x, y);
    changed += std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 60;
    red += b[0] > 100 && b[0] > 3 * b[1] && b[0] > 3 * b[2];
    EXPECT_FALSE(renderer_->Pick(x, y).hit);  // arrows are not pickable
  }
  EXPECT_GE(changed, samples - 1);
  EXPECT_GE(red, samples - 1);
  // Away from the arrow nothing changed.
  const auto [fx, fy] = PixelOf(Eigen::Vector3d(0.9, -0.4, 0.0), camera);
  EXPECT_EQ(Rgb(without, fx, fy), Rgb(with, fx, fy));
}

TEST_F(RendererTest, JpegDecodesToTheRightSizeAndSavesAPicture) {
  // A short motion for the trace, a push, the default camera: the picture to look at.
  control::ModelData data;
  for (int k = 0; k <= 20; ++k) {
    control::Vector7 q = snapshot_.q;
    q[0] = 0.02 * k;
    control::ForwardKinematics(*model_, data, q);
    snapshot_.sim_time = 0.1 * k;
    snapshot_.tool_pose = data.tip_pose_world;
    snapshot_.link_poses = data.link_pose_world;
    renderer_->Draw(snapshot_, Camera{});
  }
  hri::PushView push;
  push.link_index = 3;
  push.point_world =
      snapshot_.link_poses[3] * Eigen::Vector3d(0, 0, 0.12) + Eigen::Vector3d(0, -0.06, 0);
  push.force_world = Eigen::Vector3d(0, 25, 0);
  snapshot_.pushes = {push};
  renderer_->Draw(snapshot_, Camera{});
  const Frame frame = renderer_->EncodeJpeg();
  EXPECT_EQ(frame.sequence, 42u);
  EXPECT_DOUBLE_EQ(frame.sim_time, 2.0);
  ASSERT_GT(frame.jpeg.size(), 1000u);
  EXPECT_LT(frame.jpeg.size(), 200000u);

  tjhandle handle = tjInitDecompress();
  ASSERT_NE(handle, nullptr);
  int w = 0, h = 0, subsampling = 0, colourspace = 0;
  ASSERT_EQ(tjDecompressHeader3(handle, frame.jpeg.data(), frame.jpeg.size(), &w, &h, &subsampling,
                                &colourspace),
            0);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  EXPECT_EQ(subsampling, TJSAMP_420);
  std::vector<unsigned char> decoded(static_cast<size_t>(w) * h * 3);
  ASSERT_EQ(tjDecompress2(handle, frame.jpeg.data(), frame.jpeg.size(), decoded.data(), w, 0, h,
                          TJPF_RGB, 0),
            0);
  tjDestroy(handle);
  std::vector<unsigned char> rgb;
  renderer_->ReadRgb(rgb);
  ASSERT_EQ(rgb.size(), decoded.size());
  double error = 0;
  for (size_t i = 0; i < rgb.size(); ++i) error += std::abs(rgb[i] - decoded[i]);
  EXPECT_LT(error / static_cast<double>(rgb.size()), 6.0) << "JPEG upside down or wrong";

  std::filesystem::create_directories(kOutputDir);
  std::ofstream(kOutputDir + "/render.jpg", std::ios::binary)
      .write(reinterpret_cast<const char*>(frame.jpeg.data()),
             static_cast<std::streamsize>(frame.jpeg.size()));
  WritePng(kOutputDir + "/render.png", decoded, 640, 480);  // what the JPEG holds
  renderer_->Draw(snapshot_, FrontLeft());
  renderer_->ReadRgb(rgb);
  WritePng(kOutputDir + "/render_front_left.png", rgb, 640, 480);
  std::cout << "wrote " << kOutputDir << "/render.jpg (" << frame.jpeg.size() << " bytes), "
            << renderer_->last_triangle_count() << " triangles\n";
}

// The demo's layout: a renderer created, used and destroyed on its own thread, while another
// renderer lives on this one; then a second renderer on this thread (contexts switch per call).
TEST_F(RendererTest, RenderersOnTheirOwnThreadsAndSideBySide) {
  Frame frame;
  std::string error;
  std::thread worker([&] {
    RenderOptions options;
    options.width = 320;
    options.height = 240;
    auto own = Renderer::Create(options, &error);
    if (!own) return;
    own->Draw(snapshot_, Camera{});
    frame = own->EncodeJpeg();
  });
  worker.join();
  ASSERT_TRUE(error.empty()) << error;
  EXPECT_EQ(frame.width, 320);
  EXPECT_GT(frame.jpeg.size(), 1000u);

  auto second = Renderer::Create(RenderOptions{}, &error);
  ASSERT_NE(second, nullptr) << error;
  const Camera camera = FrontLeft();
  second->Draw(snapshot_, Camera{});
  renderer_->Draw(snapshot_, camera);
  const auto [x, y] = PixelOf(snapshot_.link_poses[3].translation(), camera);
  EXPECT_EQ(renderer_->Pick(x, y).link_index, 3);
  EXPECT_GT(second->EncodeJpeg().jpeg.size(), 1000u);
  EXPECT_EQ(renderer_->Pick(x, y).link_index, 3);
}

TEST_F(RendererTest, ProjectMatchesTheCameraGeometry) {
  const Camera camera;
  const Eigen::Vector2d centre = renderer_->Project(camera.target, camera);
  EXPECT_NEAR(centre.x(), 320.0, 1e-6);
  EXPECT_NEAR(centre.y(), 240.0, 1e-6);
  // A point above the target appears above the centre (y grows downwards).
  EXPECT_LT(renderer_->Project(camera.target + Eigen::Vector3d(0, 0, 0.1), camera).y(), 240.0);
}

}  // namespace
}  // namespace hrisim::render
