// The scenario loader: the full example (assets/scenarios/examples/design_example.yaml), the
// defaults, and an error naming the key path for every kind of mistake.
#include "hrisim/hri/scenarios/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "hrisim/control/robot_description.h"
#include "hrisim/hri/scenarios/spelling.h"

namespace {

using hrisim::hri::ClosestName;
using hrisim::hri::DidYouMean;
using hrisim::hri::EditDistance;
using hrisim::hri::LoadScenarioFile;
using hrisim::hri::ParseScenario;
using hrisim::hri::PlantKind;
using hrisim::hri::PushProfile;
using hrisim::hri::Scenario;
using hrisim::hri::ScenarioError;
using hrisim::physics::ObstacleShape;

const std::string kAssets = HRISIM_ASSETS_DIR;
const std::string kExample = kAssets + "/scenarios/examples/design_example.yaml";

// The smallest valid scenario: the three required keys.
const std::string kMinimal =
    "name: minimal\n"
    "duration: 10\n"
    "robot:\n"
    "  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]\n";

// The message of the ScenarioError that parsing `yaml` throws ("" and a test failure if none).
std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml);
  } catch (const ScenarioError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ScenarioError: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << yaml;
  return "";
}

// The minimal scenario plus `extra` (top-level keys).
std::string With(const std::string& extra) { return kMinimal + extra; }

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

#define EXPECT_ERROR_STARTS_WITH(yaml, prefix)                            \
  do {                                                                    \
    const std::string message_ = ErrorOf(yaml);                           \
    EXPECT_TRUE(StartsWith(message_, prefix)) << "message: " << message_; \
  } while (false)

TEST(Scenario, DesignExampleParsesToItsValues) {
  const Scenario s = LoadScenarioFile(kExample);
  EXPECT_EQ(s.source_path, kExample);
  EXPECT_EQ(s.name, "case1");
  EXPECT_EQ(s.description, "Case study 1: fixed orientation, null-space pushes, K_q = 5");
  EXPECT_DOUBLE_EQ(s.duration, 25.0);
  EXPECT_DOUBLE_EQ(s.control_period, 0.002);
  EXPECT_EQ(s.physics_substeps, 2);
  EXPECT_EQ(s.plant, PlantKind::kBullet);

  EXPECT_EQ(s.robot.urdf,
            std::filesystem::path(kAssets + "/lwr4/lwr4.urdf").lexically_normal().string());
  EXPECT_TRUE(std::filesystem::path(s.robot.urdf).is_absolute());
  const double q[7] = {0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0};
  for (int i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(s.robot.initial_q[i], q[i]) << i;
  EXPECT_FALSE(s.robot.joint_friction);
  EXPECT_DOUBLE_EQ(s.robot.model_mass_error, 0.0);

  EXPECT_TRUE(s.task.position[0]);
  EXPECT_TRUE(s.task.position[1]);
  EXPECT_FALSE(s.task.position[2]);
  EXPECT_TRUE(s.task.orientation);
  EXPECT_EQ(s.task.rows(), 5);

  EXPECT_EQ(s.controller.gains.kp, Eigen::Vector3d::Constant(150.0));
  EXPECT_DOUBLE_EQ(s.controller.gains.ko, 150.0);
  EXPECT_EQ(std::vector<double>(s.controller.gains.dv.begin(), s.controller.gains.dv.end()),
            (std::vector<double>{20, 20, 10, 10, 10}));
  EXPECT_DOUBLE_EQ(s.controller.gains.ki, 10.0);
  EXPECT_FALSE(s.controller.choose_kgamma);
  EXPECT_DOUBLE_EQ(s.controller.gains.kgamma, 100.0);
  EXPECT_DOUBLE_EQ(s.controller.gains.kq, 5.0);
  EXPECT_DOUBLE_EQ(s.controller.gains.dq, 1.0);
  EXPECT_DOUBLE_EQ(s.controller.gains.dlambda, 5.0);

  ASSERT_TRUE(s.trajectory.position.has_value());
  const auto& position = *s.trajectory.position;
  ASSERT_TRUE(position.to.has_value());
  EXPECT_FALSE(position.delta.has_value());
  EXPECT_EQ(*position.to, Eigen::Vector3d(0.6, 0.3, 0.13));
  EXPECT_DOUBLE_EQ(position.start, 1.0);
  EXPECT_DOUBLE_EQ(position.acceleration, 0.15);
  ASSERT_TRUE(position.duration.has_value());
  EXPECT_DOUBLE_EQ(*position.duration, 12.0);

  ASSERT_TRUE(s.trajectory.orientation.has_value());
  const auto& orientation = *s.trajectory.orientation;
  EXPECT_NEAR(orientation.to.norm(), 1.0, 1e-15);
  EXPECT_NEAR(orientation.to.w(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(orientation.to.x(), std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(orientation.to.y(), 0.0);
  EXPECT_DOUBLE_EQ(orientation.to.z(), 0.0);
  EXPECT_DOUBLE_EQ(orientation.start, 1.0);
  EXPECT_DOUBLE_EQ(orientation.acceleration, 0.15);
  EXPECT_FALSE(orientation.duration.has_value());

  EXPECT_TRUE(s.scene.table);
  ASSERT_EQ(s.scene.obstacles.size(), 3u);
  const auto& box = s.scene.obstacles[0];
  EXPECT_EQ(box.name, "middle");
  EXPECT_EQ(box.shape, ObstacleShape::kBox);
  EXPECT_EQ(box.size, Eigen::Vector3d(0.08, 0.08, 0.16));
  EXPECT_EQ(box.position, Eigen::Vector3d(0.5, 0.0, 0.08));
  const auto& cylinder = s.scene.obstacles[1];
  EXPECT_EQ(cylinder.name, "obstacle_1");
  EXPECT_EQ(cylinder.shape, ObstacleShape::kCylinder);
  EXPECT_DOUBLE_EQ(cylinder.radius, 0.04);
  EXPECT_DOUBLE_EQ(cylinder.length, 0.2);
  EXPECT_EQ(cylinder.position, Eigen::Vector3d(0.5, 0.25, 0.1));
  const auto& mesh = s.scene.obstacles[2];
  EXPECT_EQ(mesh.name, "obstacle_2");
  EXPECT_EQ(mesh.shape, ObstacleShape::kMesh);
  EXPECT_EQ(mesh.mesh_file,
            std::filesystem::path(kAssets + "/obstacles/cone.obj").lexically_normal().string());
  EXPECT_TRUE(std::filesystem::is_regular_file(mesh.mesh_file));
  EXPECT_DOUBLE_EQ(mesh.scale, 1.0);
  EXPECT_EQ(mesh.position, Eigen::Vector3d(0.5, -0.25, 0.0));

  ASSERT_EQ(s.pushes.size(), 1u);
  const auto& push = s.pushes[0];
  EXPECT_DOUBLE_EQ(push.start, 5.0);
  EXPECT_DOUBLE_EQ(push.duration, 2.0);
  EXPECT_EQ(push.link, "link_4");
  EXPECT_EQ(push.point, Eigen::Vector3d(0.0, 0.0, 0.1));
  EXPECT_EQ(push.force, Eigen::Vector3d(0.0, 0.0, 40.0));
  EXPECT_EQ(push.torque, Eigen::Vector3d::Zero());
  EXPECT_EQ(push.profile, PushProfile::kHalfSine);

  ASSERT_TRUE(s.expect.max_position_error.has_value());
  EXPECT_DOUBLE_EQ(*s.expect.max_position_error, 0.02);
  ASSERT_TRUE(s.expect.max_orientation_error_deg.has_value());
  EXPECT_DOUBLE_EQ(*s.expect.max_orientation_error_deg, 3.0);
  EXPECT_FALSE(s.expect.max_final_position_error.has_value());
  EXPECT_FALSE(s.expect.min_contact_ticks.has_value());
}

TEST(Scenario, DefaultsWhenOptionalPartsAreAbsent) {
  const Scenario s = ParseScenario(kMinimal);
  const Scenario defaults;
  EXPECT_EQ(s.name, "minimal");
  EXPECT_EQ(s.description, "");
  EXPECT_EQ(s.source_path, "");
  EXPECT_DOUBLE_EQ(s.duration, 10.0);
  EXPECT_DOUBLE_EQ(s.control_period, 0.002);
  EXPECT_EQ(s.physics_substeps, 2);
  EXPECT_EQ(s.plant, PlantKind::kBullet);
  EXPECT_EQ(s.robot.urdf,
            std::filesystem::path(kAssets + "/lwr4/lwr4.urdf").lexically_normal().string());
  EXPECT_FALSE(s.robot.joint_friction);
  EXPECT_DOUBLE_EQ(s.robot.model_mass_error, 0.0);
  EXPECT_EQ(s.task.rows(), 5);
  EXPECT_FALSE(s.task.position[2]);
  EXPECT_EQ(s.controller.gains.kp, defaults.controller.gains.kp);
  EXPECT_DOUBLE_EQ(s.controller.gains.ko, 150.0);
  EXPECT_EQ(s.controller.gains.dv.size(), 0);
  EXPECT_DOUBLE_EQ(s.controller.gains.ki, 10.0);
  EXPECT_TRUE(s.controller.choose_kgamma);
  EXPECT_DOUBLE_EQ(s.controller.gains.kq, 5.0);
  EXPECT_DOUBLE_EQ(s.controller.gains.dq, 1.0);
  EXPECT_DOUBLE_EQ(s.controller.gains.dlambda, 5.0);
  EXPECT_FALSE(s.trajectory.position.has_value());
  EXPECT_FALSE(s.trajectory.orientation.has_value());
  EXPECT_TRUE(s.scene.table);
  EXPECT_TRUE(s.scene.obstacles.empty());
  EXPECT_TRUE(s.pushes.empty());
  EXPECT_FALSE(s.expect.max_position_error.has_value());
  EXPECT_FALSE(s.expect.max_contact_ticks.has_value());
}

TEST(Scenario, DefaultsInsideOptionalParts) {
  const Scenario s = ParseScenario(
      With("task: {axes: [z, x]}\n"
           "controller: {Kp: [100, 200, 300], Dv: 7}\n"
           "trajectory:\n"
           "  position: {delta: [0.0, 0.1, 0.0]}\n"
           "  orientation: {to: [1, 0, 0, 0], start: 2, duration: 3}\n"
           "scene:\n"
           "  table: false\n"
           "  obstacles: [{shape: sphere, radius: 0.05, position: [0.4, 0, 0.05]}]\n"
           "pushes:\n"
           "  - {duration: 1, link: link_7, force: [10, 0, 0], torque: [0, 0, 1]}\n"
           "expect: {min_contact_ticks: 0, max_contact_ticks: 12, min_final_joint_error: 0.1}\n"));
  EXPECT_TRUE(s.task.position[0]);
  EXPECT_FALSE(s.task.position[1]);
  EXPECT_TRUE(s.task.position[2]);
  EXPECT_FALSE(s.task.orientation);
  EXPECT_EQ(s.task.rows(), 2);
  EXPECT_EQ(s.controller.gains.kp, Eigen::Vector3d(100, 200, 300));
  EXPECT_EQ(std::vector<double>(s.controller.gains.dv.begin(), s.controller.gains.dv.end()),
            (std::vector<double>{7, 7}));
  ASSERT_TRUE(s.trajectory.position.has_value());
  EXPECT_FALSE(s.trajectory.position->to.has_value());
  EXPECT_EQ(*s.trajectory.position->delta, Eigen::Vector3d(0.0, 0.1, 0.0));
  EXPECT_DOUBLE_EQ(s.trajectory.position->start, 0.0);
  EXPECT_DOUBLE_EQ(s.trajectory.position->acceleration, 0.15);
  EXPECT_FALSE(s.trajectory.position->duration.has_value());
  ASSERT_TRUE(s.trajectory.orientation.has_value());
  EXPECT_DOUBLE_EQ(s.trajectory.orientation->to.w(), 1.0);
  EXPECT_DOUBLE_EQ(s.trajectory.orientation->start, 2.0);
  EXPECT_DOUBLE_EQ(*s.trajectory.orientation->duration, 3.0);
  EXPECT_FALSE(s.scene.table);
  ASSERT_EQ(s.scene.obstacles.size(), 1u);
  EXPECT_EQ(s.scene.obstacles[0].name, "obstacle_0");
  EXPECT_EQ(s.scene.obstacles[0].shape, ObstacleShape::kSphere);
  ASSERT_EQ(s.pushes.size(), 1u);
  EXPECT_DOUBLE_EQ(s.pushes[0].start, 0.0);
  EXPECT_EQ(s.pushes[0].point, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.pushes[0].torque, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(s.pushes[0].profile, PushProfile::kStep);
  EXPECT_EQ(*s.expect.min_contact_ticks, 0);
  EXPECT_EQ(*s.expect.max_contact_ticks, 12);
  EXPECT_DOUBLE_EQ(*s.expect.min_final_joint_error, 0.1);
}

TEST(Scenario, AbsoluteUrdfAndMeshPathsPassThrough) {
  const Scenario s =
      ParseScenario("name: abs\nduration: 1\nrobot:\n  urdf: " + kAssets +
                    "/lwr4/lwr4.urdf\n  initial_q: [0, 0, 0, 0, 0, 0, 0]\n"
                    "scene: {obstacles: [{shape: mesh, file: " +
                    kAssets + "/obstacles/cone.obj, scale: 2, position: [0, 0.5, 0]}]}\n");
  EXPECT_EQ(s.robot.urdf, kAssets + "/lwr4/lwr4.urdf");
  EXPECT_EQ(s.scene.obstacles[0].mesh_file, kAssets + "/obstacles/cone.obj");
  EXPECT_DOUBLE_EQ(s.scene.obstacles[0].scale, 2.0);
  // The URDF read while parsing, which the session's model and the Bullet world are built from.
  ASSERT_NE(s.robot.description, nullptr);
  EXPECT_EQ(s.robot.description->source(), s.robot.urdf);
  EXPECT_EQ(s.robot.description->joints().size(), 9u);
}

TEST(Scenario, AssetsDirFollowsTheEnvironment) {
  EXPECT_EQ(hrisim::hri::AssetsDir(), kAssets);
  ::setenv("HRISIM_ASSETS_DIR", "/elsewhere", 1);
  EXPECT_EQ(hrisim::hri::AssetsDir(), "/elsewhere");
  EXPECT_EQ(hrisim::hri::ResolveAssetPath("a/b.obj"), "/elsewhere/a/b.obj");
  EXPECT_EQ(hrisim::hri::ResolveAssetPath("/abs/b.obj"), "/abs/b.obj");
  ::unsetenv("HRISIM_ASSETS_DIR");
  EXPECT_EQ(hrisim::hri::AssetsDir(), kAssets);
}

// ---- one test per kind of error, each checking the key path ----------------------------------

TEST(ScenarioErrors, UnknownKeyAtTheTopLevel) {
  EXPECT_ERROR_STARTS_WITH(With("bogus: 1\n"), "bogus: unknown key");
}

TEST(ScenarioErrors, UnknownKeyNested) {
  EXPECT_ERROR_STARTS_WITH(With("controller: {Kp: 100, bogus: 3}\n"),
                           "controller.bogus: unknown key");
  EXPECT_ERROR_STARTS_WITH(With("controller: {kp: 100}\n"),
                           "controller.kp: unknown key (did you mean 'Kp'?)");
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{duration: 1, link: link_2, force: [1, 0, 0], f: 2}]\n"),
                           "pushes[0].f: unknown key");
  EXPECT_ERROR_STARTS_WITH(
      With("scene: {obstacles: [{shape: sphere, radius: 0.1, length: 2, position: [0, 0, 0]}]}\n"),
      "scene.obstacles[0].length: unknown key for a sphere");
  EXPECT_ERROR_STARTS_WITH(
      "name: a\nduration: 1\nrobot:\n  initial_q: [0, 0, 0, 0, 0, 0, 0]\n  extra: 1\n",
      "robot.extra: unknown key");
  EXPECT_ERROR_STARTS_WITH(With("name: again\n"), "name: duplicate key");
}

TEST(ScenarioErrors, DriveModelIsGearedOrFolded) {
  const std::string robot = "name: a\nduration: 1\nrobot:\n  initial_q: [0, 0, 0, 0, 0, 0, 0]\n";
  EXPECT_ERROR_STARTS_WITH(robot + "  drive_model: rigid\n",
                           "robot.drive_model: 'rigid' is not a drive model (geared or folded)");
  EXPECT_ERROR_STARTS_WITH(robot + "  drive_model: [geared]\n",
                           "robot.drive_model: expected a string");
  EXPECT_EQ(hrisim::hri::ParseScenario(robot).robot.drive_model,
            hrisim::control::DriveModel::kGeared);
  const hrisim::hri::Scenario folded =
      hrisim::hri::ParseScenario(robot + "  drive_model: folded\n");
  EXPECT_EQ(folded.robot.drive_model, hrisim::control::DriveModel::kFolded);
}

TEST(ScenarioErrors, WrongType) {
  EXPECT_ERROR_STARTS_WITH(With("control_period: fast\n"), "control_period: expected a number");
  EXPECT_ERROR_STARTS_WITH(With("control_period: '0.002'\n"), "control_period: expected a number");
  EXPECT_ERROR_STARTS_WITH(With("physics_substeps: 2.5\n"),
                           "physics_substeps: expected an integer");
  EXPECT_ERROR_STARTS_WITH(With("scene: {table: maybe}\n"), "scene.table: expected true or false");
  EXPECT_ERROR_STARTS_WITH(With("controller: [1, 2]\n"), "controller: expected a mapping");
  EXPECT_ERROR_STARTS_WITH(With("pushes: {start: 1}\n"), "pushes: expected a list of pushes");
  EXPECT_ERROR_STARTS_WITH(With("pushes: [3]\n"), "pushes[0]: expected a mapping");
  EXPECT_ERROR_STARTS_WITH(With("task: {axes: x}\n"), "task.axes: expected a list");
  EXPECT_ERROR_STARTS_WITH(With("controller: {Kp: {x: 1}}\n"),
                           "controller.Kp: expected a number or 3 numbers");
  EXPECT_ERROR_STARTS_WITH(With("controller: {Ko: .nan}\n"),
                           "controller.Ko: '.nan' is not a finite");
  EXPECT_ERROR_STARTS_WITH(With("description: [a]\n"), "description: expected a string");
  EXPECT_ERROR_STARTS_WITH("- 1\n- 2\n", "(top level): expected a mapping");
  EXPECT_ERROR_STARTS_WITH("", "(top level): the scenario is empty");
  EXPECT_ERROR_STARTS_WITH(With("scene:\n  obstacles:\n    - {shape: box, size: [1, 1, 1], "
                                "position: {x: 1}}\n"),
                           "scene.obstacles[0].position: expected 3 numbers");
}

TEST(ScenarioErrors, OutOfRange) {
  EXPECT_EQ(ErrorOf("name: a\nduration: 5000\nrobot: {initial_q: [0, 0, 0, 0, 0, 0, 0]}\n"),
            "duration: 5000 is outside (0, 3600] s");
  EXPECT_ERROR_STARTS_WITH(With("run_until: 0\n"), "run_until: 0 is outside (0, ");
  EXPECT_ERROR_STARTS_WITH(With("run_until: 1e9\n"), "run_until: 1e+09 is outside (0, ");
  EXPECT_ERROR_STARTS_WITH(With("run_until: x\n"), "run_until: expected a number, got 'x'");
  EXPECT_ERROR_STARTS_WITH(With("control_period: 0.2\n"), "control_period: 0.2 is outside");
  EXPECT_ERROR_STARTS_WITH(With("physics_substeps: 0\n"),
                           "physics_substeps: 0 is outside [1, 100]");
  EXPECT_ERROR_STARTS_WITH(With("controller: {Kq: -1}\n"), "controller.Kq: -1 must be >= 0");
  EXPECT_ERROR_STARTS_WITH(With("controller: {KI: 0}\n"), "controller.KI: 0 must be > 0");
  EXPECT_ERROR_STARTS_WITH(With("controller: {Dv: [20, 20, 0, 10, 10]}\n"),
                           "controller.Dv[2]: 0 must be > 0");
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{duration: 6, link: link_2, force: [1, 0, 0]}]\n"),
                           "pushes[0].duration: 6 is outside (0, 5] s");
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{duration: 1, link: link_2, force: [200, 0, 0]}]\n"),
                           "pushes[0].force: norm 200 N is above 150 N");
  EXPECT_ERROR_STARTS_WITH(
      With("pushes: [{duration: 1, link: link_2, force: [1, 0, 0], point: [0, 0.4, 0]}]\n"),
      "pushes[0].point: norm 0.4 m is above 0.3 m");
  EXPECT_ERROR_STARTS_WITH(With("pushes:\n  - {duration: 1, link: link_2, force: [1, 0, 0]}\n"
                                "  - {start: 11, duration: 1, link: link_2, force: [1, 0, 0]}\n"),
                           "pushes[1].start: 11 s is after the end of the scenario");
  EXPECT_ERROR_STARTS_WITH(With("trajectory: {orientation: {to: [1, 0, 0, 0], start: 12}}\n"),
                           "trajectory.orientation.start: 12 s is after the end");
  EXPECT_ERROR_STARTS_WITH(With("trajectory: {orientation: {to: [0.9, 0, 0, 0]}}\n"),
                           "trajectory.orientation.to: norm 0.9 is not within 1e-3 of 1");
  EXPECT_ERROR_STARTS_WITH(
      "name: a\nduration: 1\nrobot:\n  initial_q: [0, 0, 0, 0, 0, 0, 0]\n  model_mass_error: 0.5\n",
      "robot.model_mass_error: 0.5 is outside (-0.5, 0.5)");
  EXPECT_ERROR_STARTS_WITH(
      With("scene: {obstacles: [{shape: box, size: [0.1, -0.1, 0.1], position: [0, 0, 0]}]}\n"),
      "scene.obstacles[0].size[1]: -0.1 m must be > 0");
  EXPECT_ERROR_STARTS_WITH(
      "name: a\nduration: 1\nrobot:\n  initial_q: [0, 0, 0, 0, 0, 0, 0]\n  drive_inertia_scale: "
      "11\n",
      "robot.drive_inertia_scale: 11 is outside [0, 10]");
  EXPECT_ERROR_STARTS_WITH(
      With("expect: {allow_reflexes: [task_error]}\n"),
      "expect.allow_reflexes[0]: unknown reflex 'task_error' (one of non_finite, "
      "joint_position, joint_velocity, controller_timeout, task_position_error");
  EXPECT_ERROR_STARTS_WITH(With("expect: {allow_reflexes: non_finite}\n"),
                           "expect.allow_reflexes: expected a list of reflex names");
  EXPECT_ERROR_STARTS_WITH(With("expect: {max_contact_ticks: -1}\n"),
                           "expect.max_contact_ticks: -1 is outside [0, ");
  EXPECT_ERROR_STARTS_WITH(With("name: Case 1\n").substr(std::string("name: minimal\n").size()),
                           "name: 'Case 1' must match [a-z0-9_-]+");
}

TEST(ScenarioErrors, MissingRequiredKey) {
  EXPECT_EQ(ErrorOf("duration: 1\nrobot: {initial_q: [0, 0, 0, 0, 0, 0, 0]}\n"),
            "name: missing required key");
  EXPECT_EQ(ErrorOf("name: a\nrobot: {initial_q: [0, 0, 0, 0, 0, 0, 0]}\n"),
            "duration: missing required key");
  EXPECT_EQ(ErrorOf("name: a\nduration: 1\nrobot: {joint_friction: true}\n"),
            "robot.initial_q: missing required key");
  EXPECT_EQ(ErrorOf("name: a\nduration: 1\n"), "robot: missing required key");
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{duration: 1, force: [1, 0, 0]}]\n"),
                           "pushes[0].link: missing required key");
  EXPECT_ERROR_STARTS_WITH(With("scene: {obstacles: [{shape: cylinder, radius: 0.1, "
                                "position: [0, 0, 0]}]}\n"),
                           "scene.obstacles[0].length: missing required key");
  EXPECT_EQ(ErrorOf(With("trajectory: {position: {to: [0.5, 0, 0.2], delta: [0, 0, 0]}}\n")),
            "trajectory.position: give either 'to' or 'delta', not both");
  EXPECT_ERROR_STARTS_WITH(With("trajectory: {position: {start: 1}}\n"),
                           "trajectory.position: give either 'to'");
}

TEST(ScenarioErrors, BadListLength) {
  EXPECT_ERROR_STARTS_WITH(With("pushes:\n  - {duration: 1, link: link_2, force: [1, 0, 0]}\n"
                                "  - {duration: 1, link: link_2, force: [1, 0, 0]}\n"
                                "  - {duration: 1, link: link_2, force: [1, 0]}\n"),
                           "pushes[2].force: expected 3 numbers");
  EXPECT_ERROR_STARTS_WITH("name: a\nduration: 1\nrobot: {initial_q: [0, 0, 0]}\n",
                           "robot.initial_q: expected 7 numbers, got 3");
  EXPECT_ERROR_STARTS_WITH(With("controller: {Dv: [1, 2, 3]}\n"),
                           "controller.Dv: expected a number or 5 numbers (one per task axis)");
  EXPECT_ERROR_STARTS_WITH(With("controller: {Kp: [1, 2]}\n"),
                           "controller.Kp: expected a number or 3 numbers");
  EXPECT_ERROR_STARTS_WITH(With("trajectory: {orientation: {to: [1, 0, 0]}}\n"),
                           "trajectory.orientation.to: expected 4 numbers");
  EXPECT_ERROR_STARTS_WITH(With("task: {axes: []}\n"), "task.axes: expected at least one axis");
}

TEST(ScenarioErrors, BadEnumValue) {
  EXPECT_EQ(ErrorOf(With("plant: mujoco\n")), "plant: 'mujoco' is not one of ideal, bullet");
  EXPECT_ERROR_STARTS_WITH(With("task: {axes: [x, w]}\n"), "task.axes[1]: 'w' is not one of");
  EXPECT_ERROR_STARTS_WITH(With("task: {axes: [x, x]}\n"), "task.axes[1]: 'x' is listed twice");
  EXPECT_ERROR_STARTS_WITH(With("task: {axes: [x, rx, ry]}\n"),
                           "task.axes: rx, ry and rz must be given all together");
  EXPECT_ERROR_STARTS_WITH(
      With("pushes: [{duration: 1, link: link_2, force: [1, 0, 0], profile: square}]\n"),
      "pushes[0].profile: 'square' is not one of step, ramp, half_sine");
  EXPECT_ERROR_STARTS_WITH(With("scene: {obstacles: [{shape: cone, position: [0, 0, 0]}]}\n"),
                           "scene.obstacles[0].shape: 'cone' is not one of");
}

TEST(ScenarioErrors, InitialQOutsideTheJointLimits) {
  EXPECT_EQ(ErrorOf("name: a\nduration: 1\nrobot: {initial_q: [0, 0, 0, 0, 3.0, 0, 0]}\n"),
            "robot.initial_q[4]: 3 rad is outside joint_5's limits [-2.96706, 2.96706]");
  EXPECT_EQ(ErrorOf("name: a\nduration: 1\nrobot: {initial_q: [0, 0, 0, 2.5, 0, 0, 0]}\n"),
            "robot.initial_q[3]: 2.5 rad is outside joint_4's limits [-2.0944, 2.0944]");
}

TEST(ScenarioErrors, BadUrdf) {
  EXPECT_ERROR_STARTS_WITH(
      "name: a\nduration: 1\nrobot: {urdf: nope.urdf, initial_q: [0, 0, 0, 0, 0, 0, 0]}\n",
      "robot.urdf: 'nope.urdf' not found");
  // A file that exists but is no URDF: the ModelError's reason follows the key.
  EXPECT_ERROR_STARTS_WITH(
      "name: a\nduration: 1\nrobot: {urdf: obstacles/cone.obj, "
      "initial_q: [0, 0, 0, 0, 0, 0, 0]}\n",
      "robot.urdf: ");
  EXPECT_ERROR_STARTS_WITH(
      With("scene: {obstacles: [{shape: mesh, file: obstacles/none.obj, position: [0, 0, 0]}]}\n"),
      "scene.obstacles[0].file: 'obstacles/none.obj' not found");
}

TEST(ScenarioErrors, MisspeltKeysAndLinksGetTheNearestName) {
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{durration: 1, link: link_4, force: [1, 0, 0]}]\n"),
                           "pushes[0].durration: unknown key (did you mean 'duration'?)");
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{duration: 1, lnk: link_4, force: [1, 0, 0]}]\n"),
                           "pushes[0].lnk: unknown key (did you mean 'link'?)");
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{duration: 1, link: lnk_4, force: [1, 0, 0]}]\n"),
                           "pushes[0].link: unknown link 'lnk_4' (did you mean 'link_4'?)");
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{duration: 1, link: tol, force: [1, 0, 0]}]\n"),
                           "pushes[0].link: unknown link 'tol' (did you mean 'tool'?)");
}

TEST(Scenario, ToolIsAPushableLink) {
  const Scenario s = ParseScenario(With("pushes: [{duration: 1, link: tool, force: [1, 0, 0]}]\n"));
  ASSERT_EQ(s.pushes.size(), 1u);
  EXPECT_EQ(s.pushes[0].link, "tool");
}

TEST(Spelling, EditDistanceAndSuggestions) {
  EXPECT_EQ(EditDistance("duration", "duration"), 0);
  EXPECT_EQ(EditDistance("durration", "duration"), 1);  // an insertion
  EXPECT_EQ(EditDistance("duraiton", "duration"), 1);   // a swap of neighbours
  EXPECT_EQ(EditDistance("Kp", "kp"), 0);               // case is ignored
  EXPECT_EQ(EditDistance("", "abc"), 3);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(ClosestName("lnk", {"link", "force", "point"}), "link");
  EXPECT_EQ(ClosestName("link_9", {"link_1", "link_2", "link_3"}), "");  // equally near: none
  EXPECT_EQ(ClosestName("velocity", {"link", "force", "point"}), "");    // too far
  EXPECT_EQ(DidYouMean("demoo", {"model", "run", "demo", "push"}), " (did you mean 'demo'?)");
}

TEST(ScenarioErrors, UnknownPushLink) {
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{duration: 1, link: link_9, force: [1, 0, 0]}]\n"),
                           "pushes[0].link: unknown link 'link_9'");
  EXPECT_ERROR_STARTS_WITH(With("pushes: [{duration: 1, link: base_link, force: [1, 0, 0]}]\n"),
                           "pushes[0].link: 'base_link' is the fixed base");
}

TEST(ScenarioErrors, DuplicateObstacleName) {
  EXPECT_ERROR_STARTS_WITH(
      With(
          "scene:\n  obstacles:\n    - {name: a, shape: sphere, radius: 0.1, position: [0, 0, 0]}\n"
          "    - {name: a, shape: sphere, radius: 0.1, position: [1, 0, 0]}\n"),
      "scene.obstacles[1].name: 'a' is already the name of scene.obstacles[0]");
}

TEST(ScenarioErrors, YamlSyntaxErrorNamesTheLine) {
  const std::string message = ErrorOf("name: a\nduration: 1\nrobot: {initial_q: [0, 0\n");
  EXPECT_TRUE(StartsWith(message, "(top level): YAML syntax error at line ")) << message;
  const std::string bad_indent = ErrorOf("name: a\nduration: 1\n  robot: 3\n");
  EXPECT_TRUE(StartsWith(bad_indent, "(top level): YAML syntax error at line 3")) << bad_indent;
}

// Found by tests/fuzz/fuzz_scenario: yaml-cpp 0.7's LoadAll looped for ever (allocating) on these.
TEST(ScenarioErrors, StrayCommaIsASyntaxErrorNotAHang) {
  for (const char* text : {",", "name: a\n,\n", ", -0.9, 0.0, 1.3, 0on: {delta: [0.0,!0.3]}\n"}) {
    const std::string message = ErrorOf(text);
    EXPECT_TRUE(StartsWith(message, "(top level): ")) << message;
  }
  EXPECT_TRUE(StartsWith(ErrorOf("name: a\n---\nname: b\n---\nname: c\n"),
                         "(top level): expected one YAML document, got 3"));
}

// Found by tests/fuzz/fuzz_scenario: a NUL in a key cut the message (what()) short of its reason.
TEST(ScenarioErrors, ControlCharactersInKeysAreEscaped) {
  const std::string message = ErrorOf(std::string("name: a\nd") + '\0' + "0k: 1\n");
  EXPECT_TRUE(StartsWith(message, "d\\x00k: unknown key")) << message;
  EXPECT_EQ(message.find('\0'), std::string::npos);
}

TEST(ScenarioErrors, FileNotFound) {
  const std::string path = "/nonexistent/dir/missing.yaml";
  try {
    LoadScenarioFile(path);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    // The caller names the file once ("hrisim run: PATH: ..."), as for every other error.
    EXPECT_EQ(std::string(e.what()), "cannot open scenario file (No such file or directory)");
  }
}

TEST(ScenarioErrors, FileErrorsAreTheParserErrors) {
  const auto path = std::filesystem::temp_directory_path() / "hrisim_scenario_test_bad.yaml";
  {
    std::ofstream out(path);
    out << "name: a\nduration: -1\n";
  }
  try {
    LoadScenarioFile(path.string());
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), "duration: -1 is outside (0, 3600] s");
  }
  std::filesystem::remove(path);
}

// Every key with every kind of value: each is either taken (those listed below, where the value
// has the key's type and range) or refused with a ScenarioError whose message starts with the
// key's path, never with another exception. The nested wrong types are refused at their own path.
TEST(ScenarioErrors, WrongNodeTypesAreRefusedNamingTheirKey) {
  const char* values[] = {"~",  "1",  "-3",     "abc",   "[1, 2, 3]",
                          "[]", "{}", "{a: 1}", "[[1]]", "true"};
  const char* keys[] = {"name",  "description", "duration", "control_period", "physics_substeps",
                        "plant", "robot",       "task",     "controller",     "trajectory",
                        "scene", "pushes",      "expect"};
  // What is taken: a scalar as a string; a positive number of seconds or substeps in range; an
  // empty (or absent) block, whose defaults stand.
  const std::set<std::string> taken = {"name: 1",          "name: -3",
                                       "name: abc",        "name: true",
                                       "description: 1",   "description: -3",
                                       "description: abc", "description: true",
                                       "duration: 1",      "physics_substeps: 1",
                                       "task: ~",          "task: {}",
                                       "controller: ~",    "controller: {}",
                                       "trajectory: ~",    "trajectory: {}",
                                       "scene: ~",         "scene: {}",
                                       "pushes: ~",        "pushes: []",
                                       "expect: ~",        "expect: {}"};
  const auto names_key = [](const std::string& message, const std::string& key) {
    return message.size() > key.size() && message.compare(0, key.size(), key) == 0 &&
           std::string(":.[").find(message[key.size()]) != std::string::npos;
  };
  std::set<std::string> parsed;
  int refused = 0;
  for (const char* key : keys) {
    for (const char* value : values) {
      const std::string entry = std::string(key) + ": " + value;
      std::string yaml = entry + "\n";
      if (std::string(key) != "name") yaml += "name: n\n";
      if (std::string(key) != "duration") yaml += "duration: 2\n";
      if (std::string(key) != "robot") yaml += "robot: {initial_q: [0, 0, 0, 0, 0, 0, 0]}\n";
      try {
        ParseScenario(yaml);
        parsed.insert(entry);
      } catch (const ScenarioError& e) {
        ++refused;
        EXPECT_TRUE(names_key(e.what(), key)) << entry << " -> " << e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << entry << ": not a ScenarioError: " << e.what();
      }
    }
  }
  EXPECT_EQ(parsed, taken);
  EXPECT_EQ(refused, 13 * 10 - static_cast<int>(taken.size()));

  // Wrong types below the top level, each in a scenario that is otherwise valid, and the path the
  // message must start with.
  const std::string name_duration = "name: n\nduration: 2\n";
  const std::string robot = "robot: {initial_q: [0, 0, 0, 0, 0, 0, 0]}\n";
  const std::vector<std::pair<std::string, std::string>> nested = {
      {name_duration + "robot: {initial_q: {a: 1}}\n", "robot.initial_q:"},
      {name_duration + "robot: {initial_q: [[0], 0, 0, 0, 0, 0, 0]}\n", "robot.initial_q"},
      {name_duration + "robot: {urdf: [a], initial_q: [0, 0, 0, 0, 0, 0, 0]}\n", "robot.urdf:"},
      {name_duration + robot + "task: {axes: [[x]]}\n", "task.axes[0]:"},
      {name_duration + robot + "task: {axes: {x: 1}}\n", "task.axes:"},
      {name_duration + robot + "controller: {Dv: [[1], 1, 1, 1, 1]}\n", "controller.Dv[0]:"},
      {name_duration + robot + "trajectory: {position: [1]}\n", "trajectory.position:"},
      {name_duration + robot + "trajectory: {orientation: {to: {w: 1}}}\n",
       "trajectory.orientation.to:"},
      {name_duration + robot + "scene: {obstacles: [[1]]}\n", "scene.obstacles[0]:"},
      {name_duration + robot + "scene: {obstacles: [~]}\n", "scene.obstacles[0]:"},
      {name_duration + robot + "scene: {obstacles: [{shape: [box]}]}\n",
       "scene.obstacles[0].shape:"},
      {name_duration + robot + "pushes: [~]\n", "pushes[0]:"},
      {name_duration + robot + "pushes: [{link: [1], duration: 1, force: [1, 0, 0]}]\n",
       "pushes[0].link:"},
      {name_duration + robot + "expect: {max_position_error: [1]}\n", "expect.max_position_error:"},
      {name_duration + robot + "? [a]\n: 1\n", "(top level): keys must be plain strings"},
      {name_duration + robot + "&a [*a]\n", "(top level): YAML syntax error"},
  };
  for (const auto& [yaml, path] : nested) {
    const std::string message = ErrorOf(yaml);
    EXPECT_TRUE(StartsWith(message, path)) << yaml << " -> " << message;
  }
}

}  // namespace

TEST(Scenario, RecordedInputsParseToTheirValuesExactly) {
  const hrisim::hri::Scenario s = ParseScenario(
      With("inputs:\n"
           "  - {t: 0.5, push: {id: 4294967297, client: 7, link: link_4, force: [0, 12.5, 0],\n"
           "                    duration: 0.4, profile: fade, force_clamped: true}}\n"
           "  - {t: 0.5, end_client: 7}\n"
           "  - {t: 1.0, take_control: true}\n"
           "  - {t: 1.0, target: {id: 3, position: [0.5, 0.1, 0.4],\n"
           "                      orientation: [0.70710678118654757, 0.70710678118654757, 0, 0]}}\n"
           "  - {t: 1.2, twist: {id: 4, linear: [0.1, 0, 0], angular: [0, 0, 0.2], frame: tool,\n"
           "                     hold: 0.1}}\n"
           "  - {t: 1.5, teleop_stop: true}\n"));
  using Kind = hrisim::hri::SessionInput::Kind;
  ASSERT_EQ(s.inputs.size(), 6u);
  EXPECT_EQ(s.inputs[0].input.kind, Kind::kPush);
  EXPECT_EQ(s.inputs[0].input.push.id, 4294967297u);
  EXPECT_EQ(s.inputs[0].input.push.client, 7u);
  EXPECT_EQ(s.inputs[0].input.push.link_index, 3);
  EXPECT_EQ(s.inputs[0].input.push.force[1], 12.5);
  EXPECT_LT(s.inputs[0].input.push.start, 0.0);  // the tick that takes it in
  EXPECT_EQ(s.inputs[0].input.push.profile, hrisim::hri::PushProfile::kFade);
  EXPECT_TRUE(s.inputs[0].input.push.force_clamped);
  EXPECT_EQ(s.inputs[1].input.kind, Kind::kEndClient);
  EXPECT_EQ(s.inputs[1].input.client, 7u);
  EXPECT_EQ(s.inputs[2].input.kind, Kind::kTakeControl);
  EXPECT_EQ(s.inputs[3].input.kind, Kind::kTarget);
  EXPECT_EQ(s.inputs[3].input.values[3], 0.70710678118654757);  // as written, not normalised
  EXPECT_EQ(s.inputs[4].input.kind, Kind::kTwist);
  EXPECT_TRUE(s.inputs[4].input.tool_frame);
  EXPECT_EQ(s.inputs[4].input.values[5], 0.2);
  EXPECT_EQ(s.inputs[5].input.kind, Kind::kTeleopStop);
}

TEST(ScenarioErrors, RecordedInputs) {
  EXPECT_ERROR_STARTS_WITH(With("inputs: [{t: 1, push: {id: 1, link: link_9, duration: 1}}]\n"),
                           "inputs[0].push.link: unknown link 'link_9'");
  EXPECT_ERROR_STARTS_WITH(
      With("inputs: [{t: 2, take_control: true}, {t: 1, teleop_stop: true}]\n"),
      "inputs[1].t: inputs must be in time order");
  EXPECT_ERROR_STARTS_WITH(With("inputs: [{t: 1, take_control: true, teleop_stop: true}]\n"),
                           "inputs[0]: give exactly one of push, end_client");
  EXPECT_ERROR_STARTS_WITH(With("inputs: [{t: 11, take_control: true}]\n"),
                           "inputs[0].t: 11 s is after");
  EXPECT_ERROR_STARTS_WITH(With("inputs: [{t: 1, target: {position: [4, 0, 0]}}]\n"),
                           "inputs[0].target.position:");
  EXPECT_ERROR_STARTS_WITH(
      With("inputs: [{t: 1, target: {position: [0.5, 0, 0.4], orientation: [1, 1, 0, 0]}}]\n"),
      "inputs[0].target.orientation: norm 1.41");
  // The live admission's tolerance (0.01): a target it took reads back from the scenario it
  // became.
  EXPECT_NO_THROW(ParseScenario(With(
      "inputs: [{t: 1, target: {position: [0.5, 0, 0.4], orientation: [1.009, 0, 0, 0]}}]\n")));
  EXPECT_ERROR_STARTS_WITH(
      With("inputs: [{t: 1, target: {position: [0.5, 0, 0.4], orientation: [1.011, 0, 0, 0]}}]\n"),
      "inputs[0].target.orientation: norm 1.011 is not within 0.01 of 1");
  EXPECT_ERROR_STARTS_WITH(With("inputs: [{t: 1, twist: {linear: [3, 0, 0]}}]\n"),
                           "inputs[0].twist.linear:");
  EXPECT_ERROR_STARTS_WITH(With("inputs: [{t: 1, end_client: -3}]\n"),
                           "inputs[0].end_client: expected a whole number >= 0");
  EXPECT_ERROR_STARTS_WITH(With("inputs: [{t: 1, push: {id: 1, link: link_4, duration: 9}}]\n"),
                           "inputs[0].push.duration:");
}

TEST(ScenarioController, EachLawReadsItsOwnGains) {
  Scenario s = ParseScenario(kMinimal);
  EXPECT_EQ(s.controller.type, "null_space_compliance");
  s =
      ParseScenario(With("controller: {type: cartesian_impedance, K: [100, 200, 300], Kr: 40, "
                         "Dn: 3}\n"));
  EXPECT_EQ(s.controller.type, "cartesian_impedance");
  ASSERT_TRUE(s.controller.cartesian.stiffness.has_value());
  EXPECT_EQ(*s.controller.cartesian.stiffness, Eigen::Vector3d(100, 200, 300));
  EXPECT_EQ(s.controller.cartesian.rotational_stiffness, 40.0);
  EXPECT_EQ(s.controller.cartesian.null_damping, 3.0);
  EXPECT_FALSE(s.controller.cartesian.damping.has_value());  // matched to the paper's at run time
  s = ParseScenario(With("controller: {type: joint_impedance, K: 50, D: [1, 2, 3, 4, 5, 6, 7]}\n"));
  EXPECT_EQ(s.controller.type, "joint_impedance");
  EXPECT_EQ(*s.controller.joint.stiffness, hrisim::control::Vector7::Constant(50.0));
  EXPECT_EQ((*s.controller.joint.damping)[6], 7.0);
  s = ParseScenario(With("controller: {type: external, timeout: 0.5, max_age: 4}\n"));
  EXPECT_EQ(s.controller.type, "external");
  EXPECT_EQ(s.controller.external.timeout, 0.5);
  EXPECT_EQ(s.controller.external.max_age, 4);
}

TEST(ScenarioController, AGainOfAnotherLawIsNamedAsSuch) {
  EXPECT_ERROR_STARTS_WITH(
      With("controller: {type: joint_impedance, Kp: 100}\n"),
      "controller.Kp: a gain of null_space_compliance, not of joint_impedance (controller.type); "
      "its keys: type, K, D");
  EXPECT_ERROR_STARTS_WITH(With("controller: {Kn: 3}\n"),
                           "controller.Kn: a gain of cartesian_impedance, not of "
                           "null_space_compliance");
  EXPECT_ERROR_STARTS_WITH(With("controller: {type: pid}\n"),
                           "controller.type: 'pid' is not one of null_space_compliance, "
                           "cartesian_impedance, joint_impedance, external");
  EXPECT_ERROR_STARTS_WITH(With("controller: {type: joint_impedance, K: [1, 2]}\n"),
                           "controller.K: expected a number or 7 numbers (one per joint), got 2");
  EXPECT_ERROR_STARTS_WITH(With("controller: {type: cartesian_impedance, Kr: -1}\n"),
                           "controller.Kr: -1 N m/rad must be >= 0");
  EXPECT_ERROR_STARTS_WITH(With("controller: {type: external, timeout: 0}\n"),
                           "controller.timeout: 0 is outside (0, 60] s");
  EXPECT_ERROR_STARTS_WITH(With("controller: {type: cartesian_impedance, bogus: 1}\n"),
                           "controller.bogus: unknown key");
}
