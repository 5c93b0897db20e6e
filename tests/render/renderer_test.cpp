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

#include "hrisim/control/robot_description.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/scene_adapter/render_scene.h"
#include "render_skip.h"

namespace hrisim::render {
namespace {

const std::string kAssets = HRISIM_ASSETS_DIR;
const std::string kOutputDir = HRISIM_TEST_OUTPUT_DIR;

using view::Camera;
using view::kMaxPictureHeight;
using view::kMinPictureWidth;

// The shipped arm's description, read once.
std::shared_ptr<const control::RobotDescription> Lwr4() {
  static const auto robot = std::make_shared<const control::RobotDescription>(
      control::RobotDescription::FromUrdfFile(kAssets + "/lwr4/lwr4.urdf"));
  return robot;
}

// The default options with the shipped arm.
RenderOptions Lwr4Options() {
  RenderOptions options;
  options.robot = Lwr4();
  return options;
}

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
    renderer_ = Renderer::Create(Lwr4Options(), &error).release();
    if (renderer_ == nullptr) skip_reason_ = new std::string(error);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    renderer_ = nullptr;
  }
  void SetUp() override {
    if (renderer_ == nullptr) {
      if (std::getenv("HRISIM_REQUIRE_RENDER") != nullptr) FAIL() << *skip_reason_;
      if (!hrisim::testing::NoEglDisplay(*skip_reason_))
        FAIL() << "the renderer failed: " << *skip_reason_;
      GTEST_SKIP() << "no EGL display: " << *skip_reason_;
    }
    model_ = std::make_unique<control::RobotModel>(
        control::RobotModel::FromUrdfFile(kAssets + "/lwr4/lwr4.urdf"));
    control::ModelData data;
    control::Vector7 q;
    q << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0;
    control::ForwardKinematics(*model_, data, q);
    hri::Scene statics;  // the table and a box, as a scenario gives them
    statics.table = true;
    physics::ObstacleDesc box;
    box.name = "box";
    box.shape = physics::ObstacleShape::kBox;
    box.size = Eigen::Vector3d(0.08, 0.08, 0.16);
    box.position = Eigen::Vector3d(0.55, 0.35, 0.08);
    statics.obstacles.push_back(box);
    q_ = q;
    scene_.sequence = 42;
    scene_.time = 1.25;
    scene_.link_poses = data.link_pose_world;
    scene_.tool_pose = data.tip_pose_world;
    scene_.statics = scene_adapter::MakeStaticScene(statics);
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
    renderer_->Draw(scene_, camera);
    const auto [x, y] = PixelOf(world, camera);
    const PickResult pick = renderer_->Pick(x, y);
    const Oracle oracle(scene_.link_poses);
    const std::optional<OracleHit> expected = oracle.Cast(camera.Eye(), RayThrough(camera, world));
    ASSERT_TRUE(expected.has_value());
    EXPECT_EQ(expected->link, expected_link);
    ASSERT_TRUE(pick.hit) << "pixel " << x << "," << y;
    EXPECT_EQ(pick.link_index, expected->link);
    EXPECT_LT((pick.point_world - expected->point).norm(), 0.02)
        << "pick " << pick.point_world.transpose() << " oracle " << expected->point.transpose();
    if (pick.link_index >= 0) {
      const Eigen::Vector3d back =
          scene_.link_poses[static_cast<size_t>(pick.link_index)] * pick.point_link;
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
  control::Vector7 q_;
  Scene scene_;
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
  const Eigen::Vector3d tool_point = scene_.tool_pose * Eigen::Vector3d(0, 0, -0.01);
  const Eigen::Vector3d elbow = scene_.link_poses[3].translation();
  for (const Camera& camera : {Camera{}, FrontLeft(), FrontRight()}) {
    ExpectPickMatchesOracle(tool_point, camera, 6, "tool tip");
  }
  ExpectPickMatchesOracle(elbow, FrontRight(), 2, "elbow from +y: link_3's housing in front");
  ExpectPickMatchesOracle(elbow, FrontLeft(), 3, "elbow from -y: link_4");
}

TEST_F(RendererTest, ElbowPickGivesLink4AndItsSurfacePoint) {
  const Camera camera = FrontLeft();
  renderer_->Draw(scene_, camera);
  const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), camera);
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
  renderer_->Draw(scene_, camera);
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
  renderer_->Draw(scene_, camera);
  renderer_->ReadRgb(without);
  SceneArrow push;
  push.point = scene_.link_poses[3].translation() + Eigen::Vector3d(0, 0, 0.06);
  push.force = Eigen::Vector3d(0, 0, -40);  // 40 N down: a 0.4 m arrow (capped)
  scene_.arrows.push_back(push);
  renderer_->Draw(scene_, camera);
  renderer_->ReadRgb(with);
  const Eigen::Vector3d tail = push.point + Eigen::Vector3d(0, 0, 0.4);
  int changed = 0, red = 0, samples = 0;
  for (double s = 0.05; s < 0.85; s += 0.05, ++samples) {  // along the shaft
    const auto [x, y] = PixelOf(tail + s * (push.point - tail), camera);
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
  // A short motion for the tool's path, a push, the default camera: the picture to look at.
  control::ModelData data;
  for (int k = 0; k <= 20; ++k) {
    control::Vector7 q = q_;
    q[0] = 0.02 * k;
    control::ForwardKinematics(*model_, data, q);
    scene_.time = 0.1 * k;
    scene_.tool_pose = data.tip_pose_world;
    scene_.link_poses = data.link_pose_world;
    scene_.path.push_back(data.tip_pose_world.translation());
    renderer_->Draw(scene_, Camera{});
  }
  SceneArrow push;
  push.point = scene_.link_poses[3] * Eigen::Vector3d(0, 0, 0.12) + Eigen::Vector3d(0, -0.06, 0);
  push.force = Eigen::Vector3d(0, 25, 0);
  scene_.arrows = {push};
  renderer_->Draw(scene_, Camera{});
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
  renderer_->Draw(scene_, FrontLeft());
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
    RenderOptions options = Lwr4Options();
    options.width = 320;
    options.height = 240;
    auto own = Renderer::Create(options, &error);
    if (!own) return;
    own->Draw(scene_, Camera{});
    frame = own->EncodeJpeg();
  });
  worker.join();
  ASSERT_TRUE(error.empty()) << error;
  EXPECT_EQ(frame.width, 320);
  EXPECT_GT(frame.jpeg.size(), 1000u);

  auto second = Renderer::Create(Lwr4Options(), &error);
  ASSERT_NE(second, nullptr) << error;
  const Camera camera = FrontLeft();
  second->Draw(scene_, Camera{});
  renderer_->Draw(scene_, camera);
  const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), camera);
  EXPECT_EQ(renderer_->Pick(x, y).link_index, 3);
  EXPECT_GT(second->EncodeJpeg().jpeg.size(), 1000u);
  EXPECT_EQ(renderer_->Pick(x, y).link_index, 3);
}

// A renderer of its own with `options`; nullptr (and a test failure) when it cannot be made.
std::unique_ptr<Renderer> MakeRenderer(const RenderOptions& options) {
  std::string error;
  auto renderer = Renderer::Create(options, &error);
  EXPECT_NE(renderer, nullptr) << error;
  return renderer;
}

// Only the robot and the scene: no grid, frames or ghost (and the scenes here have no path).
RenderOptions Plain() {
  RenderOptions options = Lwr4Options();
  options.grid = false;
  options.frames = false;
  options.ghost = false;
  return options;
}

// Mean of R, G and B over the 3 x 3 pixels around (x, y) of a width-wide picture.
double Brightness(const std::vector<unsigned char>& rgb, int width, int x, int y) {
  double sum = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const size_t i = (static_cast<size_t>(y + dy) * width + static_cast<size_t>(x + dx)) * 3;
      sum += rgb[i] + rgb[i + 1] + rgb[i + 2];
    }
  }
  return sum / 27.0;
}

// Distance (m) from the ray origin + t * dir (t >= 0) to the segment a-b, sampled finely.
double RayToSegment(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                    const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 50; ++k) {
    const Eigen::Vector3d q = a + (b - a) * (k / 50.0);
    const double t = std::max(0.0, (q - origin).dot(dir));
    best = std::min(best, (origin + t * dir - q).norm());
  }
  return best;
}

// For each shipped scenario at its initial pose, seen by the default camera: the table point
// where the shadow of link_4's origin falls (along the light direction) is a visible table pixel,
// darker than a table pixel whose view of the light no link or obstacle comes near; without
// shadows the two are about equally bright.
TEST_F(RendererTest, ElbowShadowFallsOnTheTableWhereTheDefaultCameraSeesIt) {
  RenderOptions shadowed = Plain();
  RenderOptions unshadowed = Plain();
  unshadowed.shadows = false;
  auto with = MakeRenderer(shadowed), without = MakeRenderer(unshadowed);
  ASSERT_TRUE(with && without);
  const Eigen::Vector3d light = shadowed.light_direction.normalized();
  const Camera camera;
  for (const std::string name : {"case1", "ideal_tracking"}) {
    SCOPED_TRACE(name);
    auto scenario = std::make_shared<hri::Scenario>(
        hri::LoadScenarioFile(kAssets + "/scenarios/" + name + ".yaml"));
    ASSERT_TRUE(scenario->scene.table);
    control::ModelData data;
    control::ForwardKinematics(*model_, data, scenario->robot.initial_q);
    Scene snapshot;  // what scene_adapter makes of the scenario at its start
    snapshot.link_poses = data.link_pose_world;
    snapshot.tool_pose = data.tip_pose_world;
    snapshot.statics = scene_adapter::MakeStaticScene(scenario->scene);

    const Eigen::Vector3d elbow = data.link_pose_world[3].translation();
    ASSERT_GT(elbow.z(), 0.2);
    const Eigen::Vector3d shadow = elbow - (elbow.z() / light.z()) * light;
    std::cout << name << " elbow " << elbow.transpose() << " shadow " << shadow.transpose()
              << " px " << with->Project(shadow, camera).transpose() << "\n";
    // A table point whose path towards the light passes no link and no obstacle.
    std::vector<Eigen::Vector3d> chain = {Eigen::Vector3d::Zero()};
    for (const Eigen::Isometry3d& pose : data.link_pose_world) chain.push_back(pose.translation());
    chain.push_back(data.tip_pose_world.translation());
    std::optional<Eigen::Vector3d> bright;
    for (const Eigen::Vector3d& candidate :
         {Eigen::Vector3d(0.8, -0.5, 0), Eigen::Vector3d(0.2, -0.55, 0),
          Eigen::Vector3d(0.9, 0.2, 0), Eigen::Vector3d(-0.2, 0.4, 0)}) {
      const Eigen::Vector2d pixel = with->Project(candidate, camera);
      bool clear = pixel.x() > 10 && pixel.x() < 630 && pixel.y() > 10 && pixel.y() < 470;
      for (size_t k = 0; k + 1 < chain.size(); ++k) {
        clear = clear && RayToSegment(candidate, light, chain[k], chain[k + 1]) > 0.25;
      }
      for (const physics::ObstacleDesc& o : scenario->scene.obstacles) {
        clear = clear && RayToSegment(candidate, light, o.position, o.position) > 0.25;
      }
      if (clear) {
        bright = candidate;
        break;
      }
    }
    ASSERT_TRUE(bright.has_value());

    std::vector<unsigned char> rgb_with, rgb_without;
    with->Draw(snapshot, camera);
    with->ReadRgb(rgb_with);
    without->Draw(snapshot, camera);
    without->ReadRgb(rgb_without);
    WritePng(kOutputDir + "/shadow_" + name + ".png", rgb_with, 640, 480);
    const auto [sx, sy] = PixelOf(shadow, camera);
    const auto [bx, by] = PixelOf(*bright, camera);
    for (const auto& [x, y] : {std::pair{sx, sy}, std::pair{bx, by}}) {
      const PickResult pick = with->Pick(x, y);  // the table, not an arm in front of it
      ASSERT_TRUE(pick.hit) << x << "," << y;
      EXPECT_EQ(pick.link_index, -2);
      EXPECT_NEAR(pick.point_world.z(), 0.0, 0.01);
    }
    const double dark_on = Brightness(rgb_with, 640, sx, sy);
    const double bright_on = Brightness(rgb_with, 640, bx, by);
    const double dark_off = Brightness(rgb_without, 640, sx, sy);
    const double bright_off = Brightness(rgb_without, 640, bx, by);
    EXPECT_LT(dark_on, bright_on - 30) << "shadow pixel " << sx << "," << sy;
    EXPECT_NEAR(dark_off, bright_off, 8.0);
    EXPECT_NEAR(bright_on, bright_off, 8.0);  // the lit table is the same either way
  }
}

// Fraction of the arm's silhouette crossings (rows and columns, both ways, background to at least
// four arm pixels) whose first two arm pixels include one of intermediate colour: between the
// background and the arm colour four pixels in, 15..85 % of the way.
double MixedEdgeFraction(const std::vector<unsigned char>& rgb, int w, int h) {
  const std::array<int, 3> bg = {rgb[0], rgb[1], rgb[2]};
  auto at = [&](int x, int y) {
    const size_t i = (static_cast<size_t>(y) * w + static_cast<size_t>(x)) * 3;
    return std::array<int, 3>{rgb[i], rgb[i + 1], rgb[i + 2]};
  };
  int crossings = 0, mixed = 0;
  auto scan = [&](int n, auto pixel) {
    for (int i = 1; i + 4 < n; ++i) {
      if (pixel(i - 1) != bg || pixel(i) == bg) continue;
      bool solid = true;
      for (int k = 1; k <= 4; ++k) solid = solid && pixel(i + k) != bg;
      const std::array<int, 3> arm = pixel(i + 4);
      double span = 0;
      for (int c = 0; c < 3; ++c) span += (arm[c] - bg[c]) * (arm[c] - bg[c]);
      if (!solid || span < 60.0 * 60.0) continue;
      ++crossings;
      bool between = false;
      for (int k = 0; k <= 1; ++k) {
        const std::array<int, 3> p = pixel(i + k);
        double t = 0;
        for (int c = 0; c < 3; ++c) t += (p[c] - bg[c]) * (arm[c] - bg[c]);
        t /= span;
        between = between || (t > 0.15 && t < 0.85);
      }
      mixed += between;
    }
  };
  for (int y = 0; y < h; ++y) {
    scan(w, [&](int i) { return at(i, y); });
    scan(w, [&](int i) { return at(w - 1 - i, y); });
  }
  for (int x = 0; x < w; ++x) {
    scan(h, [&](int i) { return at(x, i); });
    scan(h, [&](int i) { return at(x, h - 1 - i); });
  }
  EXPECT_GT(crossings, 200);
  return crossings > 0 ? static_cast<double>(mixed) / crossings : 0.0;
}

TEST_F(RendererTest, MultisamplingSmoothsTheArmsSilhouette) {
  RenderOptions aliased = Plain(), smoothed = Plain();
  aliased.samples = 1;
  aliased.fxaa = false;
  smoothed.samples = 4;
  aliased.shadows = smoothed.shadows = false;
  auto one = MakeRenderer(aliased), four = MakeRenderer(smoothed);
  ASSERT_TRUE(one && four);
  EXPECT_EQ(one->samples(), 1);
  EXPECT_GT(four->samples(), 1);
  scene_.statics = std::make_shared<StaticScene>();  // the arm against the background only
  std::vector<unsigned char> rgb_one, rgb_four;
  one->Draw(scene_, FrontLeft());
  one->ReadRgb(rgb_one);
  four->Draw(scene_, FrontLeft());
  four->ReadRgb(rgb_four);
  WritePng(kOutputDir + "/edges_1x.png", rgb_one, 640, 480);
  WritePng(kOutputDir + "/edges_4x.png", rgb_four, 640, 480);
  const double f1 = MixedEdgeFraction(rgb_one, 640, 480);
  const double f4 = MixedEdgeFraction(rgb_four, 640, 480);
  std::cout << "silhouette crossings with intermediate colour: 1 sample " << f1 << ", "
            << four->samples() << " samples " << f4 << "\n";
  EXPECT_GT(f4, 0.5);
  EXPECT_GT(f4, f1 + 0.3);
  // Picking reads one sample per pixel: the elbow is still link_4.
  const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), FrontLeft());
  EXPECT_EQ(four->Pick(x, y).link_index, 3);
  EXPECT_EQ(one->Pick(x, y).link_index, 3);
}

// The FXAA pass (the default with 1 sample) blends the silhouette's edge pixels as 4 samples do,
// and picking still reads the unsmoothed IDs.
TEST_F(RendererTest, TheFxaaPassSmoothsTheArmsSilhouette) {
  RenderOptions aliased = Plain(), smoothed = Plain();
  aliased.fxaa = false;
  ASSERT_EQ(smoothed.samples, 1);
  ASSERT_TRUE(smoothed.fxaa);
  aliased.shadows = smoothed.shadows = false;
  auto one = MakeRenderer(aliased), fxaa = MakeRenderer(smoothed);
  ASSERT_TRUE(one && fxaa);
  scene_.statics = std::make_shared<StaticScene>();  // the arm against the background only
  std::vector<unsigned char> rgb_one, rgb_fxaa;
  one->Draw(scene_, FrontLeft());
  one->ReadRgb(rgb_one);
  fxaa->Draw(scene_, FrontLeft());
  fxaa->ReadRgb(rgb_fxaa);
  WritePng(kOutputDir + "/edges_fxaa.png", rgb_fxaa, 640, 480);
  const double f1 = MixedEdgeFraction(rgb_one, 640, 480);
  const double fx = MixedEdgeFraction(rgb_fxaa, 640, 480);
  std::cout << "silhouette crossings with intermediate colour: 1 sample " << f1 << ", FXAA " << fx
            << "\n";
  EXPECT_GT(fx, 0.5);
  EXPECT_GT(fx, f1 + 0.3);
  const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), FrontLeft());
  EXPECT_EQ(fxaa->Pick(x, y).link_index, 3);
}

// The default picture (1 sample, FXAA, planar shadows, the static part cached) against the 4-sample
// picture with the shadow map, case 1 at 1280 x 720: they differ little on average (same lighting;
// edges and the arm's shading of itself differ), the elbow's shadow is as dark on the table in
// both, and a picture drawn from the cache is one drawn without it but for a few edge pixels.
TEST_F(RendererTest, TheDefaultPictureMatchesTheFourSamplePicture) {
  RenderOptions multisampled = Lwr4Options(), cheap = Lwr4Options(), uncached = Lwr4Options();
  for (RenderOptions* o : {&multisampled, &cheap, &uncached}) {
    o->width = 1280;
    o->height = 720;
  }
  multisampled.samples = 4;
  multisampled.shadow_method = RenderOptions::ShadowMethod::kMap;
  uncached.cache_static = false;
  auto a = MakeRenderer(multisampled), b = MakeRenderer(cheap), c = MakeRenderer(uncached);
  ASSERT_TRUE(a && b && c);
  ASSERT_EQ(a->samples(), 4);
  auto scenario =
      std::make_shared<hri::Scenario>(hri::LoadScenarioFile(kAssets + "/scenarios/case1.yaml"));
  control::ModelData data;
  control::ForwardKinematics(*model_, data, scenario->robot.initial_q);
  Scene scene;
  scene.link_poses = data.link_pose_world;
  scene.tool_pose = data.tip_pose_world;
  scene.ghost = Eigen::Isometry3d(Eigen::Translation3d(0, 0.03, 0)) * data.tip_pose_world;
  scene.statics = scene_adapter::MakeStaticScene(scenario->scene);
  const Camera camera;
  std::vector<unsigned char> rgb_a, rgb_b, rgb_c;
  a->Draw(scene, camera);
  a->ReadRgb(rgb_a);
  b->Draw(scene, camera);  // fills the cache
  b->Draw(scene, camera);  // from the cache
  b->ReadRgb(rgb_b);
  c->Draw(scene, camera);
  c->ReadRgb(rgb_c);
  WritePng(kOutputDir + "/picture_msaa4_map.png", rgb_a, 1280, 720);
  WritePng(kOutputDir + "/picture_fxaa_planar.png", rgb_b, 1280, 720);
  double diff = 0, cache_diff = 0;
  for (size_t i = 0; i < rgb_a.size(); ++i) {
    diff += std::abs(rgb_a[i] - rgb_b[i]);
    cache_diff += std::abs(rgb_b[i] - rgb_c[i]);
  }
  diff /= static_cast<double>(rgb_a.size());
  cache_diff /= static_cast<double>(rgb_a.size());
  const Eigen::Vector3d light = multisampled.light_direction.normalized();
  const Eigen::Vector3d elbow = data.link_pose_world[3].translation();
  const Eigen::Vector2d px = a->Project(elbow - (elbow.z() / light.z()) * light, camera);
  const int sx = static_cast<int>(px.x()), sy = static_cast<int>(px.y());
  const double dark_a = Brightness(rgb_a, 1280, sx, sy), dark_b = Brightness(rgb_b, 1280, sx, sy);
  std::cout << "mean |4 samples + map - default| " << diff << " levels; elbow shadow " << dark_a
            << " vs " << dark_b << "; cached vs drawn: mean " << cache_diff << " levels\n";
  EXPECT_LT(diff, 3.0);  // of 255 a channel; a shifted or missing table, arm or shadow: 10+
  EXPECT_NEAR(dark_a, dark_b, 12.0);
  EXPECT_LT(cache_diff, 0.5);  // the static part smoothed once on its own: a few edge pixels
  // Picking from the cached picture finds the table and the elbow.
  EXPECT_EQ(b->Pick(sx, sy).link_index, -2);
  EXPECT_TRUE(b->Pick(sx, sy).hit);
  const Eigen::Vector2d pe = b->Project(elbow, camera);
  EXPECT_EQ(b->Pick(static_cast<int>(pe.x()), static_cast<int>(pe.y())).link_index, 3);
}

// The static cache under MSAA (a multisampled cache copied into the multisampled target) and after
// a camera change: the same picture as drawing everything each frame, and picks that follow.
TEST_F(RendererTest, TheStaticCacheFollowsTheCameraWithMultisampling) {
  for (const int samples : {1, 4}) {
    SCOPED_TRACE(samples);
    RenderOptions cached = Lwr4Options(), drawn = Lwr4Options();
    cached.samples = drawn.samples = samples;
    drawn.cache_static = false;
    auto a = MakeRenderer(cached), b = MakeRenderer(drawn);
    ASSERT_TRUE(a && b);
    std::vector<unsigned char> rgb_a, rgb_b;
    for (const Camera& camera : {Camera{}, FrontLeft(), FrontLeft(), Camera{}}) {
      a->Draw(scene_, camera);
      a->ReadRgb(rgb_a);
      b->Draw(scene_, camera);
      b->ReadRgb(rgb_b);
      double mean = 0;
      for (size_t i = 0; i < rgb_a.size(); ++i) mean += std::abs(rgb_a[i] - rgb_b[i]);
      mean /= static_cast<double>(rgb_a.size());
      std::cout << samples << " samples: cached against drawn, mean " << mean << " levels\n";
      // The cached static part is smoothed on its own, the rest where the arm may be: a few
      // edge pixels differ. A stale cache (the other camera's table) differs over much of it.
      EXPECT_LT(mean, samples == 1 ? 0.5 : 0.01);
      const auto [x, y] = PixelOf(scene_.link_poses[3].translation(), camera);
      EXPECT_EQ(a->Pick(x, y).link_index, 3);
    }
  }
}

TEST_F(RendererTest, ResizeChangesThePictureAndPickingFollows) {
  auto renderer = MakeRenderer(Lwr4Options());
  ASSERT_TRUE(renderer);
  const Camera camera = FrontLeft();
  renderer->Draw(scene_, camera);
  renderer->Resize(1024, 576);
  EXPECT_EQ(renderer->width(), 1024);
  EXPECT_EQ(renderer->height(), 576);
  EXPECT_FALSE(renderer->Pick(10, 10).hit);  // nothing drawn at this size yet
  renderer->Draw(scene_, camera);
  std::vector<unsigned char> rgb;
  renderer->ReadRgb(rgb);
  EXPECT_EQ(rgb.size(), 1024u * 576u * 3u);
  const Frame frame = renderer->EncodeJpeg();
  EXPECT_EQ(frame.width, 1024);
  EXPECT_EQ(frame.height, 576);
  tjhandle handle = tjInitDecompress();
  int w = 0, h = 0, subsampling = 0, colourspace = 0;
  ASSERT_EQ(tjDecompressHeader3(handle, frame.jpeg.data(), frame.jpeg.size(), &w, &h, &subsampling,
                                &colourspace),
            0);
  tjDestroy(handle);
  EXPECT_EQ(w, 1024);
  EXPECT_EQ(h, 576);
  const Eigen::Vector2d centre = renderer->Project(camera.target, camera);
  EXPECT_NEAR(centre.x(), 512.0, 1e-6);
  EXPECT_NEAR(centre.y(), 288.0, 1e-6);
  const Eigen::Vector2d elbow = renderer->Project(scene_.link_poses[3].translation(), camera);
  const PickResult pick =
      renderer->Pick(static_cast<int>(std::floor(elbow.x())), static_cast<int>(elbow.y()));
  ASSERT_TRUE(pick.hit);
  EXPECT_EQ(pick.link_index, 3);
  const Eigen::Vector2d tip =
      renderer->Project(scene_.tool_pose * Eigen::Vector3d(0, 0, -0.01), camera);
  EXPECT_EQ(renderer->Pick(static_cast<int>(tip.x()), static_cast<int>(tip.y())).link_index, 6);
  EXPECT_FALSE(renderer->Pick(1023, 575).hit || renderer->Pick(1024, 10).hit);
  // Out-of-range sizes are clamped.
  renderer->Resize(10, 5000);
  EXPECT_EQ(renderer->width(), kMinPictureWidth);
  EXPECT_EQ(renderer->height(), kMaxPictureHeight);
  renderer->Draw(scene_, camera);
  EXPECT_EQ(renderer->EncodeJpeg().width, kMinPictureWidth);
}

// The desired pose's ghost is seen but never picked: picks through it give what lies behind, as
// in a picture without it.
TEST_F(RendererTest, GhostIsDrawnButNotPickable) {
  const Camera camera = FrontLeft();
  const Eigen::Isometry3d desired =
      Eigen::Translation3d(scene_.tool_pose.translation() + Eigen::Vector3d(0, -0.25, 0)) *
      Eigen::Quaterniond(scene_.tool_pose.linear());
  scene_.ghost = desired;
  Scene no_ghost = scene_;
  no_ghost.ghost.reset();
  int seen = 0;
  for (const double along : {-0.02, -0.04, -0.06, -0.08}) {  // inside the ghost's stick
    const Eigen::Vector3d point = desired * Eigen::Vector3d(0, 0, along);
    std::vector<unsigned char> with, without;
    renderer_->Draw(no_ghost, camera);
    renderer_->ReadRgb(without);
    const auto [x, y] = PixelOf(point, camera);
    const PickResult behind = renderer_->Pick(x, y);
    renderer_->Draw(scene_, camera);
    renderer_->ReadRgb(with);
    const PickResult pick = renderer_->Pick(x, y);
    EXPECT_EQ(pick.hit, behind.hit);
    EXPECT_EQ(pick.link_index, behind.link_index);
    EXPECT_NE(pick.link_index, 6);
    EXPECT_LT((pick.point_world - behind.point_world).norm(), 1e-9);
    const auto a = Rgb(with, x, y), b = Rgb(without, x, y);
    seen += std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 30;
  }
  EXPECT_GE(seen, 3);
  std::vector<unsigned char> rgb;
  renderer_->ReadRgb(rgb);
  WritePng(kOutputDir + "/ghost.png", rgb, 640, 480);
}

// Under teleoperation the target gizmo is drawn at the target: its arrows pick as the move handles
// along world x, y, z and its rings as the turn handles; without teleoperation nothing is there.
TEST_F(RendererTest, TheTargetGizmoIsDrawnAndItsHandlesPick) {
  Camera camera = FrontLeft();
  const Eigen::Vector3d target = scene_.tool_pose.translation() + Eigen::Vector3d(0, -0.2, 0.1);
  scene_.ghost = Eigen::Translation3d(target) * Eigen::Quaterniond(scene_.tool_pose.linear());
  scene_.gizmo = target;
  renderer_->Draw(scene_, camera);
  int found = 0;
  for (int k = 0; k < 3; ++k) {
    // The arrow's shaft (0.035 m to 0.105 m from the centre), inside the rings' 0.075 m.
    const auto [x, y] = PixelOf(target + 0.05 * Eigen::Vector3d::Unit(k), camera);
    const PickResult pick = renderer_->Pick(x, y);
    EXPECT_EQ(pick.gizmo, k) << "move handle " << k << " at " << x << "," << y;
    found += pick.gizmo == k;
    // A ring point: 0.075 m from the centre in the plane normal to axis k, away from the other
    // rings (which cross this one on the axes).
    const Eigen::Vector3d on_ring =
        target + 0.075 * std::sqrt(0.5) *
                     (Eigen::Vector3d::Unit((k + 1) % 3) + Eigen::Vector3d::Unit((k + 2) % 3));
    const auto [rx, ry] = PixelOf(on_ring, camera);
    int ring = -1;  // the ring is 8 mm thick: look one pixel around the projection too
    for (int dx = -1; dx <= 1 && ring < 0; ++dx) {
      for (int dy = -1; dy <= 1 && ring < 0; ++dy) {
        const PickResult r = renderer_->Pick(rx + dx, ry + dy);
        if (r.gizmo >= 3) ring = r.gizmo;
      }
    }
    EXPECT_EQ(ring, 3 + k) << "turn handle " << k;
  }
  std::vector<unsigned char> rgb;
  renderer_->ReadRgb(rgb);
  WritePng(kOutputDir + "/gizmo.png", rgb, 640, 480);
  scene_.gizmo.reset();
  renderer_->Draw(scene_, camera);
  const auto [x, y] = PixelOf(target + 0.05 * Eigen::Vector3d::UnitX(), camera);
  EXPECT_EQ(renderer_->Pick(x, y).gizmo, -1);
  EXPECT_EQ(found, 3);
}

// The test robot whose tool is a block of 0.04 x 0.04 x 0.12 m given as a package:// mesh
// (tests/assets/package_robot): the renderer finds the mesh and draws it, wider than the shipped
// arm's stick of 0.03 m: in a window around the tool, more pixels pick the tool (link 6).
TEST_F(RendererTest, APackageMeshVisualIsFoundAndDrawn) {
  RenderOptions options = Lwr4Options();
  options.robot =
      std::make_shared<const control::RobotDescription>(control::RobotDescription::FromUrdfFile(
          std::string(HRISIM_TESTS_DIR) + "/assets/package_robot/urdf/lwr4_block_tool.urdf"));
  auto block = MakeRenderer(options);  // a mesh the renderer did not find would fail here
  ASSERT_TRUE(block);
  const Camera camera = FrontLeft();
  block->Draw(scene_, camera);
  renderer_->Draw(scene_, camera);
  Eigen::AlignedBox2d window;
  for (const double z : {0.0, 0.12}) {
    window.extend(renderer_->Project(scene_.link_poses[6] * Eigen::Vector3d(0, 0, z), camera));
  }
  int block_pixels = 0, stick_pixels = 0;
  for (int y = static_cast<int>(window.min().y()) - 15; y <= window.max().y() + 15; ++y) {
    for (int x = static_cast<int>(window.min().x()) - 15; x <= window.max().x() + 15; ++x) {
      block_pixels += block->Pick(x, y).link_index == 6;
      stick_pixels += renderer_->Pick(x, y).link_index == 6;
    }
  }
  std::cout << "tool pixels: block " << block_pixels << ", stick " << stick_pixels << "\n";
  EXPECT_GT(stick_pixels, 50);
  EXPECT_GT(block_pixels, 1.2 * stick_pixels);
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
