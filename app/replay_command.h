// `hrisim replay DIR`: a recorded session run again from its inputs at their ticks, with the
// outputs of `hrisim run`; `--to-scenario` turns a recorded session into a scenario.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "video_output.h"

namespace hrisim::app {

/// Options of `hrisim replay`.
struct ReplayOptions {
  std::string bag;  ///< the recording's folder
  std::string out;  ///< default runs/replay-<name>-<timestamp>
  bool realtime = false;
  bool no_figures = false;
  std::string to_scenario;  ///< scenario file to write ("" for none)
  int segment = 1;          ///< which recorded session --to-scenario converts, 1-based
  double margin = 10.0;     ///< % on each recorded maximum of the expect block
  bool force = false;       ///< replace existing outputs
  int domain = -1;          ///< DDS domain of an external controller; -1: ROS_DOMAIN_ID, else 0
  VideoArguments video;
};

/// Adds the `replay` subcommand to `app`.
CLI::App* AddReplayCommand(CLI::App& app, ReplayOptions& options);

/// Replays; exit 0 when the trajectory is bit-identical to the recording's, 1 when it differs (or
/// the recording has no hash to compare), 2 for a bad recording, argument or output.
int RunReplayCommand(const ReplayOptions& options);

}  // namespace hrisim::app
