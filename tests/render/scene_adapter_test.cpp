// scene_adapter (no GL): a scenario's table and obstacles become the renderer's static items, and
// a snapshot its scene: poses, arrows, the ghost, the gizmo and the tool's path, as `hrisim demo`
// and `hrisim run --video` hand them to the renderer.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "hrisim/physics/scene.h"
#include "hrisim/scene_adapter/render_scene.h"

namespace hrisim::scene_adapter {
namespace {

physics::ObstacleDesc Obstacle(physics::ObstacleShape shape, const Eigen::Vector3d& position) {
  physics::ObstacleDesc o;
  o.name = "o";
  o.shape = shape;
  o.position = position;
  o.size = Eigen::Vector3d(0.1, 0.2, 0.3);
  o.radius = 0.04;
  o.length = 0.25;
  o.mesh_file = "/some/cone.obj";
  o.scale = 1.5;
  return o;
}

TEST(SceneAdapter, TheTableAndEachObstacleShapeBecomeItsItem) {
  hri::Scene scene;
  scene.table = true;
  scene.obstacles = {Obstacle(physics::ObstacleShape::kBox, {0.5, 0.0, 0.15}),
                     Obstacle(physics::ObstacleShape::kCylinder, {0.5, 0.2, 0.1}),
                     Obstacle(physics::ObstacleShape::kSphere, {0.4, -0.2, 0.3}),
                     Obstacle(physics::ObstacleShape::kMesh, {0.6, 0.1, 0.0})};
  const auto statics = MakeStaticScene(scene);
  ASSERT_TRUE(statics->table.has_value());
  EXPECT_EQ(statics->table->shape, render::ItemShape::kBox);
  EXPECT_EQ(statics->table->size, physics::TableSize());
  EXPECT_EQ(statics->table->position, physics::TableCentre());
  EXPECT_EQ(statics->table->position.z() + 0.5 * statics->table->size.z(), 0.0);  // top at z = 0
  ASSERT_EQ(statics->obstacles.size(), 4u);
  const render::SceneItem& box = statics->obstacles[0];
  EXPECT_EQ(box.shape, render::ItemShape::kBox);
  EXPECT_EQ(box.size, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(box.position, Eigen::Vector3d(0.5, 0.0, 0.15));
  const render::SceneItem& cylinder = statics->obstacles[1];
  EXPECT_EQ(cylinder.shape, render::ItemShape::kCylinder);
  EXPECT_EQ(cylinder.size, Eigen::Vector3d(0.04, 0.04, 0.25));
  const render::SceneItem& sphere = statics->obstacles[2];
  EXPECT_EQ(sphere.shape, render::ItemShape::kSphere);
  EXPECT_EQ(sphere.size, Eigen::Vector3d::Constant(0.04));
  const render::SceneItem& mesh = statics->obstacles[3];
  EXPECT_EQ(mesh.shape, render::ItemShape::kMesh);
  EXPECT_EQ(mesh.mesh_file, "/some/cone.obj");
  EXPECT_EQ(mesh.size, Eigen::Vector3d::Constant(1.5));
  EXPECT_EQ(mesh.position, Eigen::Vector3d(0.6, 0.1, 0.0));

  scene.table = false;
  EXPECT_FALSE(MakeStaticScene(scene)->table.has_value());
}

// A snapshot at a pose, with a push and a desired pose.
hri::Snapshot Sample(double time, const Eigen::Vector3d& tool) {
  hri::Snapshot s;
  s.sequence = 7;
  s.sim_time = time;
  for (int i = 0; i < control::kDof; ++i) {
    s.link_poses[i] = Eigen::Translation3d(0.0, 0.0, 0.1 * i) * Eigen::Isometry3d::Identity();
  }
  s.tool_pose = Eigen::Translation3d(tool) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX());
  hri::PushView push;
  push.link_index = 3;
  push.point_world = Eigen::Vector3d(0.1, 0.2, 0.3);
  push.force_world = Eigen::Vector3d(0.0, 0.0, -20.0);
  s.pushes = {push};
  return s;
}

TEST(SceneAdapter, ASnapshotBecomesItsPosesArrowsGhostAndGizmo) {
  SceneBuilder builder;
  hri::Snapshot s = Sample(1.5, {0.5, 0.1, 0.3});
  render::Scene scene = builder.Build(s);
  EXPECT_EQ(scene.sequence, 7u);
  EXPECT_EQ(scene.time, 1.5);
  for (int i = 0; i < control::kDof; ++i) {
    EXPECT_TRUE(scene.link_poses[i].isApprox(s.link_poses[i], 0.0)) << i;
  }
  EXPECT_TRUE(scene.tool_pose.isApprox(s.tool_pose, 0.0));
  ASSERT_EQ(scene.arrows.size(), 1u);
  EXPECT_EQ(scene.arrows[0].point, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(scene.arrows[0].force, Eigen::Vector3d(0.0, 0.0, -20.0));
  // desired_position exactly zero: no ghost; no operator: no gizmo.
  EXPECT_FALSE(scene.ghost.has_value());
  EXPECT_FALSE(scene.gizmo.has_value());

  s.desired_position = Eigen::Vector3d(0.5, 0.2, 0.3);
  s.desired_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  scene = builder.Build(s);
  ASSERT_TRUE(scene.ghost.has_value());
  EXPECT_EQ(scene.ghost->translation(), s.desired_position);
  EXPECT_LT((scene.ghost->linear() - s.desired_orientation.toRotationMatrix()).norm(), 1e-15);
  s.desired_orientation.coeffs() *= 2.0;  // not a unit quaternion: normalised
  EXPECT_LT((builder.Build(s).ghost->linear() - scene.ghost->linear()).norm(), 1e-15);
  s.desired_orientation.coeffs().setConstant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(builder.Build(s).ghost.has_value());

  s.teleop.live = true;  // an operator without a target yet: the gizmo at the desired position
  EXPECT_EQ(builder.Build(s).gizmo, s.desired_position);
  s.teleop.target = Eigen::Vector3d(0.6, -0.1, 0.4);
  EXPECT_EQ(builder.Build(s).gizmo, Eigen::Vector3d(0.6, -0.1, 0.4));
}

TEST(SceneAdapter, ThePathKeepsToolPositionsHalfAMillimetreApartAndStartsAgainWithTheTime) {
  SceneBuilder builder(4);
  render::Scene scene;
  double t = 0.0;
  for (const double x : {0.0, 0.0001, 0.001, 0.0012, 0.002}) {  // 0.1 mm and 0.2 mm steps dropped
    scene = builder.Build(Sample(t += 0.1, {x, 0.0, 0.2}));
  }
  ASSERT_EQ(scene.path.size(), 3u);
  EXPECT_NEAR(scene.path[0].x(), 0.0, 1e-7);
  EXPECT_NEAR(scene.path[1].x(), 0.001, 1e-7);
  EXPECT_NEAR(scene.path[2].x(), 0.002, 1e-7);
  for (const double x : {0.003, 0.004, 0.005}) scene = builder.Build(Sample(t += 0.1, {x, 0, 0.2}));
  ASSERT_EQ(scene.path.size(), 4u);  // the newest four
  EXPECT_NEAR(scene.path.front().x(), 0.002, 1e-7);
  EXPECT_NEAR(scene.path.back().x(), 0.005, 1e-7);
  // A non-finite tool position is left out; the time going back (a new session) starts afresh.
  scene = builder.Build(Sample(t += 0.1, {std::nan(""), 0.0, 0.2}));
  EXPECT_EQ(scene.path.size(), 4u);
  scene = builder.Build(Sample(0.0, {0.3, 0.0, 0.2}));
  ASSERT_EQ(scene.path.size(), 1u);
  EXPECT_NEAR(scene.path[0].x(), 0.3, 1e-7);
  builder.ClearPath();
  EXPECT_EQ(builder.Build(Sample(0.1, {0.3, 0.0, 0.2})).path.size(), 1u);
  SceneBuilder no_path(0);
  EXPECT_TRUE(no_path.Build(Sample(0.1, {0.3, 0.0, 0.2})).path.empty());
}

// The renderer rebuilds its static meshes when the StaticScene object changes: one per scenario.
TEST(SceneAdapter, OneStaticSceneAScenarioAndTheTableAloneWithout) {
  SceneBuilder builder;
  hri::Snapshot s = Sample(0.1, {0.5, 0.0, 0.2});
  const render::Scene none = builder.Build(s);  // no scenario: hri::Scene's default, the table
  ASSERT_NE(none.statics, nullptr);
  EXPECT_TRUE(none.statics->table.has_value());
  EXPECT_TRUE(none.statics->obstacles.empty());
  EXPECT_EQ(builder.Build(s).statics, none.statics);

  auto scenario = std::make_shared<hri::Scenario>();
  scenario->scene.table = false;
  scenario->scene.obstacles = {Obstacle(physics::ObstacleShape::kBox, {0.5, 0.3, 0.1})};
  s.scene = scenario;
  const render::Scene first = builder.Build(s);
  EXPECT_NE(first.statics, none.statics);
  EXPECT_FALSE(first.statics->table.has_value());
  ASSERT_EQ(first.statics->obstacles.size(), 1u);
  EXPECT_EQ(builder.Build(s).statics, first.statics);  // the same scenario: the same statics
  s.scene = std::make_shared<hri::Scenario>(*scenario);
  EXPECT_NE(builder.Build(s).statics, first.statics);  // another scenario object: made again
}

}  // namespace
}  // namespace hrisim::scene_adapter
