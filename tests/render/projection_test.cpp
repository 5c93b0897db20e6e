// The renderer's pixel mappings and pick classification without a GL context: projecting a point
// and unprojecting its pixel centre at the point's own depth come back to the point (up to the
// half-pixel offset), the eye looks at the target, and object IDs map to links and frames.
#include "projection.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <random>

#include "picking.h"

namespace hrisim::render::detail {
namespace {

TEST(Projection, UnprojectInvertsProjectAtThePixelCentre) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const int width = 640, height = 480;
  for (int trial = 0; trial < 200; ++trial) {
    view::Camera camera;
    camera.azimuth = 3.0 * uniform(rng);
    camera.elevation = 1.2 * uniform(rng);
    camera.distance = 1.5 + 0.5 * uniform(rng);
    camera.fov_y_deg = 45.0 + 20.0 * uniform(rng);
    const Eigen::Matrix4d view_proj = ViewProjection(camera, width, height);
    // A point near the target, so it is in front of the eye and inside the picture.
    const Eigen::Vector3d world =
        camera.target + 0.2 * Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
    const Eigen::Vector2d pixel = ProjectToPixel(view_proj, world, width, height);
    ASSERT_GE(pixel.x(), 0.0);
    ASSERT_LT(pixel.x(), width);
    ASSERT_GE(pixel.y(), 0.0);
    ASSERT_LT(pixel.y(), height);
    const Eigen::Vector4d clip = view_proj * world.homogeneous();
    const double depth = 0.5 * (clip.z() / clip.w()) + 0.5;  // window depth in [0, 1]
    const int x = static_cast<int>(pixel.x()), y = static_cast<int>(pixel.y());
    const Eigen::Vector3d back = UnprojectPixel(view_proj.inverse(), x, y, depth, width, height);
    // The pixel centre is at most half a pixel from the projection: at distance d with a vertical
    // field of view f one pixel spans 2 d tan(f / 2) / height metres.
    const double eye_distance = (world - camera.Eye()).norm();
    const double pixel_size = 2.0 * eye_distance * std::tan(0.5 * camera.FovY()) / height;
    EXPECT_LT((back - world).norm(), 0.75 * pixel_size) << "trial " << trial;
    // The same point projects to the same pixel.
    const Eigen::Vector2d again = ProjectToPixel(view_proj, back, width, height);
    EXPECT_LT((again - Eigen::Vector2d(x + 0.5, y + 0.5)).norm(), 1e-6);
  }
}

TEST(Projection, TheTargetIsAtThePictureCentre) {
  view::Camera camera;
  const Eigen::Vector2d centre =
      ProjectToPixel(ViewProjection(camera, 800, 600), camera.target, 800, 600);
  EXPECT_NEAR(centre.x(), 400.0, 1e-9);
  EXPECT_NEAR(centre.y(), 300.0, 1e-9);
  // Up in the world is up in the picture (y down).
  const Eigen::Vector2d above = ProjectToPixel(
      ViewProjection(camera, 800, 600), camera.target + Eigen::Vector3d(0, 0, 0.1), 800, 600);
  EXPECT_LT(above.y(), centre.y());
}

TEST(Picking, IdsMapToLinksAndFrames) {
  std::array<Eigen::Isometry3d, control::kDof> poses;
  for (int i = 0; i < control::kDof; ++i) {
    poses[i] = Eigen::Translation3d(0.1 * i, 0.0, 0.3) *
               Eigen::AngleAxisd(0.2 * i, Eigen::Vector3d::UnitZ());
  }
  const Eigen::Vector3d point(0.3, 0.1, 0.5);
  EXPECT_FALSE(ClassifyPick(kIdBackground, point, poses).hit);
  EXPECT_FALSE(ClassifyPick(kIdOverlay, point, poses).hit);
  const PickResult base = ClassifyPick(kIdBase, point, poses);
  EXPECT_TRUE(base.hit);
  EXPECT_EQ(base.link_index, -1);
  EXPECT_EQ(base.point_link, point);
  for (int i = 0; i < control::kDof; ++i) {
    const PickResult link = ClassifyPick(kIdLink0 + i, point, poses);
    EXPECT_TRUE(link.hit);
    EXPECT_EQ(link.link_index, i);
    EXPECT_LT((poses[i] * link.point_link - point).norm(), 1e-12);  // back to the world
  }
  const PickResult table = ClassifyPick(kIdTable, point, poses);
  EXPECT_TRUE(table.hit);
  EXPECT_EQ(table.link_index, -2);
  EXPECT_EQ(ClassifyPick(kIdTable + 3, point, poses).link_index, -2);  // an obstacle
}

TEST(ShadowFit, CastersFillTheMapAndReceiversLieInItsDepthRange) {
  const Eigen::AlignedBox3d casters(Eigen::Vector3d(-0.2, -0.3, 0.0),
                                    Eigen::Vector3d(0.7, 0.4, 1.1));
  const Eigen::AlignedBox3d table(Eigen::Vector3d(-0.4, -0.8, -0.1),
                                  Eigen::Vector3d(1.2, 0.8, 0.0));
  for (const Eigen::Vector3d& light : {Eigen::Vector3d(-0.196, -0.539, 0.819),
                                       Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0.2)}) {
    const Eigen::Matrix4d m = FitShadowViewProjection(light, casters, table, 2048);
    double extent = 0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector4d c =
          m * casters.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)).homogeneous();
      EXPECT_LE(c.head<3>().cwiseAbs().maxCoeff(), 1.0 + 1e-9) << c.transpose();
      extent = std::max(extent, c.head<2>().cwiseAbs().maxCoeff());
      const Eigen::Vector4d r =
          m * table.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)).homogeneous();
      EXPECT_LE(std::abs(r.z()), 1.0 + 1e-9);
    }
    EXPECT_GT(extent, 0.6);  // the casters use most of the map
    // Points along the light direction share a map position; nearer the light is smaller depth.
    const Eigen::Vector4d low = m * Eigen::Vector4d(0.3, 0.0, 0.2, 1.0);
    const Eigen::Vector4d high =
        m * (Eigen::Vector3d(0.3, 0.0, 0.2) + 0.3 * light.normalized()).homogeneous();
    EXPECT_LT((low.head<2>() - high.head<2>()).norm(), 1e-9);
    EXPECT_LT(high.z(), low.z());
  }
}

TEST(FramePacing, FramesStayOnTheSteadyClockAndLateSlotsAreSkipped) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0{};
  const Clock::duration period = std::chrono::microseconds(33333);
  // On time: one period after the previous due time, whenever the previous frame finished.
  EXPECT_EQ(NextFrameDue(t0, t0 + std::chrono::milliseconds(5), period), t0 + period);
  EXPECT_EQ(NextFrameDue(t0, t0 + period - std::chrono::microseconds(1), period), t0 + period);
  // Late by 2.5 periods: the next frame at once (a gap of one frame's work, not two periods), and
  // the grid starts again from there: no burst of catch-up frames.
  EXPECT_EQ(NextFrameDue(t0, t0 + 5 * period / 2, period), t0 + 5 * period / 2);
  EXPECT_EQ(
      NextFrameDue(t0 + 5 * period / 2, t0 + 5 * period / 2 + std::chrono::milliseconds(5), period),
      t0 + 7 * period / 2);
  // A run of frames each finishing 20 ms after its due time keeps even gaps.
  Clock::time_point due = t0;
  for (int k = 1; k <= 100; ++k) {
    due = NextFrameDue(due, due + std::chrono::milliseconds(20), period);
    EXPECT_EQ(due, t0 + k * period);
  }
}

}  // namespace
}  // namespace hrisim::render::detail
