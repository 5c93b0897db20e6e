#include "hrisim/net/external_law.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ControllerMsgs.h"
#include "String.h"
#include "dds_common.h"
#include "external_mailbox.h"
#include "hrisim/control/controller.h"
#include "hrisim/hri/realtime/realtime.h"
#include "hrisim/net/dds_client.h"

namespace hrisim::net {
namespace {

using detail::Check;
using detail::CommandSample;
using detail::FromStamp;
using detail::ToStamp;

constexpr const char* kDescriptionTopic = "rt/robot_description";
constexpr const char* kStateTopic = "rt/hrisim/controller/joint_states";
constexpr const char* kReferenceTopic = "rt/hrisim/controller/reference";
constexpr const char* kCommandTopic = "rt/hrisim/joint_command";
constexpr const char* kStatusTopic = "rt/hrisim/controller/status";

constexpr const char* kFault = "controller_timeout";
// Lockstep: a state without an answer is written again this often (a controller that joined
// after it was written, or a lost command), wall s.
constexpr double kResendInterval = 0.02;
constexpr double kStatusPeriod = 0.1;          // s between rt/hrisim/controller/status samples
constexpr int kTakeBatch = 16;                 // commands taken per dds_take
constexpr std::size_t kRoundTripBins = 20000;  // 1 us each; the last one holds 20 ms and more
constexpr std::size_t kWriteMarks = 64;        // states whose write time is kept for the round trip

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// One tick's state and reference as the controller gets them (plain data: it travels through
// the triple buffer).
struct StateSample {
  std::int64_t stamp_ns = 0;
  std::array<double, 7> q{}, dq{}, effort{};
  std::array<double, 3> position{}, velocity{}, acceleration{};
  std::array<double, 4> orientation{0, 0, 0, 1};  // x, y, z, w
  std::array<double, 3> angular_velocity{}, angular_acceleration{};
  std::array<double, 7> q_d{}, dq_d{}, ddq_d{};
};

enum LawState : int { kWaiting = 0, kRunning = 1, kFaulted = 2 };

// Why a command was refused, or kGood.
enum class Verdict { kGood, kSize, kNonFinite, kNames };

}  // namespace

const char* ExternalModeName(ExternalMode mode) {
  return mode == ExternalMode::kLockstep ? "lockstep" : "realtime";
}

std::string DescribeExternalStats(const ExternalStats& s) {
  std::ostringstream out;
  out.precision(3);
  out << ExternalModeName(s.mode) << ": " << s.states_published << " states, "
      << s.commands_received << " commands received, applied on " << s.commands_applied
      << " ticks, " << s.rejected_total() << " rejected (size " << s.rejected_size
      << ", non-finite " << s.rejected_non_finite << ", names " << s.rejected_names << "), "
      << s.commands_clamped << " clamped, " << s.unmatched << " unmatched, " << s.faults
      << (s.faults == 1 ? " fault" : " faults");
  if (s.round_trips > 0) {
    out << "; round trip p50 " << s.round_trip_p50 * 1e6 << " us, p99 " << s.round_trip_p99 * 1e6
        << " us, max " << s.round_trip_max * 1e6 << " us";
  }
  return out.str();
}

struct ExternalLink::Impl {
  Impl(int d, ExternalMode m) : domain(d), mode(m) {
    for (auto& bin : round_trip_bins) bin.store(0, std::memory_order_relaxed);
  }
  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(stop_mutex);
      stopping = true;
    }
    stop_cv.notify_all();
    state_posted.fetch_add(1, std::memory_order_release);
    state_posted.notify_all();
    if (writer.joinable()) writer.join();
    if (status_thread.joinable()) status_thread.join();
    if (participant > 0) dds_delete(participant);  // waits for a running listener
  }

  const int domain;
  const ExternalMode mode;

  // Start and the robot (caller threads; the listener and the writers read the robot).
  std::mutex start_mutex;
  std::atomic<bool> started{false};
  dds_entity_t participant = 0;
  dds_entity_t description_writer = 0, state_writer = 0, reference_writer = 0, status_writer = 0;
  dds_entity_t command_reader = 0;
  std::string published_urdf;
  mutable std::mutex robot_mutex;  // guards names and limits
  std::array<std::string, 7> names;
  control::Vector7 limits = control::Vector7::Zero();

  // Commands in: the listener pushes (one at a time, listener_mutex), the laws read.
  detail::CommandRing commands;
  std::mutex listener_mutex;
  std::int64_t last_timed_stamp = -1;  // listener_mutex: the newest state whose answer was timed
  std::mutex wait_mutex;               // lockstep: the law waits on `arrived`
  std::condition_variable arrived;

  // States out in real time: the sim thread fills the triple buffer, the writer thread writes.
  detail::TripleBuffer<StateSample> state_box;
  std::atomic<std::uint32_t> state_posted{0};
  std::thread writer, status_thread;
  std::mutex stop_mutex;
  std::condition_variable stop_cv;
  bool stopping = false;

  // When each recent state was first written (for the round trip).
  struct WriteMark {
    std::atomic<std::int64_t> stamp_ns{-1};
    std::atomic<std::int64_t> wall_ns{0};
  };
  std::array<WriteMark, kWriteMarks> write_marks{};
  std::uint64_t write_marks_next = 0;    // the writing thread's (one at a time, write_mutex)
  std::int64_t last_written_stamp = -1;  // write_mutex
  std::mutex write_mutex;
  std::array<std::atomic<std::uint64_t>, kRoundTripBins> round_trip_bins;
  std::atomic<std::int64_t> round_trip_max_ns{0};

  std::atomic<std::uint64_t> states_published{0}, commands_received{0}, commands_applied{0},
      rejected_size{0}, rejected_non_finite{0}, rejected_names{0}, commands_clamped{0},
      unmatched{0}, faults{0}, round_trips{0};
  std::array<std::atomic<std::uint64_t>, 8> answer_age{};
  std::atomic<std::int64_t> last_state_stamp{-1}, last_command_stamp{-1};
  std::atomic<int> law_state{kWaiting};

  // The DDS entities on the first call, the robot's joints and limits, the URDF on
  // rt/robot_description when it changed. Throws DdsError.
  void Start(const control::RobotModel& model, const std::string& urdf) {
    std::lock_guard<std::mutex> lock(start_mutex);
    {
      std::lock_guard<std::mutex> robot(robot_mutex);
      for (int i = 0; i < 7; ++i) names[i] = model.joints()[i].name;
      limits = model.effort_limits();
    }
    if (!started.load()) CreateEntities();
    if (urdf != published_urdf) {
      std_msgs_msg_dds__String_ msg{};
      msg.data = const_cast<char*>(urdf.c_str());
      const dds_return_t rc = dds_write(description_writer, &msg);
      if (rc != DDS_RETCODE_OK) {
        throw DdsError(std::string("dds_write rt/robot_description: ") + dds_strretcode(rc));
      }
      published_urdf = urdf;
    }
  }

  void CreateEntities() {
    participant =
        Check(dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr),
              "dds_create_participant");
    try {
      const dds_entity_t description_topic =
          detail::CreateTopic(participant, &std_msgs_msg_dds__String__desc, kDescriptionTopic);
      const dds_entity_t state_topic =
          detail::CreateTopic(participant, &sensor_msgs_msg_dds__JointState__desc, kStateTopic);
      const dds_entity_t reference_topic = detail::CreateTopic(
          participant, &hrisim_msgs_msg_dds__ControllerReference__desc, kReferenceTopic);
      const dds_entity_t command_topic =
          detail::CreateTopic(participant, &sensor_msgs_msg_dds__JointState__desc, kCommandTopic);
      const dds_entity_t status_topic = detail::CreateTopic(
          participant, &hrisim_msgs_msg_dds__ControllerStatus__desc, kStatusTopic);
      // As robot_state_publisher: reliable, transient local, keep last 1 (a late reader gets it).
      detail::Qos latched;
      dds_qset_reliability(latched.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(latched.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(latched.get(), DDS_HISTORY_KEEP_LAST, 1);
      description_writer =
          Check(dds_create_writer(participant, description_topic, latched.get(), nullptr),
                "dds_create_writer rt/robot_description");
      // Reliable keep-last 1: matches reliable and best-effort readers, and a slow reader only
      // loses superseded states.
      detail::Qos stream;
      dds_qset_reliability(stream.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(10));
      dds_qset_durability(stream.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_history(stream.get(), DDS_HISTORY_KEEP_LAST, 1);
      state_writer = Check(dds_create_writer(participant, state_topic, stream.get(), nullptr),
                           "dds_create_writer rt/hrisim/controller/joint_states");
      reference_writer =
          Check(dds_create_writer(participant, reference_topic, stream.get(), nullptr),
                "dds_create_writer rt/hrisim/controller/reference");
      status_writer = Check(dds_create_writer(participant, status_topic, stream.get(), nullptr),
                            "dds_create_writer rt/hrisim/controller/status");
      detail::Qos reader_qos;
      detail::SetPermissiveReaderQos(reader_qos.get(), 2 * kTakeBatch);
      dds_listener_t* listener = dds_create_listener(this);
      dds_lset_data_available(listener, &Impl::OnCommand);
      command_reader = dds_create_reader(participant, command_topic, reader_qos.get(), listener);
      dds_delete_listener(listener);
      Check(command_reader, "dds_create_reader rt/hrisim/joint_command");
    } catch (...) {
      dds_delete(participant);
      participant = 0;
      throw;
    }
    if (mode == ExternalMode::kRealtime) writer = std::thread([this] { WriterLoop(); });
    status_thread = std::thread([this] { StatusLoop(); });
    started = true;
  }

  static void OnCommand(dds_entity_t reader, void* arg) {
    static_cast<Impl*>(arg)->TakeCommands(reader);
  }

  // Checks one command and maps its efforts to the URDF's joint order (robot_mutex held).
  Verdict Validate(const sensor_msgs_msg_dds__JointState_& m, CommandSample& out,
                   bool& clamped) const {
    if (m.effort._length != 7 || m.effort._buffer == nullptr) return Verdict::kSize;
    std::array<int, 7> joint_of{0, 1, 2, 3, 4, 5, 6};  // effort i -> URDF joint
    if (m.name._length != 0) {
      if (m.name._length != 7 || m.name._buffer == nullptr) return Verdict::kNames;
      std::array<bool, 7> seen{};
      for (int i = 0; i < 7; ++i) {
        const char* name = m.name._buffer[i];
        int found = -1;
        for (int j = 0; j < 7 && name != nullptr; ++j) {
          if (names[j] == name) found = j;
        }
        if (found < 0 || seen[found]) return Verdict::kNames;
        seen[found] = true;
        joint_of[i] = found;
      }
    }
    clamped = false;
    for (int i = 0; i < 7; ++i) {
      const double tau = m.effort._buffer[i];
      if (!std::isfinite(tau)) return Verdict::kNonFinite;
      const int j = joint_of[i];
      out.tau[j] = tau;
      clamped = clamped || std::abs(tau) > limits[j];
    }
    out.stamp_ns = FromStamp(m.header.stamp);
    return Verdict::kGood;
  }

  void TakeCommands(dds_entity_t reader) {
    void* samples[kTakeBatch] = {};
    dds_sample_info_t infos[kTakeBatch];
    std::lock_guard<std::mutex> lock(listener_mutex);
    bool any = false;
    for (;;) {
      const dds_return_t n = dds_take(reader, samples, infos, kTakeBatch, kTakeBatch);
      if (n <= 0) break;
      const std::int64_t now = SteadyNs();
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        commands_received.fetch_add(1, std::memory_order_relaxed);
        const auto* m = static_cast<const sensor_msgs_msg_dds__JointState_*>(samples[i]);
        CommandSample c;
        bool clamped = false;
        Verdict verdict;
        {
          std::lock_guard<std::mutex> robot(robot_mutex);
          verdict = Validate(*m, c, clamped);
        }
        switch (verdict) {
          case Verdict::kSize:
            rejected_size.fetch_add(1, std::memory_order_relaxed);
            continue;
          case Verdict::kNonFinite:
            rejected_non_finite.fetch_add(1, std::memory_order_relaxed);
            continue;
          case Verdict::kNames:
            rejected_names.fetch_add(1, std::memory_order_relaxed);
            continue;
          case Verdict::kGood:
            break;
        }
        if (clamped) commands_clamped.fetch_add(1, std::memory_order_relaxed);
        last_command_stamp.store(c.stamp_ns, std::memory_order_relaxed);
        commands.Push(c);
        any = true;
        TimeRoundTrip(c.stamp_ns, now);
      }
      dds_return_loan(reader, samples, n);
      if (n < kTakeBatch) break;
    }
    if (any && mode == ExternalMode::kLockstep) {
      { std::lock_guard<std::mutex> wake(wait_mutex); }
      arrived.notify_all();
    }
  }

  // The first answer to a recently written state: from its first write to now (listener_mutex).
  void TimeRoundTrip(std::int64_t stamp_ns, std::int64_t now) {
    if (stamp_ns == last_timed_stamp) return;
    for (const WriteMark& mark : write_marks) {
      if (mark.stamp_ns.load(std::memory_order_acquire) != stamp_ns) continue;
      const std::int64_t rtt = now - mark.wall_ns.load(std::memory_order_relaxed);
      if (rtt < 0) return;
      last_timed_stamp = stamp_ns;
      const std::size_t bin =
          std::min<std::size_t>(static_cast<std::size_t>(rtt / 1000), kRoundTripBins - 1);
      round_trip_bins[bin].fetch_add(1, std::memory_order_relaxed);
      round_trips.fetch_add(1, std::memory_order_relaxed);
      if (rtt > round_trip_max_ns.load(std::memory_order_relaxed)) {
        round_trip_max_ns.store(rtt, std::memory_order_relaxed);
      }
      return;
    }
  }

  // Writes the reference and the joint state of one tick (the sim thread in lockstep, the writer
  // thread in real time).
  void WriteState(const StateSample& s) {
    std::lock_guard<std::mutex> lock(write_mutex);
    hrisim_msgs_msg_dds__ControllerReference_ ref{};
    ref.header.stamp = ToStamp(s.stamp_ns);
    ref.header.frame_id = const_cast<char*>("world");
    ref.pose.position = {s.position[0], s.position[1], s.position[2]};
    ref.pose.orientation = {s.orientation[0], s.orientation[1], s.orientation[2], s.orientation[3]};
    ref.twist.linear = {s.velocity[0], s.velocity[1], s.velocity[2]};
    ref.twist.angular = {s.angular_velocity[0], s.angular_velocity[1], s.angular_velocity[2]};
    ref.accel.linear = {s.acceleration[0], s.acceleration[1], s.acceleration[2]};
    ref.accel.angular = {s.angular_acceleration[0], s.angular_acceleration[1],
                         s.angular_acceleration[2]};
    std::copy(s.q_d.begin(), s.q_d.end(), ref.joint_position);
    std::copy(s.dq_d.begin(), s.dq_d.end(), ref.joint_velocity);
    std::copy(s.ddq_d.begin(), s.ddq_d.end(), ref.joint_acceleration);
    dds_write(reference_writer, &ref);

    std::array<std::string, 7> name_copy;
    {
      std::lock_guard<std::mutex> robot(robot_mutex);
      name_copy = names;
    }
    detail::JointStateArrays arrays;
    for (int i = 0; i < 7; ++i) arrays.names[i] = name_copy[i].data();
    arrays.position = s.q;
    arrays.velocity = s.dq;
    arrays.effort = s.effort;
    const sensor_msgs_msg_dds__JointState_ msg = detail::JointStateSample(s.stamp_ns, arrays);
    if (s.stamp_ns != last_written_stamp) {
      WriteMark& mark = write_marks[write_marks_next++ % kWriteMarks];
      mark.stamp_ns.store(-1, std::memory_order_relaxed);
      mark.wall_ns.store(SteadyNs(), std::memory_order_relaxed);
      mark.stamp_ns.store(s.stamp_ns, std::memory_order_release);
      last_written_stamp = s.stamp_ns;
    }
    if (dds_write(state_writer, &msg) == DDS_RETCODE_OK) {
      states_published.fetch_add(1, std::memory_order_relaxed);
      last_state_stamp.store(s.stamp_ns, std::memory_order_relaxed);
    }
  }

  // Real time: writes the newest state the sim thread posted, off the sim thread.
  void WriterLoop() {
    hri::TryFifoPriority(hri::kDdsPublisherPriority);
    std::uint32_t seen = 0;
    for (;;) {
      state_posted.wait(seen, std::memory_order_acquire);
      seen = state_posted.load(std::memory_order_acquire);
      {
        std::lock_guard<std::mutex> lock(stop_mutex);
        if (stopping) return;
      }
      if (state_box.Take()) WriteState(state_box.front());
    }
  }

  void StatusLoop() {
    std::unique_lock<std::mutex> lock(stop_mutex);
    while (!stopping) {
      if (stop_cv.wait_for(lock, std::chrono::duration<double>(kStatusPeriod),
                           [this] { return stopping; })) {
        break;
      }
      lock.unlock();
      PublishStatus(Stats());
      lock.lock();
    }
  }

  void PublishStatus(const ExternalStats& s) {
    hrisim_msgs_msg_dds__ControllerStatus_ msg{};
    msg.header.stamp = ToStamp(WallClockNs());
    msg.header.frame_id = const_cast<char*>("");
    msg.mode = const_cast<char*>(ExternalModeName(mode));
    const int state = law_state.load(std::memory_order_relaxed);
    msg.state = const_cast<char*>(state == kWaiting   ? "waiting"
                                  : state == kRunning ? "running"
                                                      : kFault);
    msg.states_published = s.states_published;
    msg.commands_received = s.commands_received;
    msg.commands_applied = s.commands_applied;
    msg.rejected_size = s.rejected_size;
    msg.rejected_non_finite = s.rejected_non_finite;
    msg.rejected_names = s.rejected_names;
    msg.commands_clamped = s.commands_clamped;
    msg.unmatched = s.unmatched;
    msg.faults = s.faults;
    msg.last_state_stamp = ToStamp(std::max<std::int64_t>(0, s.last_state_stamp_ns));
    msg.last_command_stamp = ToStamp(std::max<std::int64_t>(0, s.last_command_stamp_ns));
    msg.round_trip_p50 = s.round_trip_p50;
    msg.round_trip_p99 = s.round_trip_p99;
    msg.round_trip_max = s.round_trip_max;
    dds_write(status_writer, &msg);
  }

  ExternalStats Stats() const {
    ExternalStats s;
    s.mode = mode;
    s.started = started.load();
    const auto get = [](const std::atomic<std::uint64_t>& a) {
      return a.load(std::memory_order_relaxed);
    };
    s.states_published = get(states_published);
    s.commands_received = get(commands_received);
    s.commands_applied = get(commands_applied);
    s.rejected_size = get(rejected_size);
    s.rejected_non_finite = get(rejected_non_finite);
    s.rejected_names = get(rejected_names);
    s.commands_clamped = get(commands_clamped);
    s.unmatched = get(unmatched);
    s.faults = get(faults);
    for (std::size_t i = 0; i < s.answer_age.size(); ++i) s.answer_age[i] = get(answer_age[i]);
    s.last_state_stamp_ns = last_state_stamp.load(std::memory_order_relaxed);
    s.last_command_stamp_ns = last_command_stamp.load(std::memory_order_relaxed);
    std::uint64_t total = 0;
    for (const auto& bin : round_trip_bins) total += get(bin);
    s.round_trips = total;
    if (total > 0) {
      const auto percentile = [&](double p) {
        const double wanted = p * static_cast<double>(total);
        std::uint64_t sum = 0;
        for (std::size_t i = 0; i < kRoundTripBins; ++i) {
          sum += get(round_trip_bins[i]);
          if (static_cast<double>(sum) >= wanted) return 1e-6 * static_cast<double>(i + 1);
        }
        return 1e-6 * static_cast<double>(kRoundTripBins);
      };
      s.round_trip_p50 = percentile(0.5);
      s.round_trip_p99 = percentile(0.99);
      s.round_trip_max = 1e-9 * static_cast<double>(round_trip_max_ns.load());
    }
    return s;
  }

  // Lockstep: writes `state` and waits for the command with its stamp; false after `timeout`
  // wall s without one.
  bool Exchange(const StateSample& state, double timeout, std::array<double, 7>& tau) {
    std::uint64_t scanned = commands.head();  // an answer arrives after its state is written
    WriteState(state);
    const auto now = std::chrono::steady_clock::now();
    const auto deadline = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(timeout));
    const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(kResendInterval));
    auto resend = now + interval;
    std::unique_lock<std::mutex> lock(wait_mutex);
    for (;;) {
      for (const std::uint64_t head = commands.head(); scanned < head; ++scanned) {
        CommandSample c;
        if (!commands.Read(scanned, c)) continue;
        if (c.stamp_ns == state.stamp_ns) {
          tau = c.tau;
          return true;
        }
        unmatched.fetch_add(1, std::memory_order_relaxed);
      }
      const auto t = std::chrono::steady_clock::now();
      if (t >= deadline) return false;
      if (t >= resend) {
        lock.unlock();
        WriteState(state);
        lock.lock();
        resend = t + interval;
        continue;
      }
      arrived.wait_until(lock, std::min(deadline, resend),
                         [&] { return commands.head() != scanned; });
    }
  }

  // Real time: hands the state to the writer thread (never waits).
  void Post(const StateSample& state) {
    state_box.back() = state;
    state_box.Publish();
    state_posted.fetch_add(1, std::memory_order_release);
    state_posted.notify_one();
  }
};

namespace {

// The law in this process: the state out, the controller's torque in (ExternalMode).
class ExternalLaw final : public control::ControlLaw {
 public:
  ExternalLaw(std::shared_ptr<ExternalLink::Impl> link, const control::ControllerOptions& options)
      : link_(std::move(link)),
        timeout_(options.external.timeout),
        max_age_(options.external.max_age),
        period_ns_(std::llround(options.period * 1e9)),
        stop_bandwidth_(options.reflexes.stop_bandwidth) {}

  std::string_view name() const noexcept override { return "external"; }

  void Reset(const control::Vector7&, const control::Vector7&) noexcept override {
    fault_ = nullptr;
    fault_value_ = fault_limit_ = 0.0;
    ticks_since_answer_ = 0;
    applied_.setZero();
    first_index_ = kNone;
    seen_ = 0;
    answered_ = false;
  }

  void Compute(const control::LawInput& in, control::ControllerOutput& out) noexcept override {
    StateSample& s = sample_;
    Fill(in, s);
    if (link_->mode == ExternalMode::kLockstep) {
      if (first_index_ == kNone) {
        first_index_ = 0;
        link_->law_state.store(kWaiting, std::memory_order_relaxed);
      }
      std::array<double, 7> tau{};
      bool answered = false;
      const std::int64_t asked_ns = SteadyNs();
      try {
        answered = link_->Exchange(s, timeout_, tau);
      } catch (...) {
        answered = false;  // a lock that cannot be taken: as if no answer came
      }
      if (!answered) return Fault(out, static_cast<double>(SteadyNs() - asked_ns) * 1e-9, timeout_);
      Apply(tau, out);
      return;
    }
    // Real time: the newest command, if it answers one of this law's states and is young enough.
    const std::uint64_t head = link_->commands.head();
    if (first_index_ == kNone) {
      first_index_ = head;  // commands that came before this law's first state answer none of it
      seen_ = head;
      first_stamp_ns_ = s.stamp_ns;
      first_post_ns_ = SteadyNs();
      link_->law_state.store(kWaiting, std::memory_order_relaxed);
    }
    bool fresh = false;
    std::int64_t age = 0;
    CommandSample c;
    if (head > first_index_ && link_->commands.Read(head - 1, c)) {
      const std::int64_t age_ns = s.stamp_ns - c.stamp_ns;
      const bool ours = c.stamp_ns >= first_stamp_ns_ && age_ns > 0;
      if (head > seen_ && !ours)
        link_->unmatched.fetch_add(head - seen_, std::memory_order_relaxed);
      age = ours ? (age_ns + period_ns_ / 2) / period_ns_ : 0;
      fresh = ours && age >= 1 && age <= max_age_;
    }
    seen_ = head;
    if (fresh) {
      link_->answer_age[std::min<std::int64_t>(age, 8) - 1].fetch_add(1, std::memory_order_relaxed);
      Apply(c.tau, out);
    } else if (const double waited = static_cast<double>(SteadyNs() - first_post_ns_) * 1e-9;
               !answered_ && waited < timeout_) {
      // Before the first answer: gravity compensation and the stop's joint damping.
      const control::Vector7 inertia = in.model.mass_matrix.diagonal();
      out.tau = in.model.gravity_torque - (2.0 * stop_bandwidth_ * inertia).cwiseProduct(in.dq);
    } else if (!answered_) {
      Fault(out, waited, timeout_);  // no answer within the timeout: s waited
    } else {
      Fault(out, static_cast<double>(ticks_since_answer_), static_cast<double>(max_age_));
    }
    ++ticks_since_answer_;
    if (!fault_) link_->Post(s);
  }

  void Applied(const control::Vector7& tau) noexcept override { applied_ = tau; }
  const char* fault() const noexcept override { return fault_; }
  double fault_value() const noexcept override { return fault_value_; }
  double fault_limit() const noexcept override { return fault_limit_; }

 private:
  static constexpr std::uint64_t kNone = ~std::uint64_t{0};

  void Fill(const control::LawInput& in, StateSample& s) const {
    s.stamp_ns = std::llround(in.reference.t * 1e9);
    const control::PoseReference& p = in.reference.pose;
    const Eigen::Quaterniond orientation(p.rotation);
    for (int i = 0; i < 7; ++i) {
      s.q[i] = in.q[i];
      s.dq[i] = in.dq[i];
      s.effort[i] = applied_[i];
      s.q_d[i] = in.reference.q[i];
      s.dq_d[i] = in.reference.dq[i];
      s.ddq_d[i] = in.reference.ddq[i];
    }
    for (int i = 0; i < 3; ++i) {
      s.position[i] = p.position[i];
      s.velocity[i] = p.velocity[i];
      s.acceleration[i] = p.acceleration[i];
      s.angular_velocity[i] = p.angular_velocity[i];
      s.angular_acceleration[i] = p.angular_acceleration[i];
    }
    s.orientation = {orientation.x(), orientation.y(), orientation.z(), orientation.w()};
  }

  void Apply(const std::array<double, 7>& tau, control::ControllerOutput& out) {
    for (int i = 0; i < 7; ++i) out.tau[i] = tau[i];  // the controller clamps to the limits
    link_->commands_applied.fetch_add(1, std::memory_order_relaxed);
    if (!answered_) link_->law_state.store(kRunning, std::memory_order_relaxed);
    answered_ = true;
    ticks_since_answer_ = 0;
  }

  // The fault with what it measured: `value` against `limit` (s of a wait, ticks of an age).
  void Fault(control::ControllerOutput& out, double value, double limit) {
    out.tau.setZero();
    if (fault_) return;
    fault_ = kFault;
    fault_value_ = value;
    fault_limit_ = limit;
    link_->faults.fetch_add(1, std::memory_order_relaxed);
    link_->law_state.store(kFaulted, std::memory_order_relaxed);
  }

  std::shared_ptr<ExternalLink::Impl> link_;
  const double timeout_;
  const std::int64_t max_age_;
  const std::int64_t period_ns_;
  const double stop_bandwidth_;
  StateSample sample_;
  const char* fault_ = nullptr;
  double fault_value_ = 0.0, fault_limit_ = 0.0;
  std::int64_t ticks_since_answer_ = 0;  // ticks since the last answer applied (real time)
  control::Vector7 applied_ = control::Vector7::Zero();
  std::uint64_t first_index_ = kNone, seen_ = 0;
  std::int64_t first_stamp_ns_ = 0, first_post_ns_ = 0;
  bool answered_ = false;
};

std::string ReadUrdf(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument("external: the URDF " + path + " cannot be read");
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

}  // namespace

ExternalLink::ExternalLink(int domain, ExternalMode mode) {
  if (domain < 0 || domain > 232) {
    throw std::invalid_argument("domain: " + std::to_string(domain) + " is outside [0, 232]");
  }
  impl_ = std::make_shared<Impl>(domain, mode);
}

ExternalLink::~ExternalLink() = default;

ExternalStats ExternalLink::stats() const { return impl_->Stats(); }
ExternalMode ExternalLink::mode() const { return impl_->mode; }
int ExternalLink::domain() const { return impl_->domain; }

void AddExternalLaw(control::ControlLawRegistry& registry,
                    const std::shared_ptr<ExternalLink>& link) {
  std::shared_ptr<ExternalLink::Impl> impl = link->impl_;
  registry.Add("external", [impl](const control::RobotModel& model,
                                  const control::ControllerOptions& options) {
    if (!(options.external.timeout > 0.0) || !std::isfinite(options.external.timeout)) {
      throw std::invalid_argument("timeout: must be a finite number of seconds > 0");
    }
    if (options.external.max_age < 1) throw std::invalid_argument("max_age: must be >= 1 tick");
    const std::string urdf = ReadUrdf(options.external.urdf);
    try {
      impl->Start(model, urdf);
    } catch (const DdsError& e) {
      throw std::invalid_argument("external: DDS domain " + std::to_string(impl->domain) + ": " +
                                  e.what());
    }
    return std::unique_ptr<control::ControlLaw>(new ExternalLaw(impl, options));
  });
}

std::shared_ptr<const control::ControlLawRegistry> LawsWithExternal(
    const std::shared_ptr<ExternalLink>& link) {
  auto registry = std::make_shared<control::ControlLawRegistry>();
  AddExternalLaw(*registry, link);
  return registry;
}

}  // namespace hrisim::net
