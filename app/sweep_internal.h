// The parts of `hrisim sweep` its local pool (sweep_command.cpp) and its Slurm array
// (sweep_slurm.cpp) share. Internal to app/.
#pragma once

#include <chrono>
#include <deque>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "hrisim/hri/scenarios/sweep.h"
#include "sweep_command.h"

namespace hrisim::app::sweep_internal {

using Clock = std::chrono::steady_clock;

/// The sweep's manifest in DIR (the sweep file's hash, the build, the assets).
inline constexpr const char* kManifest = "sweep.json";
/// A Slurm array of at most this many tasks when --tasks-per-job is not given (MaxArraySize's
/// default is 1001).
inline constexpr long kMaxArrayTasks = 1000;

/// Seconds since `since`.
double Seconds(Clock::time_point since);
/// This executable's path.
std::string SelfExe();
/// Writes `text` to `path` through a temporary file and a rename.
void WriteFileAtomically(const std::string& path, const std::string& text);
/// FNV-1a (64 bit, hex) of this executable: the build, beyond its version number.
std::string ExecutableHash();
/// DIR's manifest, if it has one.
std::optional<nlohmann::json> ReadManifest(const std::string& dir);
/// Makes DIR and its manifest, or checks that DIR holds this sweep when resuming; exit code or 0.
int PrepareDir(const hri::Sweep& sweep, const std::string& file, const std::string& dir,
               bool resume, nlohmann::json& manifest);
/// results.csv, summary.json and the figures; prints the summary line. Exit 0 when every run has
/// a result that ran to its end.
int Finish(const hri::Sweep& sweep, const std::string& dir, bool figures, double wall);
/// The runs of [first, end) without a result in DIR/runs/.
std::deque<long> Pending(const std::string& dir, long first, long end);

/// What a pool of workers did.
struct PoolOutcome {
  bool interrupted = false;
  long finished = 0;
};
/// Runs `pending` on `jobs` workers; each result lands in DIR/runs/ (a crash or a timeout
/// written there). Ctrl-C (SIGINT) or SIGTERM stops the workers and returns.
PoolOutcome RunPool(const hri::Sweep& sweep, const std::string& file, const std::string& dir,
                    std::deque<long> pending, int jobs, double timeout, long total, long already);

/// Writes DIR/slurm/job.sh and submits one array of the pending runs; exit code.
int SubmitSlurm(const hri::Sweep& sweep, const SweepOptions& options, const std::string& dir);
/// One array task: checks its build and assets against the submitter's, then runs its share.
int RunTask(const SweepOptions& options);
/// `--collect DIR [--wait]`: gathers an array's results; exit code.
int Collect(const SweepOptions& options);

}  // namespace hrisim::app::sweep_internal
