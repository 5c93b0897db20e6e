// `hrisim compare [--out DIR]`: every built-in control law (and, asked for, an external one in
// another process) on the three case studies and on a set of pushes on the held arm, on both
// plants: one table, one CSV and one figure.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace hrisim::app {

/// Options of `hrisim compare`.
struct CompareOptions {
  std::string out;                  ///< default runs/compare-<timestamp>
  std::vector<std::string> laws;    ///< empty: the built-in laws
  std::vector<std::string> plants;  ///< empty: bullet and ideal
  int jobs = 0;                     ///< threads; 0: the cores
  bool no_figures = false;
  /// The external law's controller, run by sh for each external run with ROS_DOMAIN_ID set;
  /// empty: the shipped example (hrisim_external_controller beside hrisim) with the run's
  /// matched joint gains.
  std::string external_command;
  int domain = -1;  ///< DDS domain of the external runs; -1: ROS_DOMAIN_ID, else 0
};

/// Adds the `compare` subcommand to `app`.
CLI::App* AddCompareCommand(CLI::App& app, CompareOptions& options);

/// Runs the comparison; exit 0 when every run finished, 2 for bad input or output.
int RunCompareCommand(const CompareOptions& options);

}  // namespace hrisim::app
