// A live session: the tick loop paced to the wall clock on its own thread (late ticks are caught
// up, never skipped), publishing snapshots, taking pushes from any thread, with pause, resume,
// reset and scenario change. Used by `hrisim demo`.
//
// Threads and what they own:
// - The sim thread (Start; SCHED_FIFO when permitted) owns the running Session, its arbiter and
//   plant, and the lateness record. It takes no lock, waits on no other thread, and after a
//   warm-up neither allocates nor frees heap memory (live_session_stress_test counts it): at the
//   start of each tick it drains a bounded lock-free queue (Boost.Lockfree) of inputs (admitted
//   pushes, the end of a client, pause and resume, a session to swap in), runs the tick and the
//   tick observers, and fills a snapshot of a preallocated pool in place and publishes it into
//   a lock-free SnapshotBuffer.
// - Callers (DDS listeners, the viewer's server threads, the render thread, tests): SubmitPush
//   and EndClient run admission (validation, clamps, rate limits, client caps, the verdict) on
//   the caller's thread under `callers_mutex_`, then enqueue. Reset and ChangeScenario build the
//   new Session on the caller's thread and enqueue it; the sim thread swaps it in at a tick
//   boundary and hands the old one back through a second lock-free queue, and the scenario
//   references its pooled snapshots held through a third, to be destroyed off the sim thread.
// - The housekeeping thread (Start; the default policy): every 10 ms it destroys what the sim
//   thread handed back (the single consumer of those queues), and with SetLoop it watches the
//   snapshots and, once a finished scenario has held for a while, builds a fresh session and
//   hands it over, as a caller does. At most 64 sessions are alive at once: Hand waits for room.
// - Which thread may call what: every public function says so in its comment, in one of three
//   words. [sim thread]: it reads or writes what the sim thread owns; call it from a tick
//   observer or while the sim thread does not run (before Start, after Stop). [any thread,
//   lock-free]: it takes no lock and never waits. [any thread, may block]: it takes
//   `callers_mutex_` or waits (for room in the input queue, for a build, for a join); never call
//   it from the sim thread (a tick observer).
// - Locks: `callers_mutex_` only, taken by callers and the housekeeping thread, never by the sim
//   thread; nothing else is locked while it is held, so it is the last lock of any lock order
//   (the DDS bridge takes it under its own `mutex`, the bag's thread under LiveBag's;
//   docs/DESIGN.md, "Locks"). Snapshots, lateness, counters, the loop settings and the
//   scheduling are read lock-free (atomics).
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

/// How the sim thread is scheduled (LiveSession::sim_thread_scheduling).
struct SimThreadScheduling {
  bool started = false;    ///< the sim thread has begun
  bool requested = false;  ///< it asked for SCHED_FIFO (a real-time session asks, a free run not)
  bool fifo = false;       ///< SCHED_FIFO was granted
  int priority = 0;        ///< its SCHED_FIFO priority when granted (kSimThreadPriority), else 0
};

/// Called on the sim thread right after each tick (keep it short: take no lock, allocate nothing).
using TickObserver = std::function<void(const Session& session)>;

class LiveSession {
 public:
  /// Builds the session (throws ScenarioError) without starting the thread. A finished scenario
  /// holds its last reference (the session keeps running past its duration in a live demo).
  /// `laws` is handed to every Session it builds (null: the built-in laws). [any thread, may
  /// block]
  explicit LiveSession(const Scenario& scenario,
                       std::shared_ptr<const control::ControlLawRegistry> laws = nullptr);
  /// Stops the threads and destroys the sessions. [any thread, may block]
  ~LiveSession();
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  /// Starts the sim thread and the housekeeping thread; `realtime` paces the ticks to the wall
  /// clock (and asks for SCHED_FIFO), else they run as fast as possible. [any thread, may block]
  void Start(bool realtime = true);
  /// Stops and joins the threads (idempotent). [any thread, may block]
  void Stop();

  /// Admits a push on the caller's thread and queues it for the next tick; start < 0 means the
  /// tick that takes it in. The verdict is final: an accepted push will act.
  /// [any thread, may block]
  SubmitResult SubmitPush(const Push& push);
  /// Ends every push of a client at the next tick. [any thread, may block]
  void EndClient(const std::string& client_id);
  /// Admits a teleoperation sample (target, twist or take-control) on the caller's thread and
  /// queues it for the next tick: validation, one owner at a time, no input while a reflex holds
  /// the arm. The first accepted sample switches the scenario to teleoperation.
  /// [any thread, may block]
  TeleopResult SubmitTeleop(const TeleopSample& sample);
  /// Ends the ownership of `client_id`; when it owned the target, the reference comes to rest
  /// where it is. [any thread, may block]
  void EndTeleopClient(const std::string& client_id);
  /// The owner and the counters. [any thread, may block]
  TeleopOwnership teleop_ownership() const;
  /// The push counts of the whole run, every session (reset, scenario change, restart) summed.
  /// [sim thread]: after Stop (the sim thread owns the counts while it runs).
  PushCounters run_push_counters() const;
  /// Pauses or resumes the simulation at the next tick (queued like a push).
  /// [any thread, may block]
  void SetPaused(bool paused);
  /// Restarts the current scenario from its initial state: the new session is built on the
  /// caller's thread and swapped in at the next tick. [any thread, may block]
  void Reset();
  /// Switches to another scenario: built here (throws ScenarioError, leaving the running session
  /// as it was) and swapped in at the next tick. [any thread, may block]
  void ChangeScenario(const Scenario& scenario);
  /// Restarts a finished scenario by itself, `hold` simulated seconds after its end, unless it is
  /// paused or stopped by a reflex (the new session is built on the housekeeping thread, never
  /// the sim thread). [any thread, lock-free]
  void SetLoop(bool loop, double hold = 2.0);
  /// Adds an observer called after every tick on the sim thread. [sim thread]: before Start.
  void AddTickObserver(TickObserver observer);
  /// Lets the renderer report its state ("ok", or why there are no pictures).
  /// [any thread, may block]
  void SetRendererStatus(const std::string& status);
  /// The renderer's state: "off" until it reports. [any thread, may block]
  std::string renderer_status() const;

  /// Keeps a journal of every input the sim thread applies, with its session and tick, and the
  /// trajectory hash of every tick (for a recording). One reader takes the entries with
  /// PopJournal; when it falls `capacity` entries behind, entries are lost and counted
  /// (journal_lost). [sim thread]: before Start.
  void EnableJournal(std::size_t capacity = kJournalCapacity);
  /// Takes the oldest journal entry (one reader thread at a time); false when there is none. The
  /// last entry, once the sim thread has stopped, is kEnd with the final tick and hash.
  /// [any thread, lock-free]
  bool PopJournal(JournalEntry& entry);
  /// Journal entries lost because the reader fell behind. [any thread, lock-free]
  std::uint64_t journal_lost() const { return journal_lost_.load(std::memory_order_relaxed); }
  /// Lets a recording report its state ("off", "recording DIR", or its error).
  /// [any thread, may block]
  void SetRecordingStatus(const std::string& status);
  /// The recording's state: "off" until one reports. [any thread, may block]
  std::string recording_status() const;

  /// The newest snapshot (it stays valid while held, also after the live session is gone).
  /// [any thread, lock-free]
  std::shared_ptr<const Snapshot> Latest() const { return snapshots_.Latest(); }
  /// The buffer Latest reads. [any thread, lock-free]
  const SnapshotBuffer& snapshots() const { return snapshots_; }
  /// Lateness of the ticks so far (sorts a copy of the window: allocates).
  /// [any thread, lock-free]
  LatenessStats lateness() const;
  /// Whether the sim thread asked for SCHED_FIFO and got it. [any thread, lock-free]
  SimThreadScheduling sim_thread_scheduling() const;
  /// Model of the newest session handed over (link names, limits), shared: a scenario change or
  /// reset replaces the session, never a model someone holds. [any thread, may block]
  std::shared_ptr<const control::RobotModel> model() const;
  /// The newest scenario handed over (shared). [any thread, may block]
  std::shared_ptr<const Scenario> scenario() const;
  /// URDF file of the newest scenario's robot. [any thread, may block]
  std::string model_urdf() const;

 private:
  struct Inputs;  // the lock-free queues and the snapshot pool (Boost stays out of this header)
  struct Handover;

  void Loop(bool realtime);
  // The housekeeping thread: destroys what the sim thread handed back and, with SetLoop, hands a
  // fresh session over once the current one has finished and held.
  void Housekeeping();
  void Restart();
  // Builds the newest scenario afresh on the caller's thread and hands it over (throws
  // ScenarioError, or std::runtime_error when the input queue stays full).
  void Rebuild(bool restart);
  void DrainInputs();
  void Journal(JournalEntry&& entry);
  void PublishSnapshot(double realtime_factor);
  void RecordLateness(double late, double period);
  // Queues a session built by the caller for the sim thread (waits while 64 sessions are alive).
  void Hand(std::unique_ptr<Session> next, std::shared_ptr<const Scenario> scenario, bool restart);
  // Destroys the sessions and scenario references the sim thread handed back (the housekeeping
  // thread, or the destructor once the threads have joined).
  void DestroyRetired();

  // Sim thread (before Start: the constructing thread).
  std::unique_ptr<Handover> current_;
  std::uint64_t sequence_ = 0;
  std::vector<TickObserver> observers_;
  std::size_t lateness_next_ = 0;
  std::uint64_t restarts_ = 0;
  std::uint64_t segment_ = 0;      // sessions handed over since the first
  TrajectoryHash hash_;            // of every tick, when the journal is kept
  PushCounters retired_counters_;  // the arbiters' counts of the sessions before this one

  // Set at construction, read by callers: the laws every Session is built with.
  std::shared_ptr<const control::ControlLawRegistry> laws_;

  // Callers, under callers_mutex_. Lock order: taken last (nothing is locked while it is held);
  // the sim thread never takes it.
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
  // Rejections of the sessions before this one (callers).
  std::array<std::atomic<std::uint64_t>, static_cast<int>(PushVerdict::kCount)> rejected_retired_{};
  std::atomic<std::uint64_t> lateness_ticks_{0}, late_over_period_{0};
  std::atomic<double> lateness_max_{0.0};
  std::unique_ptr<std::atomic<float>[]> lateness_samples_;            // the last 100k ticks
  std::unique_ptr<std::atomic<std::uint64_t>[]> lateness_histogram_;  // 5 us bins, whole run
  // 0 not started, 1 free-running, 2 real time (not asked yet), 3 SCHED_FIFO, 4 refused
  std::atomic<int> scheduling_{0};
  std::atomic<bool> loop_{false};       // SetLoop: read by the sim thread and the housekeeping
  std::atomic<double> loop_hold_{2.0};  // s
  SnapshotBuffer snapshots_;
  std::thread thread_;
  std::thread housekeeping_thread_;
};

}  // namespace hrisim::hri
