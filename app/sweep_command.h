// `hrisim sweep FILE --out DIR [-j N]`: the runs of a sweep file on worker processes of this
// command, or as a Slurm job array (docs/SWEEP.md).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace hrisim::app {

/// Options of `hrisim sweep`.
struct SweepOptions {
  std::string file;  ///< the sweep file
  std::string out;   ///< default runs/sweep-<name>-<timestamp>
  int jobs = 0;      ///< worker processes; 0: the cores
  long show = -1;    ///< >= 0: print that run's scenario and exit
  bool resume = false;
  bool no_figures = false;
  double timeout = 0.0;  ///< wall s per run; 0: the sweep file's
  bool slurm = false;
  std::string partition, time;
  int max_parallel = 0;    ///< array tasks at once; 0: no limit
  long tasks_per_job = 0;  ///< runs per array task; 0: chosen so the array has at most 1000 tasks
  bool allow_local_dir = false;
  std::string collect;  ///< --collect DIR
  bool wait = false;
  bool worker = false;   ///< internal: run indices read from stdin
  std::string task;      ///< internal: an array task's sweep folder
  long task_index = -1;  ///< internal: the array task's index
};

/// Adds the `sweep` subcommand to `app`.
CLI::App* AddSweepCommand(CLI::App& app, SweepOptions& options);

/// Runs the command; exit 0 when every run has a result that ran to its end, 1 when one has none
/// or crashed, timed out or failed, 2 for bad input, 3 for a Slurm task on another build.
int RunSweepCommand(const SweepOptions& options);

}  // namespace hrisim::app
