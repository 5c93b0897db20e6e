// The renderer test's oracle (a ray cast through the same OBJ meshes placed by the model's
// forward kinematics), its fixture and picture helpers, shared by renderer_test.cpp and
// renderer_picture_test.cpp.
#pragma once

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
#include "hrisim/render/renderer.h"
#include "hrisim/scene_adapter/render_scene.h"
#include "render_skip.h"

namespace hrisim::render::render_test {

inline const std::string kAssets = HRISIM_ASSETS_DIR;
inline const std::string kOutputDir = HRISIM_TEST_OUTPUT_DIR;

using view::Camera;
using view::kMaxPictureHeight;
using view::kMinPictureWidth;

// The shipped arm's description, read once.
inline std::shared_ptr<const control::RobotDescription> Lwr4() {
  static const auto robot = std::make_shared<const control::RobotDescription>(
      control::RobotDescription::FromUrdfFile(kAssets + "/lwr4/lwr4.urdf"));
  return robot;
}

// The default options with the shipped arm.
inline RenderOptions Lwr4Options() {
  RenderOptions options;
  options.robot = Lwr4();
  return options;
}

struct Triangle {
  Eigen::Vector3d a, b, c;
};

// Triangles of a simple OBJ (v / f lines), in its own frame.
inline std::vector<Triangle> ReadObj(const std::string& path) {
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
inline void WritePng(const std::string& path, const std::vector<unsigned char>& rgb, int w, int h) {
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

inline Renderer* RendererTest::renderer_ = nullptr;
inline std::string* RendererTest::skip_reason_ = nullptr;

inline Camera FrontLeft() {  // from -y, where link_4's housing faces the camera
  Camera camera;
  camera.target = Eigen::Vector3d(0.4, 0.0, 0.3);
  camera.distance = 2.0;
  camera.azimuth = -0.6;
  camera.elevation = 0.45;
  return camera;
}

inline Camera FrontRight() {  // from +y, where link_3's housing faces the camera
  Camera camera = FrontLeft();
  camera.azimuth = 0.6;
  return camera;
}

inline std::unique_ptr<Renderer> MakeRenderer(const RenderOptions& options) {
  std::string error;
  auto renderer = Renderer::Create(options, &error);
  EXPECT_NE(renderer, nullptr) << error;
  return renderer;
}

// Only the robot and the scene: no grid, frames or ghost (and the scenes here have no path).
inline RenderOptions Plain() {
  RenderOptions options = Lwr4Options();
  options.grid = false;
  options.frames = false;
  options.ghost = false;
  return options;
}

// Mean of R, G and B over the 3 x 3 pixels around (x, y) of a width-wide picture.
inline double Brightness(const std::vector<unsigned char>& rgb, int width, int x, int y) {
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
inline double RayToSegment(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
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

inline double MixedEdgeFraction(const std::vector<unsigned char>& rgb, int w, int h) {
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

}  // namespace hrisim::render::render_test
