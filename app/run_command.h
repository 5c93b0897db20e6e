// `hrisim run SCENARIO [--out DIR] [--domain N]`: a scenario as fast as possible, with its log,
// summary and figures (an external controller answers each tick in lockstep over DDS).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "video_output.h"

namespace hrisim::hri {
struct Scenario;
class Recorder;
class Session;
}  // namespace hrisim::hri

namespace hrisim::app {

/// Options of `hrisim run`.
struct RunOptions {
  std::string scenario;  ///< file path (or relative to assets/scenarios)
  std::string out;       ///< default runs/<name>-<timestamp>
  bool no_figures = false;
  std::string record;  ///< a ROS 2 bag folder to record into ("" for none)
  bool force = false;  ///< replace an existing bag folder or video file
  VideoArguments video;
  std::string controller;  ///< overrides the scenario's controller.type ("" keeps it)
  int domain = -1;  ///< DDS domain of controller.type: external; -1: ROS_DOMAIN_ID, else 0
};

/// Adds the `run` subcommand to `app`.
CLI::App* AddRunCommand(CLI::App& app, RunOptions& options);

/// Closes a run's log, draws its figures (when `figures`) and writes summary.json last; returns
/// whether every check passed. Throws hri::OutputError; `command` prefixes the warnings.
bool FinishRunOutputs(const hri::Scenario& scenario, hri::Recorder& recorder, double wall,
                      const hri::Session& session, bool figures, const std::string& command);

/// Runs a scenario; exit 0 when every check passes, 1 when one fails, 2 for bad input or output.
int RunRunCommand(const RunOptions& options);

}  // namespace hrisim::app
