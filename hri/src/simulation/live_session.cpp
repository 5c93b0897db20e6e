#include "hrisim/hri/simulation/live_session.h"

#include <algorithm>
#include <boost/lockfree/queue.hpp>
#include <boost/lockfree/spsc_queue.hpp>
#include <chrono>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "hrisim/hri/realtime/realtime.h"

namespace hrisim::hri {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kLatenessWindow = 100000;
constexpr double kHistogramBin = 5e-6;         // s
constexpr std::size_t kHistogramBins = 10000;  // up to 50 ms; the last bin takes the rest
constexpr std::uint64_t kLiveIds = std::uint64_t{1} << 32;  // above any scripted push's id
constexpr std::size_t kInputCapacity = 8192;  // 40 ticks of 200 pushes/s from 16 clients at 1 kHz
constexpr std::size_t kRetiredCapacity = 64;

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
  boost::lockfree::queue<Handover*, boost::lockfree::capacity<kRetiredCapacity>> retired;
  std::vector<Handover*> overflow;  // sim thread: retired sessions the queue had no room for
  // The journal (EnableJournal): the sim thread writes, one reader takes.
  std::unique_ptr<boost::lockfree::spsc_queue<JournalEntry>> journal;

  // Destroys what the sim thread handed back (caller side).
  void DestroyRetired() {
    retired.consume_all([](Handover* h) { delete h; });
  }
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
  inputs_->overflow.reserve(kRetiredCapacity);
  PublishSnapshot(0.0);
}

LiveSession::~LiveSession() {
  Stop();
  // Whatever is still queued: the sessions in swap commands and those handed back.
  inputs_->commands.consume_all([](const InputCommand& c) {
    if (c.input.kind == SessionInput::Kind::kSwap) delete static_cast<Handover*>(c.handover);
  });
  inputs_->DestroyRetired();
  for (Handover* h : inputs_->overflow) delete h;
}

void LiveSession::Start(bool realtime) {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this, realtime] { Loop(realtime); });
  if (loop_) loop_thread_ = std::thread([this] { KeepLooping(); });
}

void LiveSession::Stop() {
  running_ = false;
  if (loop_thread_.joinable()) loop_thread_.join();
  if (thread_.joinable()) thread_.join();
}

void LiveSession::SetLoop(bool loop, double hold) {
  loop_ = loop;
  loop_hold_ = std::max(0.0, hold);
}

void LiveSession::KeepLooping() {
  std::uint64_t handed = 0;  // restarts the sim thread will have counted after our last hand-over
  while (running_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const std::shared_ptr<const Snapshot> s = Latest();
    if (!s || s->mode != SessionMode::kRunning || !s->finished || s->restarts < handed) continue;
    if (s->sim_time < s->duration + loop_hold_) continue;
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
  inputs_->DestroyRetired();
  auto handover = std::make_unique<Handover>(Handover{std::move(next), scenario, restart});
  InputCommand command;
  command.input.kind = SessionInput::Kind::kSwap;
  command.input.restart = restart;
  command.handover = handover.get();
  std::lock_guard<std::mutex> lock(callers_mutex_);
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  while (!inputs_->commands.bounded_push(command)) {
    if (Clock::now() > deadline) {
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
        // Handed back to be destroyed by a caller; kept here when the callers never take them.
        if (!inputs_->retired.bounded_push(old)) {
          if (inputs_->overflow.size() < inputs_->overflow.capacity()) {
            inputs_->overflow.push_back(old);
          } else {
            delete old;  // no caller has taken the sessions back for long: destroyed here
          }
        }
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

ToolWrench EstimatedToolWrench(const Snapshot& snapshot, const control::RobotModel& model) {
  control::ModelData data;
  const control::Vector6 w =
      control::TipWrenchFromJointTorque(model, data, snapshot.q, snapshot.gamma);
  return ToolWrench{w.head<3>(), w.tail<3>()};
}

std::shared_ptr<Snapshot> MakeSnapshot(const Session& s, std::shared_ptr<const Scenario> scene) {
  auto snapshot = std::make_shared<Snapshot>();
  const TickRecord& r = s.last();
  snapshot->scenario = s.scenario().name;
  snapshot->mode = s.reflex() ? SessionMode::kReflex : SessionMode::kRunning;
  snapshot->reflex = s.reflex();
  snapshot->sim_time = s.ticks() == 0 ? 0.0 : r.t;
  snapshot->duration = s.scenario().run_time();
  snapshot->finished = s.done() && !s.teleop().live;
  snapshot->q = s.ticks() == 0 ? s.scenario().robot.initial_q : r.q;
  snapshot->dq = r.dq;
  snapshot->q_d = r.q_d;
  snapshot->tau = r.tau;
  snapshot->gamma = r.gamma;
  snapshot->tau_ext = r.tau_ext;
  control::ModelData pose_data;
  control::ForwardKinematics(s.model(), pose_data, snapshot->q);
  snapshot->link_poses = pose_data.link_pose_world;
  snapshot->tool_pose = pose_data.tip_pose_world;
  snapshot->desired_position = r.desired_position;
  snapshot->desired_orientation =
      Eigen::Quaterniond(r.desired_quaternion[0], r.desired_quaternion[1], r.desired_quaternion[2],
                         r.desired_quaternion[3]);
  double e = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (s.controller().options().task.position[i]) e += r.position_error[i] * r.position_error[i];
  }
  snapshot->position_error = std::sqrt(e);
  snapshot->orientation_error = r.orientation_error;
  snapshot->joint_error_norm = r.joint_error.norm();
  for (const ActiveWrench& w : s.active_wrenches()) {
    snapshot->pushes.push_back(
        PushView{w.link_index, pose_data.link_pose_world[w.link_index] * w.point, w.force});
  }
  snapshot->push_counters = s.arbiter().counters();
  const TeleopStatus& teleop = s.teleop();
  TeleopView& view = snapshot->teleop;
  view.live = teleop.live;
  view.last_id = teleop.last_id;
  view.applied = teleop.applied;
  view.clipped = teleop.clipped;
  view.message = teleop.message;
  view.target = teleop.target;
  view.target_orientation = teleop.target_orientation;
  if (const control::OnlineReference* online = s.online_reference()) {
    view.active = true;
    view.at_rest = online->at_rest();
    view.limits = online->limits();
  }
  snapshot->contact = r.contact;
  snapshot->scene = std::move(scene);
  return snapshot;
}

void LiveSession::PublishSnapshot(double realtime_factor) {
  const Session& s = *current_->session;
  std::shared_ptr<Snapshot> snapshot = MakeSnapshot(s, current_->scenario);
  snapshot->sequence = ++sequence_;
  if (!s.reflex() && paused_) snapshot->mode = SessionMode::kPaused;
  snapshot->loop = loop_;
  snapshot->restarts = restarts_;
  snapshot->realtime_factor = realtime_factor;
  for (int v = 0; v < static_cast<int>(PushVerdict::kCount); ++v) {
    snapshot->push_counters.rejected[v] += rejected_[v].load(std::memory_order_relaxed);
  }
  snapshot->segment = segment_;
  snapshots_.Publish(std::move(snapshot));
}

void LiveSession::Loop(bool realtime) {
  if (realtime) TrySimThreadPriority();
  double period = current_->scenario->control_period;
  auto wall_start = Clock::now();
  double sim_start = current_->session->time();
  std::deque<std::pair<double, double>> history;  // (wall, sim) over the last second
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
      history.clear();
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
    history.emplace_back(wall, session.time() - sim_start);
    while (history.size() > 2 && wall - history.front().first > 1.0) history.pop_front();
    if (history.size() > 1 && wall > history.front().first) {
      realtime_factor = (history.back().second - history.front().second) /
                        (history.back().first - history.front().first);
    }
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
