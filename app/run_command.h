// `hrisim run SCENARIO [--out DIR]`: a scenario as fast as possible, with its log, summary and
// figures.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace hrisim::app {

/// Options of `hrisim run`.
struct RunOptions {
  std::string scenario;  ///< file path (or relative to assets/scenarios)
  std::string out;       ///< default runs/<name>-<timestamp>
  bool no_figures = false;
  std::string record;  ///< a ROS 2 bag folder to record into ("" for none)
  bool force = false;  ///< replace an existing bag folder
};

/// Adds the `run` subcommand to `app`.
CLI::App* AddRunCommand(CLI::App& app, RunOptions& options);

/// Runs a scenario; exit 0 when every check passes, 1 when one fails, 2 for bad input or output.
int RunRunCommand(const RunOptions& options);

}  // namespace hrisim::app
