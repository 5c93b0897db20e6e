#include "scenarios/scenario_options.h"

#include "hrisim/control/robot_description.h"
#include "hrisim/control/task_analysis.h"

namespace hrisim::hri {
namespace {

// The tool floor of the null-space guard sits this far above the table top (z = 0): the tool's
// radius plus a margin, m.
constexpr double kToolFloorAboveTable = 0.05;

}  // namespace

control::ControllerOptions ControllerOptionsOf(const Scenario& scenario,
                                               const control::RobotModel& model,
                                               const std::vector<control::Vector7>& path) {
  control::ControllerOptions options;
  options.task = scenario.task;
  options.period = scenario.control_period;
  options.gains = scenario.controller.gains;
  options.guard.enabled = scenario.controller.null_space_guard;
  if (scenario.scene.table) options.guard.floor_height = kToolFloorAboveTable;
  const ControllerSettings& settings = scenario.controller;
  options.law = settings.type;
  options.external = settings.external;
  options.external.urdf = scenario.robot.urdf;
  if (settings.type == "null_space_compliance") {
    options.free_joints = control::ChooseFreeJoints(model, options.task, path);
    if (settings.choose_kgamma) {
      options.gains.kgamma = control::ChooseKgamma(model, options.task, options.gains, path);
    }
    return options;
  }
  // The baselines: gains matched to the paper's at the start posture, then the scenario's own.
  const control::MatchedImpedanceGains matched =
      control::MatchImpedanceGains(model, options.task, options.gains, scenario.robot.initial_q);
  options.cartesian = matched.cartesian;
  options.joint = matched.joint;
  const CartesianImpedanceSettings& c = settings.cartesian;
  if (c.stiffness) options.cartesian.stiffness = *c.stiffness;
  if (c.damping) options.cartesian.damping = *c.damping;
  if (c.rotational_stiffness) options.cartesian.rotational_stiffness = *c.rotational_stiffness;
  if (c.rotational_damping) options.cartesian.rotational_damping = *c.rotational_damping;
  if (c.null_stiffness) options.cartesian.null_stiffness = *c.null_stiffness;
  if (c.null_damping) options.cartesian.null_damping = *c.null_damping;
  if (settings.joint.stiffness) options.joint.stiffness = *settings.joint.stiffness;
  if (settings.joint.damping) options.joint.damping = *settings.joint.damping;
  return options;
}

std::shared_ptr<const control::RobotDescription> ParsedRobot(const Scenario& scenario) {
  const auto& robot = scenario.robot.description;
  return robot && robot->source() == scenario.robot.urdf ? robot : nullptr;
}

control::RobotModel PlantModelOf(const Scenario& scenario) {
  const std::shared_ptr<const control::RobotDescription> robot = ParsedRobot(scenario);
  return (robot ? control::RobotModel::FromDescription(*robot)
                : control::RobotModel::FromUrdfFile(scenario.robot.urdf))
      .WithDriveInertiaScale(scenario.robot.drive_inertia_scale)
      .WithDriveModel(scenario.robot.drive_model);
}

physics::WorldOptions WorldOptionsOf(const Scenario& scenario, const control::RobotModel& model,
                                     double substep) {
  physics::WorldOptions options;
  options.robot = ParsedRobot(scenario);
  options.urdf_path = scenario.robot.urdf;
  options.drive_inertia_scale = scenario.robot.drive_inertia_scale;
  options.drive_model = scenario.robot.drive_model;
  options.initial_q = scenario.robot.initial_q;
  options.step_dt = substep;
  options.table = scenario.scene.table;
  options.joint_friction = scenario.robot.joint_friction;
  // The URDF's identified drive friction, scaled to the residue the joint torque loop leaves.
  options.coulomb_friction = scenario.robot.friction_scale * model.coulomb_frictions();
  options.viscous_friction = scenario.robot.friction_scale * model.viscous_frictions();
  options.obstacles = scenario.scene.obstacles;
  return options;
}

}  // namespace hrisim::hri
