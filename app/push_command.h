// `hrisim push --link L --force FX FY FZ [--point X Y Z] [--torque TX TY TZ] [--duration S]
// [--domain N] [--timeout S]`: one push over DDS, held (deadman liveliness) while it lasts.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace hrisim::app {

/// Options of `hrisim push` (numbers as given, validated by RunPushCommand).
struct PushOptions {
  std::string link;
  std::vector<std::string> force, point, torque;
  std::string duration = "1.0";  ///< s, (0, 5]
  int domain = -1;               ///< -1: ROS_DOMAIN_ID when set, else 0
  std::string timeout = "5.0";   ///< s to wait for the simulator's report
};

/// Adds the `push` subcommand to `app`.
CLI::App* AddPushCommand(CLI::App& app, PushOptions& options);

/// Sends the push and waits for the simulator's status to report it applied, then holds it for
/// its duration. Exit 0 once applied (after its duration), 1 on timeout, rejection or interrupt,
/// 2 for bad arguments (the message names the argument).
int RunPushCommand(const PushOptions& options);

}  // namespace hrisim::app
