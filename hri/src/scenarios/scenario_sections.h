// The section parsers of the scenario loader: each reads one top-level key of a scenario file
// into its part of hrisim::hri::Scenario (yaml_fields.h for the checks).
#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <vector>

#include "hrisim/control/controller.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"

namespace hrisim::hri::scenario_yaml {

/// `robot`: the URDF (loaded), initial_q within its limits, friction and drive options; returns
/// the model with the drive options applied.
control::RobotModel ParseRobot(const YAML::Node& node, RobotSpec& robot);
/// `task`: the constrained axes.
void ParseTask(const YAML::Node& node, control::TaskSelection& task);
/// `controller`: the gains (Dv per row of `task`) and the null-space guard.
void ParseController(const YAML::Node& node, const control::TaskSelection& task,
                     ControllerSettings& settings);
/// `trajectory`: the position and orientation motions.
void ParseTrajectory(const YAML::Node& node, double scenario_duration, Trajectory& trajectory);
/// `teleop`: limits, workspace and timed commands (`out` stays empty when the key is absent).
void ParseTeleop(const YAML::Node& node, double scenario_duration, std::optional<Teleop>& out);
/// `scene`: the table and the obstacles (unique names).
void ParseScene(const YAML::Node& node, Scene& scene);
/// `expect` or `regression` (`section`): the bounds a run must keep.
void ParseExpect(const YAML::Node& node, Expectations& expect, const char* section = "expect");
/// `pushes`: the scripted pushes, within the bounds of a live push.
void ParsePushes(const YAML::Node& list, const control::RobotModel& model, double scenario_duration,
                 std::vector<ScriptedPush>& pushes);
/// `inputs`: the inputs of a recorded session, in time order.
void ParseInputs(const YAML::Node& list, const control::RobotModel& model, double scenario_duration,
                 std::vector<ScriptedInput>& inputs);

}  // namespace hrisim::hri::scenario_yaml
