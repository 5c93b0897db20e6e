// A scenario turned into the controller's and the Bullet world's options: the one place where
// scenario keys become control:: and physics:: settings.
#pragma once

#include <vector>

#include "hrisim/control/controller.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/physics/bullet_world.h"

namespace hrisim::hri {

/// The robot description read when `scenario` was parsed, while robot.urdf still names the file it
/// was read from; nullptr otherwise (then the URDF is read again).
std::shared_ptr<const control::RobotDescription> ParsedRobot(const Scenario& scenario);

/// The plant's model of `scenario` (the parsed description's, else robot.urdf read), with the
/// scenario's drive inertia scale and drive model. Throws control::ModelError.
control::RobotModel PlantModelOf(const Scenario& scenario);

/// The controller's options for `scenario`, with `model` the controller's own model and `path`
/// samples of q_d over the run (the free joints and, unless given, K_gamma are chosen along it).
control::ControllerOptions ControllerOptionsOf(const Scenario& scenario,
                                               const control::RobotModel& model,
                                               const std::vector<control::Vector7>& path);

/// The Bullet world's options for `scenario`, with the plant's `model` (its friction tables) and
/// a physics step of `substep` s.
physics::WorldOptions WorldOptionsOf(const Scenario& scenario, const control::RobotModel& model,
                                     double substep);

}  // namespace hrisim::hri
