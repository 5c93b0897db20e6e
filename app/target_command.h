// `hrisim target --position X Y Z [--quat W X Y Z | --rpy R P Y] [--timeout S] [--tolerance M]
// [--angle-tolerance RAD] [--domain N]`: sends one tool target over DDS (rt/hrisim/target) and
// waits for the tool to reach it.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace hrisim::app {

/// Options of `hrisim target` (numbers as given, validated by RunTargetCommand).
struct TargetOptions {
  std::vector<std::string> position, quat, rpy;
  std::string timeout = "10";             ///< s, (0, 3600]
  std::string tolerance = "0.005";        ///< m, (0, 1]
  std::string angle_tolerance = "0.035";  ///< rad, (0, pi]
  int domain = -1;                        ///< -1: ROS_DOMAIN_ID when set, else 0
};

/// Adds the `target` subcommand to `app`.
CLI::App* AddTargetCommand(CLI::App& app, TargetOptions& options);

/// Sends the target (again every 0.2 s, which keeps this client the owner) until the tool is
/// within tolerance of it. Exit 0 once there, 1 on timeout, refusal (another source owns the
/// target, a reflex holds the arm, the target was moved into the workspace) or interrupt, 2 for
/// bad arguments (the message names the argument and its range).
int RunTargetCommand(const TargetOptions& options);

}  // namespace hrisim::app
