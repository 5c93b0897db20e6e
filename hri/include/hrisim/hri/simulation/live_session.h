// A live session: the tick loop paced to the wall clock on its own thread (late ticks are caught
// up, never skipped), publishing snapshots, taking pushes from any thread, with pause, resume,
// reset and scenario change. Used by `hrisim demo`.
//
// Threads and what they own:
// - The sim thread (Start; SCHED_FIFO when permitted) owns the running Session, its arbiter and
//   plant, and the lateness record. It takes no lock and waits on no other thread: at the start
//   of each tick it drains a bounded lock-free queue (Boost.Lockfree) of inputs (admitted pushes,
//   the end of a client, pause and resume, a session to swap in), runs the tick and the tick
//   observers, and publishes a snapshot into a lock-free SnapshotBuffer.
// - Callers (DDS listeners, the viewer's server threads, the render thread, tests) may call every
//   public function from any thread. SubmitPush and EndClient run admission (validation, clamps,
//   rate limits, client caps, the verdict) on the caller's thread under `callers_mutex_`, then
//   enqueue. Reset and ChangeScenario build the new Session on the caller's thread and enqueue
//   it; the sim thread swaps it in at a tick boundary and hands the old one back through a second
//   lock-free queue, to be destroyed by the next caller that hands a session over (or the
//   destructor), never on the sim thread.
// - The loop thread (SetLoop) is a caller like the others: it watches the snapshots and, once a
//   finished scenario has held for a while, builds a fresh session and hands it over.
// - Locks: `callers_mutex_` only, taken by callers, never by the sim thread; no lock is held
//   while another is taken. Snapshots, lateness and counters are read lock-free (atomics).
// - The model is shared (model()): a scenario change never destroys a model someone holds.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/push.h"
#include "hrisim/hri/simulation/session.h"
#include "hrisim/hri/simulation/session_input.h"
#include "hrisim/hri/simulation/snapshot.h"
#include "hrisim/hri/simulation/teleop_input.h"

namespace hrisim::hri {

/// Tick lateness statistics (wall clock behind the tick's due time), s.
struct LatenessStats {
  std::uint64_t ticks = 0;
  double max = 0.0;
  double p50 = 0.0, p99 = 0.0, p999 = 0.0;  ///< over the last 100k ticks
  /// Over every tick since Start, from a histogram of 5 us bins (the upper edge of the bin;
  /// lateness beyond 50 ms counts as the maximum).
  double run_p99 = 0.0, run_p999 = 0.0;
  std::uint64_t late_over_period = 0;  ///< ticks late by more than one control period
};

/// Who owns the teleoperation target, and the admission's counters.
struct TeleopOwnership {
  std::string owner;  ///< "" when none
  PushSource source = PushSource::kLocal;
  TeleopCounters counters;
  std::array<std::uint64_t, static_cast<int>(TeleopVerdict::kCount)> by_verdict{};
};

/// Called on the sim thread right after each tick (keep it short, take no lock).
using TickObserver = std::function<void(const Session& session)>;

class LiveSession {
 public:
  /// Builds the session (throws ScenarioError) without starting the thread. A finished scenario
  /// holds its last reference (the session keeps running past its duration in a live demo).
  /// `laws` is handed to every Session it builds (null: the built-in laws).
  explicit LiveSession(const Scenario& scenario,
                       std::shared_ptr<const control::ControlLawRegistry> laws = nullptr);
  ~LiveSession();
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  /// Starts the sim thread; `realtime` paces it to the wall clock, else as fast as possible.
  void Start(bool realtime = true);
  /// Stops and joins the sim thread (idempotent).
  void Stop();

  /// Admits a push on the caller's thread and queues it for the next tick (any thread); start < 0
  /// means the tick that takes it in. The verdict is final: an accepted push will act.
  SubmitResult SubmitPush(const Push& push);
  /// Ends every push of a client at the next tick (any thread).
  void EndClient(const std::string& client_id);
  /// Admits a teleoperation sample (target, twist or take-control) on the caller's thread and
  /// queues it for the next tick (any thread): validation, one owner at a time, no input while a
  /// reflex holds the arm. The first accepted sample switches the scenario to teleoperation.
  TeleopResult SubmitTeleop(const TeleopSample& sample);
  /// Ends the ownership of `client_id` (any thread); when it owned the target, the reference
  /// comes to rest where it is.
  void EndTeleopClient(const std::string& client_id);
  /// The owner and the counters (any thread).
  TeleopOwnership teleop_ownership() const;
  /// The push counts of the whole run, every session (reset, scenario change, restart) summed;
  /// call it after Stop (the sim thread owns the counts while it runs).
  PushCounters run_push_counters() const;
  /// Pauses or resumes the simulation at the next tick (any thread; queued like a push).
  void SetPaused(bool paused);
  /// Restarts the current scenario from its initial state (any thread): the new session is built
  /// on the caller's thread and swapped in at the next tick.
  void Reset();
  /// Switches to another scenario (any thread): built here (throws ScenarioError, leaving the
  /// running session as it was) and swapped in at the next tick.
  void ChangeScenario(const Scenario& scenario);
  /// Restarts a finished scenario by itself, `hold` simulated seconds after its end, unless it is
  /// paused or stopped by a reflex (call before Start; the new session is built on a thread of
  /// the live session's own, never the sim thread).
  void SetLoop(bool loop, double hold = 2.0);
  /// Adds an observer called after every tick on the sim thread (call before Start).
  void AddTickObserver(TickObserver observer);
  /// Lets the renderer report its state ("ok", or why there are no pictures; any thread).
  void SetRendererStatus(const std::string& status);
  /// The renderer's state: "off" until it reports (any thread).
  std::string renderer_status() const;

  /// Keeps a journal of every input the sim thread applies, with its session and tick, and the
  /// trajectory hash of every tick (call before Start; for a recording). One reader takes the
  /// entries with PopJournal; when it falls `capacity` entries behind, entries are lost and
  /// counted (journal_lost).
  void EnableJournal(std::size_t capacity = 1 << 15);
  /// Takes the oldest journal entry (one reader thread at a time); false when there is none. The
  /// last entry, once the sim thread has stopped, is kEnd with the final tick and hash.
  bool PopJournal(JournalEntry& entry);
  /// Journal entries lost because the reader fell behind (any thread).
  std::uint64_t journal_lost() const { return journal_lost_.load(std::memory_order_relaxed); }
  /// Lets a recording report its state ("off", "recording DIR", or its error; any thread).
  void SetRecordingStatus(const std::string& status);
  /// The recording's state: "off" until one reports (any thread).
  std::string recording_status() const;

  /// The newest snapshot (any thread).
  std::shared_ptr<const Snapshot> Latest() const { return snapshots_.Latest(); }
  const SnapshotBuffer& snapshots() const { return snapshots_; }
  /// Lateness of the ticks so far (any thread).
  LatenessStats lateness() const;
  /// Model of the newest session handed over (link names, limits), shared: a scenario change or
  /// reset replaces the session, never a model someone holds.
  std::shared_ptr<const control::RobotModel> model() const;
  /// The newest scenario handed over (shared).
  std::shared_ptr<const Scenario> scenario() const;
  /// URDF file of the newest scenario's robot.
  std::string model_urdf() const;

 private:
  struct Inputs;  // the lock-free queues (Boost stays out of this header)
  struct Handover;

  void Loop(bool realtime);
  // The loop thread: hands a fresh session over once the current one has finished and held.
  void KeepLooping();
  void Restart();
  // Builds the newest scenario afresh on the caller's thread and hands it over (throws
  // ScenarioError, or std::runtime_error when the input queue stays full).
  void Rebuild(bool restart);
  void DrainInputs();
  void Journal(JournalEntry&& entry);
  void PublishSnapshot(double realtime_factor);
  void RecordLateness(double late, double period);
  // Queues a session built by the caller for the sim thread, and destroys what the sim thread
  // handed back, on the caller's thread.
  void Hand(std::unique_ptr<Session> next, std::shared_ptr<const Scenario> scenario, bool restart);

  // Sim thread (before Start: the constructing thread).
  std::unique_ptr<Handover> current_;
  std::uint64_t sequence_ = 0;
  std::vector<TickObserver> observers_;
  std::size_t lateness_next_ = 0;
  std::uint64_t restarts_ = 0;
  std::uint64_t segment_ = 0;  // sessions handed over since the first
  TrajectoryHash hash_;        // of every tick, when the journal is kept

  // Set at construction, read by callers: the laws every Session is built with.
  std::shared_ptr<const control::ControlLawRegistry> laws_;

  // Callers, under callers_mutex_.
  mutable std::mutex callers_mutex_;
  std::unique_ptr<PushAdmission> admission_;
  TeleopAdmission teleop_admission_;
  control::Workspace teleop_workspace_;  // of scenario_, for the clip a target's answer reports
  std::array<std::uint64_t, static_cast<int>(TeleopVerdict::kCount)> teleop_verdicts_{};
  std::shared_ptr<const control::RobotModel> model_;  // the model admission_ names links by
  std::shared_ptr<const Scenario> scenario_;          // the newest scenario handed over
  std::string renderer_status_ = "off";
  std::string recording_status_ = "off";

  // Shared, lock-free.
  std::unique_ptr<Inputs> inputs_;
  std::atomic<bool> paused_{false};
  std::atomic<std::uint64_t> journal_lost_{0};
  std::atomic<bool> running_{false};
  std::array<std::atomic<std::uint64_t>, static_cast<int>(PushVerdict::kCount)> rejected_{};
  // Rejections of the sessions before this one (callers), and their arbiters' counts (sim thread).
  std::array<std::atomic<std::uint64_t>, static_cast<int>(PushVerdict::kCount)> rejected_retired_{};
  PushCounters retired_counters_;
  std::atomic<std::uint64_t> lateness_ticks_{0}, late_over_period_{0};
  std::atomic<double> lateness_max_{0.0};
  std::unique_ptr<std::atomic<float>[]> lateness_samples_;            // the last 100k ticks
  std::unique_ptr<std::atomic<std::uint64_t>[]> lateness_histogram_;  // 5 us bins, whole run
  SnapshotBuffer snapshots_;
  std::thread thread_;
  bool loop_ = false;       // set before Start
  double loop_hold_ = 2.0;  // s
  std::thread loop_thread_;
};

}  // namespace hrisim::hri
