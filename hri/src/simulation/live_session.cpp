#include "hrisim/hri/simulation/live_session.h"

#include <algorithm>
#include <boost/lockfree/queue.hpp>
#include <boost/lockfree/spsc_queue.hpp>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "hrisim/hri/realtime/realtime.h"
#include "simulation/snapshot_pool.h"

namespace hrisim::hri {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kLatenessWindow = 100000;
constexpr double kHistogramBin = 5e-6;         // s
constexpr std::size_t kHistogramBins = 10000;  // up to 50 ms; the last bin takes the rest
constexpr std::uint64_t kLiveIds = std::uint64_t{1} << 32;  // above any scripted push's id
// kInputQueueCapacity: 40 ticks of 200 pushes/s from 16 clients at 1 kHz.
constexpr std::size_t kInputCapacity = kInputQueueCapacity;
// Sessions handed over and not yet destroyed (queued, running, handed back): Hand waits for room,
// so that the queue that hands them back never fills.
constexpr std::size_t kRetiredCapacity = 64;
// Snapshots: the buffer's 8 slots hold one each, readers the rest (a reader holds one or two).
constexpr std::size_t kPoolSnapshots = 32;
constexpr std::size_t kPoolPushes = 256;  // push views each snapshot holds without allocating
constexpr std::size_t kPoolText = 256;    // characters of each text, likewise
// Scenario references of pooled snapshots, handed back after swaps (at most kPoolSnapshots a
// swap; the housekeeping thread takes them every 10 ms).
constexpr std::size_t kSceneCapacity = 1024;
// The real-time factor's window: the last second of ticks, at most this many (a free run beyond
// 4096 ticks a second averages over its last 4096 ticks).
constexpr std::size_t kRateWindow = 4096;
constexpr auto kHousekeepingPeriod = std::chrono::milliseconds(10);

double SteadySeconds() {
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

}  // namespace

// A session and the scenario it was built from, travelling between the callers and the sim thread.
struct LiveSession::Handover {
  std::unique_ptr<Session> session;
  std::shared_ptr<const Scenario> scenario;
  bool restart = false;  // handed by the loop thread: counts as a restart
};

// One input for the sim thread: plain data (the queue copies it without constructors).
struct InputCommand {
  SessionInput input;
  void* handover = nullptr;  // kSwap: a LiveSession::Handover, owned by the queue
};

struct LiveSession::Inputs {
  boost::lockfree::queue<InputCommand, boost::lockfree::capacity<kInputCapacity>> commands;
  // Sessions the sim thread swapped out, for the housekeeping thread to destroy (one producer,
  // one consumer: the destructor takes the rest once both threads have joined).
  boost::lockfree::spsc_queue<Handover*, boost::lockfree::capacity<kRetiredCapacity>> retired;
  // Sessions alive (the running one, those queued to be swapped in and those handed back): at
  // most kRetiredCapacity, since Hand waits for room, so `retired` always has room.
  std::atomic<std::size_t> handovers{1};
  // Scenario references that pooled snapshots held (the sim thread writes, the housekeeping
  // thread drops them: the last reference to a scenario is never dropped on the sim thread).
  boost::lockfree::spsc_queue<std::shared_ptr<const Scenario>,
                              boost::lockfree::capacity<kSceneCapacity>>
      scenes;
  detail::SnapshotPool pool{kPoolSnapshots, kPoolPushes, kPoolText};
  // The journal (EnableJournal): the sim thread writes, one reader takes.
  std::unique_ptr<boost::lockfree::spsc_queue<JournalEntry>> journal;
};

LiveSession::LiveSession(const Scenario& scenario,
                         std::shared_ptr<const control::ControlLawRegistry> laws)
    : current_(std::make_unique<Handover>(Handover{std::make_unique<Session>(scenario, laws),
                                                   std::make_shared<const Scenario>(scenario)})),
      laws_(std::move(laws)),
      inputs_(std::make_unique<Inputs>()),
      lateness_samples_(std::make_unique<std::atomic<float>[]>(kLatenessWindow)),
      lateness_histogram_(std::make_unique<std::atomic<std::uint64_t>[]>(kHistogramBins)) {
  // Both written in full here: the sim thread never touches a fresh page (a page fault) of them.
  for (std::size_t i = 0; i < kLatenessWindow; ++i) lateness_samples_[i].store(0.0f);
  for (std::size_t i = 0; i < kHistogramBins; ++i) lateness_histogram_[i].store(0);
  model_ = current_->session->shared_model();
  scenario_ = current_->scenario;
  teleop_workspace_ = TeleopWorkspace(*scenario_, *model_);
  admission_ = std::make_unique<PushAdmission>(*model_, PushLimits{}, kLiveIds);
  PublishSnapshot(0.0);
}

LiveSession::~LiveSession() {
  Stop();
  // Whatever is still queued: the sessions in swap commands and those handed back.
  inputs_->commands.consume_all([](const InputCommand& c) {
    if (c.input.kind == SessionInput::Kind::kSwap) delete static_cast<Handover*>(c.handover);
  });
  DestroyRetired();
}

void LiveSession::Start(bool realtime) {
  if (running_.exchange(true)) return;
  scheduling_.store(realtime ? 2 : 1);
  thread_ = std::thread([this, realtime] { Loop(realtime); });
  housekeeping_thread_ = std::thread([this] { Housekeeping(); });
}

void LiveSession::Stop() {
  running_ = false;
  if (housekeeping_thread_.joinable()) housekeeping_thread_.join();
  if (thread_.joinable()) thread_.join();
}

void LiveSession::SetLoop(bool loop, double hold) {
  loop_hold_.store(std::max(0.0, hold));
  loop_.store(loop);
}

SimThreadScheduling LiveSession::sim_thread_scheduling() const {
  SimThreadScheduling s;
  const int state = scheduling_.load();
  s.started = state != 0;
  s.requested = state >= 2;
  s.fifo = state == 3;
  s.priority = s.fifo ? kSimThreadPriority : 0;
  return s;
}

void LiveSession::DestroyRetired() {
  inputs_->retired.consume_all([this](Handover* h) {
    delete h;
    inputs_->handovers.fetch_sub(1);
  });
  inputs_->scenes.consume_all([](const std::shared_ptr<const Scenario>&) {});
}

void LiveSession::Housekeeping() {
  std::uint64_t handed = 0;  // restarts the sim thread will have counted after our last hand-over
  // The sessions and the scenario references come back through single-consumer queues: only this
  // thread (and the destructor, once it has joined) takes them.
  while (running_) {
    std::this_thread::sleep_for(kHousekeepingPeriod);
    DestroyRetired();
    if (!loop_.load()) continue;
    const std::shared_ptr<const Snapshot> s = Latest();
    if (!s || s->mode != SessionMode::kRunning || !s->finished || s->restarts < handed) continue;
    if (s->sim_time < s->duration + loop_hold_.load()) continue;
    handed = s->restarts + 1;
    Restart();
  }
}

void LiveSession::Restart() {
  try {
    Rebuild(/*restart=*/true);
  } catch (const std::exception&) {
    // built once already; on failure the finished session keeps holding its last reference
  }
}

void LiveSession::Rebuild(bool restart) {
  std::shared_ptr<const Scenario> current;
  {
    std::lock_guard<std::mutex> lock(callers_mutex_);
    current = scenario_;
  }
  Hand(std::make_unique<Session>(*current, laws_), current, restart);
}

SubmitResult LiveSession::SubmitPush(const Push& push) {
  InputCommand command;
  SubmitResult result;
  {
    // Admitted and queued under one lock, so that the queue holds the callers' inputs in the
    // order admission saw them (a push never lands behind the swap that retired its admission).
    std::lock_guard<std::mutex> lock(callers_mutex_);
    result = admission_->Admit(push, SteadySeconds(), command.input.push);
    if (result.verdict == PushVerdict::kAccepted && !inputs_->commands.bounded_push(command)) {
      result = SubmitResult{};
      result.verdict = PushVerdict::kBusy;
      result.message = "the simulation is busy: " + std::to_string(kInputCapacity) +
                       " inputs wait for the next tick";
    }
  }
  if (result.verdict != PushVerdict::kAccepted) {
    rejected_[static_cast<int>(result.verdict)].fetch_add(1, std::memory_order_relaxed);
  }
  return result;
}

void LiveSession::EndClient(const std::string& client_id) {
  InputCommand command;
  command.input.kind = SessionInput::Kind::kEndClient;
  std::lock_guard<std::mutex> lock(callers_mutex_);
  command.input.client = admission_->Forget(client_id);
  if (command.input.client == 0) return;  // has not pushed since the last swap: nothing to end
  // Never dropped (a push must not outlive its client): waits on the callers' side for room.
  while (!inputs_->commands.bounded_push(command)) {
    if (!running_) return;  // no sim thread to drain it; the pushes expire with their duration
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

TeleopResult LiveSession::SubmitTeleop(const TeleopSample& sample) {
  TeleopResult result;
  const std::shared_ptr<const Snapshot> now = Latest();
  std::lock_guard<std::mutex> lock(callers_mutex_);
  if (now && now->mode == SessionMode::kReflex) {
    result.verdict = TeleopVerdict::kReflex;
    result.message = "a reflex has stopped the arm: reset the session first";
  } else {
    result = teleop_admission_.Admit(sample, SteadySeconds());
  }
  if (result.verdict == TeleopVerdict::kAccepted && sample.kind == TeleopSample::Kind::kTarget) {
    // The orientation the target will have: its own, else the current reference's.
    Eigen::Matrix3d rotation =
        now ? now->desired_orientation.toRotationMatrix() : Eigen::Matrix3d::Identity();
    if (!(sample.orientation.array() == 0.0).all()) {  // else: keep the orientation
      const Eigen::Vector4d& o = sample.orientation;
      rotation = Eigen::Quaterniond(o[0], o[1], o[2], o[3]).normalized().toRotationMatrix();
    }
    result.position =
        control::ClipToWorkspace(teleop_workspace_, sample.position, rotation, result.message);
    result.clipped = !result.message.empty();
  }
  if (result.verdict == TeleopVerdict::kAccepted) {
    InputCommand command;
    SessionInput& input = command.input;
    switch (sample.kind) {
      case TeleopSample::Kind::kTakeControl:
        input.kind = SessionInput::Kind::kTakeControl;
        break;
      case TeleopSample::Kind::kTarget:
        input.kind = SessionInput::Kind::kTarget;
        for (int i = 0; i < 3; ++i) input.values[i] = sample.position[i];
        for (int i = 0; i < 4; ++i) input.values[3 + i] = sample.orientation[i];
        break;
      case TeleopSample::Kind::kTwist:
        input.kind = SessionInput::Kind::kTwist;
        for (int i = 0; i < 3; ++i) input.values[i] = sample.linear[i];
        for (int i = 0; i < 3; ++i) input.values[3 + i] = sample.angular[i];
        break;
    }
    input.teleop_id = result.id;
    input.tool_frame = sample.tool_frame;
    input.hold = teleop_admission_.limits().twist_hold;
    if (!inputs_->commands.bounded_push(command)) {
      result = TeleopResult{};
      result.verdict = TeleopVerdict::kQueueFull;
      result.message = "the simulation is busy: " + std::to_string(kInputCapacity) +
                       " inputs wait for the next tick";
    }
  }
  ++teleop_verdicts_[static_cast<int>(result.verdict)];
  return result;
}

void LiveSession::EndTeleopClient(const std::string& client_id) {
  std::lock_guard<std::mutex> lock(callers_mutex_);
  if (!teleop_admission_.End(client_id)) return;
  InputCommand command;
  command.input.kind = SessionInput::Kind::kTeleopStop;
  while (!inputs_->commands.bounded_push(command)) {  // never dropped, as the end of a client
    if (!running_) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

TeleopOwnership LiveSession::teleop_ownership() const {
  std::lock_guard<std::mutex> lock(callers_mutex_);
  TeleopOwnership o;
  o.owner = teleop_admission_.Owner(SteadySeconds());
  o.source = teleop_admission_.OwnerSource();
  o.counters = teleop_admission_.counters();
  o.by_verdict = teleop_verdicts_;
  return o;
}

void LiveSession::SetPaused(bool paused) {
  InputCommand command;
  command.input.kind = paused ? SessionInput::Kind::kPause : SessionInput::Kind::kResume;
  // Never dropped, as the end of a client: waits on the caller's side for room.
  while (!inputs_->commands.bounded_push(command)) {
    if (!running_) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!running_) paused_ = paused;  // no sim thread: the next Start begins in this state
}

void LiveSession::Reset() {
  try {
    Rebuild(/*restart=*/false);
  } catch (const ScenarioError&) {
    // it was built once already; keep the running session if it fails anyway
  }
}

void LiveSession::ChangeScenario(const Scenario& scenario) {
  auto next = std::make_unique<Session>(scenario, laws_);  // throws ScenarioError before any change
  Hand(std::move(next), std::make_shared<const Scenario>(scenario), /*restart=*/false);
}

void LiveSession::Hand(std::unique_ptr<Session> next, std::shared_ptr<const Scenario> scenario,
                       bool restart) {
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  // Room among the sessions not yet destroyed, so that the sim thread can always hand one back
  // (the housekeeping thread destroys them every 10 ms).
  for (std::size_t n = inputs_->handovers.load();;) {
    if (n < kRetiredCapacity && inputs_->handovers.compare_exchange_weak(n, n + 1)) break;
    if (n >= kRetiredCapacity) {
      if (Clock::now() > deadline) {
        throw std::runtime_error("the simulation is busy: " + std::to_string(kRetiredCapacity) +
                                 " sessions waited to be swapped in or destroyed for 5 s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      n = inputs_->handovers.load();
    }
  }
  auto handover = std::make_unique<Handover>(Handover{std::move(next), scenario, restart});
  InputCommand command;
  command.input.kind = SessionInput::Kind::kSwap;
  command.input.restart = restart;
  command.handover = handover.get();
  std::lock_guard<std::mutex> lock(callers_mutex_);
  while (!inputs_->commands.bounded_push(command)) {
    if (Clock::now() > deadline) {
      inputs_->handovers.fetch_sub(1);
      throw std::runtime_error("the simulation is busy: its input queue stayed full for 5 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  model_ = handover->session->shared_model();
  scenario_ = std::move(scenario);
  teleop_workspace_ = TeleopWorkspace(*scenario_, *model_);
  // A fresh admission for the new session: its rate buckets and client cap start over, and its
  // ids and client keys continue the old one's (pushes queued before the swap keep their keys).
  admission_ = std::make_unique<PushAdmission>(*model_, PushLimits{}, admission_->last_id());
  for (int v = 0; v < static_cast<int>(PushVerdict::kCount); ++v) {
    rejected_retired_[v].fetch_add(rejected_[v].exchange(0, std::memory_order_relaxed),
                                   std::memory_order_relaxed);
  }
  teleop_admission_.ResetCounters();  // the busy and dropped counts are the new session's
  handover.release();                 // the queue owns it now
}

namespace {
void AddCounters(PushCounters& total, const PushCounters& c) {
  total.accepted += c.accepted;
  total.applied += c.applied;
  for (std::size_t v = 0; v < total.rejected.size(); ++v) total.rejected[v] += c.rejected[v];
  total.force_clamped += c.force_clamped;
  total.torque_clamped += c.torque_clamped;
}
}  // namespace

PushCounters LiveSession::run_push_counters() const {
  PushCounters total = retired_counters_;
  AddCounters(total, current_->session->arbiter().counters());
  for (int v = 0; v < static_cast<int>(PushVerdict::kCount); ++v) {
    total.rejected[v] += rejected_retired_[v].load(std::memory_order_relaxed) +
                         rejected_[v].load(std::memory_order_relaxed);
  }
  return total;
}

void LiveSession::AddTickObserver(TickObserver observer) {
  observers_.push_back(std::move(observer));
}

void LiveSession::SetRendererStatus(const std::string& status) {
  std::lock_guard<std::mutex> lock(callers_mutex_);
  renderer_status_ = status;
}

std::string LiveSession::renderer_status() const {
  std::lock_guard<std::mutex> lock(callers_mutex_);
  return renderer_status_;
}

void LiveSession::SetRecordingStatus(const std::string& status) {
  std::lock_guard<std::mutex> lock(callers_mutex_);
  recording_status_ = status;
}

std::string LiveSession::recording_status() const {
  std::lock_guard<std::mutex> lock(callers_mutex_);
  return recording_status_;
}

std::shared_ptr<const control::RobotModel> LiveSession::model() const {
  std::lock_guard<std::mutex> lock(callers_mutex_);
  return model_;
}

std::shared_ptr<const Scenario> LiveSession::scenario() const {
  std::lock_guard<std::mutex> lock(callers_mutex_);
  return scenario_;
}

std::string LiveSession::model_urdf() const {
  std::lock_guard<std::mutex> lock(callers_mutex_);
  return scenario_->robot.urdf;
}

LatenessStats LiveSession::lateness() const {
  // Read while the sim thread writes: a sample or bin may be one tick newer than `ticks`.
  LatenessStats stats;
  stats.ticks = lateness_ticks_.load(std::memory_order_acquire);
  stats.max = lateness_max_.load(std::memory_order_relaxed);
  stats.late_over_period = late_over_period_.load(std::memory_order_relaxed);
  std::vector<float> sorted(std::min<std::uint64_t>(stats.ticks, kLatenessWindow));
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    sorted[i] = lateness_samples_[i].load(std::memory_order_relaxed);
  }
  if (!sorted.empty()) {
    auto quantile = [&sorted](double q) {
      const std::size_t k = std::min(
          sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())));
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
      return static_cast<double>(sorted[k]);
    };
    stats.p50 = quantile(0.5);
    stats.p99 = quantile(0.99);
    stats.p999 = quantile(0.999);
  }
  auto run_quantile = [this, &stats](double q) {
    // The smallest bin edge with at least q of the ticks at or below it.
    const double wanted = q * static_cast<double>(stats.ticks);
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i + 1 < kHistogramBins; ++i) {
      seen += lateness_histogram_[i].load(std::memory_order_relaxed);
      if (static_cast<double>(seen) >= wanted) {
        return std::min(stats.max, static_cast<double>(i + 1) * kHistogramBin);
      }
    }
    return stats.max;
  };
  if (stats.ticks > 0) {
    stats.run_p99 = run_quantile(0.99);
    stats.run_p999 = run_quantile(0.999);
  }
  return stats;
}

void LiveSession::RecordLateness(double late, double period) {
  // One writer (the sim thread): plain loads and stores of atomics, no read-modify-write.
  const auto relaxed = std::memory_order_relaxed;
  lateness_max_.store(std::max(lateness_max_.load(relaxed), late), relaxed);
  if (late > period) late_over_period_.store(late_over_period_.load(relaxed) + 1, relaxed);
  const double bin = std::max(0.0, late) / kHistogramBin;
  std::atomic<std::uint64_t>& count =
      lateness_histogram_[bin < static_cast<double>(kHistogramBins - 1)
                              ? static_cast<std::size_t>(bin)
                              : kHistogramBins - 1];
  count.store(count.load(relaxed) + 1, relaxed);
  lateness_samples_[lateness_next_].store(static_cast<float>(late), relaxed);
  lateness_next_ = (lateness_next_ + 1) % kLatenessWindow;
  lateness_ticks_.store(lateness_ticks_.load(relaxed) + 1, std::memory_order_release);
}

void LiveSession::DrainInputs() {
  InputCommand command;
  while (inputs_->commands.pop(command)) {
    Session& session = *current_->session;
    JournalEntry entry;
    if (inputs_->journal) {
      entry.segment = segment_;
      entry.tick = session.ticks();
      entry.input = command.input;
    }
    switch (command.input.kind) {
      case SessionInput::Kind::kPause:
      case SessionInput::Kind::kResume:
        paused_ = command.input.kind == SessionInput::Kind::kPause;
        break;
      case SessionInput::Kind::kSwap: {
        Handover* next = static_cast<Handover*>(command.handover);
        next->session->arbiter().ContinueIds(session.arbiter());
        AddCounters(retired_counters_, session.arbiter().counters());
        if (next->restart) ++restarts_;
        ++segment_;
        if (inputs_->journal) {
          entry.hash = hash_.value();
          entry.scenario = next->scenario;  // a reference count, no allocation
        }
        Handover* old = current_.release();
        current_.reset(next);
        // Handed back to be destroyed off the sim thread; the queue has room for every session
        // alive (Hand waits for it), so the fallback never runs.
        if (!inputs_->retired.push(old)) delete old;
        break;
      }
      default:
        ApplySessionInput(session, command.input);
        break;
    }
    if (inputs_->journal) Journal(std::move(entry));
  }
}

void LiveSession::Journal(JournalEntry&& entry) {
  if (!inputs_->journal->push(std::move(entry))) {
    journal_lost_.store(journal_lost_.load(std::memory_order_relaxed) + 1,
                        std::memory_order_relaxed);
  }
}

void LiveSession::EnableJournal(std::size_t capacity) {
  if (running_ || inputs_->journal) return;
  inputs_->journal = std::make_unique<boost::lockfree::spsc_queue<JournalEntry>>(capacity);
}

bool LiveSession::PopJournal(JournalEntry& entry) {
  return inputs_->journal && inputs_->journal->pop(entry);
}

void LiveSession::PublishSnapshot(double realtime_factor) {
  const Session& s = *current_->session;
  detail::SnapshotPool::Entry* entry = inputs_->pool.Acquire();
  if (entry == nullptr) return;  // readers hold every snapshot: the next tick publishes
  Snapshot& snapshot = entry->snapshot;
  // What refilling would free goes elsewhere: a reflex's name string moves to the entry's spare
  // while no reflex shows (and back when one does), and a reference to an older scenario, which
  // may be its last, goes to the housekeeping thread (the queue holds a copy: the reset here is
  // never the last).
  if (s.reflex() && !snapshot.reflex) {
    snapshot.reflex.emplace();
    snapshot.reflex->name.swap(entry->spare_reflex_name);
  } else if (!s.reflex() && snapshot.reflex) {
    entry->spare_reflex_name.swap(snapshot.reflex->name);
    snapshot.reflex.reset();
  }
  if (snapshot.scene && snapshot.scene != current_->scenario &&
      inputs_->scenes.push(snapshot.scene)) {
    snapshot.scene.reset();
  }
  FillSnapshot(s, current_->scenario, snapshot);
  snapshot.sequence = ++sequence_;
  if (!s.reflex() && paused_) snapshot.mode = SessionMode::kPaused;
  snapshot.loop = loop_.load(std::memory_order_relaxed);
  snapshot.restarts = restarts_;
  snapshot.realtime_factor = realtime_factor;
  for (int v = 0; v < static_cast<int>(PushVerdict::kCount); ++v) {
    snapshot.push_counters.rejected[v] += rejected_[v].load(std::memory_order_relaxed);
  }
  snapshot.segment = segment_;
  snapshots_.Publish(inputs_->pool.Share(*entry));
}

namespace {
// The real-time factor over the last second of ticks: (wall, sim) pairs in a ring.
class RateWindow {
 public:
  void Clear() { size_ = 0; }
  // Adds a tick at `wall` and `sim` (s) and returns sim time over wall time since the oldest
  // tick within the last second (at least the last two), or `previous` with fewer than two.
  double Add(double wall, double sim, double previous) {
    if (size_ == kRateWindow) {  // full: the oldest goes
      first_ = (first_ + 1) % kRateWindow;
      --size_;
    }
    samples_[(first_ + size_) % kRateWindow] = {wall, sim};
    ++size_;
    while (size_ > 2 && wall - samples_[first_].first > 1.0) {
      first_ = (first_ + 1) % kRateWindow;
      --size_;
    }
    const auto& oldest = samples_[first_];
    if (size_ > 1 && wall > oldest.first) return (sim - oldest.second) / (wall - oldest.first);
    return previous;
  }

 private:
  std::array<std::pair<double, double>, kRateWindow> samples_{};
  std::size_t first_ = 0, size_ = 0;
};
}  // namespace

void LiveSession::Loop(bool realtime) {
  if (realtime) scheduling_.store(TrySimThreadPriority() ? 3 : 4);
  double period = current_->scenario->control_period;
  auto wall_start = Clock::now();
  double sim_start = current_->session->time();
  const auto history = std::make_unique<RateWindow>();  // the last second's ticks
  double realtime_factor = 0.0;
  bool swapped_late = false;  // the drain after the wait swapped a session in
  while (running_) {
    const Session* before = current_->session.get();
    DrainInputs();
    const bool swapped = swapped_late || current_->session.get() != before;
    swapped_late = false;
    if (swapped) period = current_->scenario->control_period;
    if (swapped || paused_) {
      if (paused_) {
        PublishSnapshot(0.0);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      wall_start = Clock::now();
      sim_start = current_->session->time();
      history->Clear();
      if (paused_) continue;
    }
    Session& session = *current_->session;
    const double sim_elapsed = session.time() - sim_start;
    const auto due = wall_start + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(sim_elapsed));
    if (realtime) {
      std::this_thread::sleep_until(due);
      RecordLateness(std::chrono::duration<double>(Clock::now() - due).count(), period);
      // What came in during the wait acts on this tick: an input waits at most one period.
      DrainInputs();
      if (current_->session.get() != &session) {
        swapped_late = true;  // the next round restarts the clocks on the new session
        continue;
      }
      if (paused_) continue;
    }
    session.Tick();
    if (inputs_->journal) hash_.Add(session.last().q, session.last().dq);
    for (const TickObserver& observer : observers_) observer(session);
    const double wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
    realtime_factor = history->Add(wall, session.time() - sim_start, realtime_factor);
    PublishSnapshot(realtime_factor);
  }
  if (inputs_->journal) {
    JournalEntry end;
    end.segment = segment_;
    end.tick = current_->session->ticks();
    end.input.kind = SessionInput::Kind::kEnd;
    end.hash = hash_.value();
    Journal(std::move(end));
  }
}

}  // namespace hrisim::hri
