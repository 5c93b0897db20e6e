// Logs and results of a run (README, "Run outputs"): DIR/log.csv, DIR/summary.json and
// the metrics behind the scenario's pass criteria.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/control/error.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/push.h"
#include "hrisim/hri/simulation/session.h"
#include "hrisim/hri/simulation/session_input.h"

namespace hrisim::hri {

/// The output folder cannot be written (missing permission, disk full); the message names the file.
class OutputError : public hrisim::Error {
 public:
  using hrisim::Error::Error;
};

/// One pass criterion and its outcome.
struct Check {
  std::string name;
  double limit = 0.0;
  double value = 0.0;
  bool passed = false;
};

/// Running metrics of a run, updated every tick (no file needed).
class RunMetrics {
 public:
  explicit RunMetrics(const Scenario& scenario);
  /// Adds one tick.
  void Add(const TickRecord& record);
  /// The checks of the scenario's `expect` block, those of its `regression` block (named
  /// "regression.<key>"), and "reflexes": no reflex that `expect` does not allow.
  std::vector<Check> Checks() const;
  /// Hash (FNV-1a, 64 bit, hex) of q and dq of every tick: equal runs give equal hashes.
  std::string trajectory_hash() const;
  /// The same hash as a number.
  std::uint64_t trajectory_hash_value() const { return hash_.value(); }

  long ticks = 0;
  double sim_time = 0.0;
  double max_position_error = 0.0, sum_sq_position_error = 0.0, final_position_error = 0.0;
  double max_orientation_error = 0.0, final_orientation_error = 0.0;  ///< rad
  double final_joint_error = 0.0;
  double sum_sq_observer_error = 0.0;
  double max_push_force = 0.0;
  long contact_ticks = 0, tool_contact_ticks = 0, saturated_ticks = 0, dls_ticks = 0;
  long safe_mode_ticks = 0;
  long non_finite_ticks = 0;  ///< ticks whose q, dq or tau held a NaN or an infinity
  /// rad past the nearest position limit, the worst joint and tick (0 while inside them).
  double max_joint_limit_excess = 0.0;
  std::map<std::string, long> contact_pair_ticks;  ///< ticks per touching pair
  std::vector<control::Reflex> reflexes;           ///< in the order they tripped
  double rms_position_error() const;
  double observer_error_rms() const;

 private:
  void AddChecks(const Expectations& e, const std::string& prefix,
                 std::vector<Check>& checks) const;
  Scenario scenario_;
  TrajectoryHash hash_;
  Eigen::Matrix<double, 7, 1> lower_, upper_;  // the robot's position limits, rad
  bool has_limits_ = false;
};

/// Writes log.csv row by row (formatted and written on its own thread, in tick order) and
/// summary.json at the end.
class Recorder {
 public:
  /// Creates `out_dir` (and parents) and opens log.csv; throws OutputError.
  Recorder(const Scenario& scenario, const std::string& out_dir);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Appends one tick to log.csv and the metrics; throws OutputError once writing has failed.
  void Record(const TickRecord& record);
  /// Waits for the writer thread and closes log.csv (idempotent; Finish calls it too); throws
  /// OutputError when a row could not be written (the message names the file and the reason).
  void CloseLog();
  /// Closes log.csv and writes summary.json (atomically: a failed write leaves no summary); returns
  /// whether every check passed. Throws OutputError.
  bool Finish(double wall_time_s, const PushCounters& pushes, const std::string& controller_info);
  /// Adds `key` with the JSON value `json` to summary.json (for example the external controller's
  /// counters); throws std::invalid_argument when `json` does not parse or `key` is taken.
  void AddSummarySection(const std::string& key, const std::string& json);
  const RunMetrics& metrics() const { return metrics_; }
  const std::string& out_dir() const { return out_dir_; }

 private:
  void WriteOrThrow(const char* data, std::size_t size);
  void WriteRow(const TickRecord& record);
  void WriterLoop();
  void FlushPending();
  Scenario scenario_;
  std::string out_dir_;
  std::FILE* log_ = nullptr;
  std::vector<char> buffer_;
  RunMetrics metrics_;
  std::vector<TickRecord> pending_;              // filled by the sim thread
  std::deque<std::vector<TickRecord>> batches_;  // handed to the writer thread
  std::mutex mutex_;  // the batches; lock order: a leaf (nothing is taken under it)
  std::condition_variable changed_;
  bool closing_ = false;
  std::string write_error_;  // set by the writer thread
  // AddSummarySection's (key, JSON)
  std::vector<std::pair<std::string, std::string>> sections_;
  std::thread writer_;
};

/// The header of log.csv, in column order.
std::vector<std::string> LogColumns();

}  // namespace hrisim::hri
