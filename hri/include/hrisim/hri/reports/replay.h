// Replaying a recorded session (README, "Replay"): a bag's sessions rebuilt from their scenarios,
// each input applied again before the tick that took it, so that the trajectory is bit-identical
// (the same trajectory hash as the recording); and a recorded session turned into a scenario.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/scenarios/scenario.h"

namespace hrisim::control {
class ControlLawRegistry;
}
#include "hrisim/hri/simulation/session.h"

namespace hrisim::hri {

/// One session of a recording: its scenario, the ticks it ran, its inputs (pause and resume
/// included; the swap that ended it excluded).
struct RecordedSegment {
  std::shared_ptr<const Scenario> scenario;
  long ticks = 0;
  std::vector<JournalEntry> inputs;
};

/// A recording read back and checked.
struct Recording {
  std::string dir;
  std::string version;            ///< hrisim version that recorded it
  int format = kRecordingFormat;  ///< custom_data.hrisim_recording
  /// The basis its hashes start from (format 1: kFormat1HashBasis).
  std::uint64_t hash_basis() const { return format == 1 ? kFormat1HashBasis : kFnv1aBasis; }
  std::vector<RecordedSegment> segments;
  std::optional<std::uint64_t> trajectory_hash;  ///< none when the recording has no end
  bool exact = false;  ///< no input was lost and the recording ended normally
  std::map<std::string, std::string> custom;  ///< metadata.yaml custom_data
};

/// Reads DIR and checks it: a bag hrisim can read (not truncated or corrupt), of its own format
/// or an older one, made with the robot installed here, with inputs in tick order. Throws
/// BagError saying what is wrong.
Recording LoadRecording(const std::string& dir);

/// Runs a recording's sessions again, one after the other.
class Replayer {
 public:
  /// Called with the session and its segment index (0 first).
  using Callback = std::function<void(const Session&, std::size_t segment)>;
  /// `laws` adds to the built-in laws the sessions are built with (the DDS layer's "external");
  /// null: the built-in ones.
  explicit Replayer(const Recording& recording,
                    std::shared_ptr<const control::ControlLawRegistry> laws = nullptr)
      : recording_(recording), laws_(std::move(laws)), hash_(recording.hash_basis()) {}
  /// Runs every segment: `on_start` before a session's first tick, `on_tick` after each tick,
  /// `on_end` after its last; `realtime` paces the ticks to the wall clock (pauses are skipped).
  /// Throws ScenarioError when a session cannot be built.
  void Run(const Callback& on_start, const Callback& on_tick, const Callback& on_end,
           bool realtime = false);
  /// Hash of every tick of every segment in order (compare with Recording::trajectory_hash).
  std::uint64_t trajectory_hash() const { return hash_.value(); }
  long ticks() const { return ticks_; }

 private:
  const Recording& recording_;
  std::shared_ptr<const control::ControlLawRegistry> laws_;
  TrajectoryHash hash_;
  long ticks_ = 0;
};

/// Turns one recorded segment into scenario YAML: its scenario with `duration` set to the ticks it
/// ran, its inputs as `inputs` at their tick times (after the scenario's own `inputs` of earlier
/// ticks, before those of the same tick, as the session applied them), scripted pushes and
/// commands past the end left out, and an `expect` block from `metrics` (the segment's replay) with
/// `margin` (relative, e.g. 0.1) on each maximum. `source` names where it came from in the file's
/// first comment.
std::string ScenarioFromSegment(const RecordedSegment& segment, const RunMetrics& metrics,
                                double margin, const std::string& source);

}  // namespace hrisim::hri
