#include "hrisim/net/dds_bridge.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "dds_common.h"
#include "dds_samples.h"
#include "hrisim/hri/realtime/realtime.h"
#include "hrisim/hri/simulation/session_status.h"
#include "hrisim/net/dds_client.h"

namespace hrisim::net {
namespace {

using detail::Check;
using detail::FromStamp;
using detail::ToStamp;

constexpr double kWrenchMinInterval = 5.5e-3;  // s between submitted samples of one wrench writer
constexpr double kAckKeep = 0.5;               // s an ack stays in the status
constexpr double kPendingKeep = 2.0;           // s an accepted push may wait for its tick
constexpr std::size_t kMaxAcks = 64;
constexpr std::size_t kTickMarks = 4096;  // ~8 s of ticks at 2 ms
constexpr int kTakeBatch = 64;

// One mark per control tick, written by the sim thread (single producer), read by the publisher:
// how many pushes the arbiter had accepted before the tick, the newest teleoperation sample the
// tick applied, and when the tick ended.
class TickMarks {
 public:
  void Record(std::uint64_t accepted, std::uint64_t teleop, std::int64_t wall_ns, double sim_time) {
    const std::uint64_t i = written_.load(std::memory_order_relaxed);
    Mark& m = marks_[i % kTickMarks];
    m.accepted.store(accepted, std::memory_order_relaxed);
    m.teleop.store(teleop, std::memory_order_relaxed);
    m.wall_ns.store(wall_ns, std::memory_order_relaxed);
    m.sim_time.store(sim_time, std::memory_order_relaxed);
    written_.store(i + 1, std::memory_order_release);
  }
  std::uint64_t written() const { return written_.load(std::memory_order_acquire); }
  /// The first mark at or after `from` with accepted (or, for `teleop`, the teleoperation id)
  /// >= id: its index, or `written()` if none.
  std::uint64_t FindApplying(std::uint64_t from, std::uint64_t id, std::int64_t& wall_ns,
                             double& sim_time, bool teleop = false) const {
    const std::uint64_t end = written();
    std::uint64_t i = std::max(from, end > kTickMarks - 64 ? end - (kTickMarks - 64) : 0);
    for (; i < end; ++i) {
      const Mark& m = marks_[i % kTickMarks];
      const std::uint64_t value = (teleop ? m.teleop : m.accepted).load(std::memory_order_relaxed);
      if (value >= id) {
        wall_ns = m.wall_ns.load(std::memory_order_relaxed);
        sim_time = m.sim_time.load(std::memory_order_relaxed);
        return i;
      }
    }
    return end;
  }

 private:
  struct Mark {
    std::atomic<std::uint64_t> accepted{0};
    std::atomic<std::uint64_t> teleop{0};
    std::atomic<std::int64_t> wall_ns{0};
    std::atomic<double> sim_time{0.0};
  };
  std::array<Mark, kTickMarks> marks_{};
  std::atomic<std::uint64_t> written_{0};
};

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string CheckTwistTopic(const std::string& name) {
  if (name.empty() || name.size() > 200)
    return "expected a ROS 2 topic name of 1 to 200 characters";
  if (name.back() == '/' || name.find("//") != std::string::npos) {
    return "'" + name + "' has an empty part between slashes";
  }
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (c == '/');
    if (!ok) return "'" + name + "' holds '" + std::string(1, c) + "' (letters, digits, _ and /)";
  }
  const std::size_t first = name[0] == '/' ? 1 : 0;
  if (first >= name.size() || std::isdigit(static_cast<unsigned char>(name[first]))) {
    return "'" + name + "' must start with a letter or _ after its leading /";
  }
  return "";
}

std::string TwistTopicDdsName(const std::string& name) {
  return name[0] == '/' ? "rt" + name : "rt/" + name;
}

int DefaultDomain() {
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (env == nullptr || *env == '\0') return 0;
  char* end = nullptr;
  const long value = std::strtol(env, &end, 10);
  if (*end != '\0' || value < 0 || value > 232) return 0;
  return static_cast<int>(value);
}

struct DdsBridge::Impl {
  // An accepted push waiting for the tick that applies it.
  struct Pending {
    std::string client_id;
    std::uint32_t seq;
    std::uint64_t id;         // the arbiter's id (n-th accepted push of the session)
    std::uint64_t mark_from;  // tick marks written before it was submitted
    std::int64_t stamp_ns;    // header.stamp, 0 when not given
    double received;          // steady s
  };
  struct Ack {
    std::string client_id;
    std::uint32_t seq;
    const char* verdict;
    bool applied;
    std::int64_t applied_wall_ns;
    double applied_sim_time;
    double shown_since;  // steady s
  };

  Impl(hri::LiveSession& s, const DdsOptions& o) : session(s), options(o) {}

  hri::LiveSession& session;
  DdsOptions options;
  std::vector<std::string> link_names;
  std::shared_ptr<TickMarks> marks = std::make_shared<TickMarks>();

  dds_entity_t participant = 0;
  dds_entity_t push_reader = 0, wrench_reader = 0;
  dds_entity_t target_reader = 0, target_twist_reader = 0, twist_reader = 0;
  dds_entity_t joint_writer = 0, status_writer = 0;
  dds_entity_t tool_wrench_writer = 0, tool_wrench_tool_writer = 0;

  // Guards everything below (listener threads and the publisher). Lock order: first; under it
  // the listeners call the live session's SubmitPush, EndClient and SubmitTeleop (which take its
  // callers' lock) and read DDS's matched-publication data; the publisher's status is built
  // outside it.
  mutable std::mutex mutex;
  // The push topic is keyless (as ROS 2's): a client is its client_id, written by one or more
  // writers (publication handles); the highest seq taken is kept per writer and client.
  std::map<std::pair<dds_instance_handle_t, std::string>, std::uint32_t> last_push_seq;
  std::map<dds_instance_handle_t, std::set<std::string>> writer_clients;  // writer -> clients
  std::map<dds_instance_handle_t, double> wrench_last;  // wrench writer -> last submitted, steady s
  std::deque<Pending> pending;
  std::deque<Ack> acks;
  std::vector<double> latencies;
  // Teleoperation: writer -> client id ("dds/<guid>"), and accepted samples waiting for the tick
  // that moves the reference (id, marks before it, header.stamp, received).
  std::map<dds_instance_handle_t, std::string> teleop_writers;
  struct TeleopPending {
    std::uint64_t id, mark_from;
    std::int64_t stamp_ns;
    double received;
  };
  std::deque<TeleopPending> teleop_pending;
  std::vector<double> teleop_latencies;
  BridgeStats stats;

  std::mutex stop_mutex;  // the publisher's wait; lock order: a leaf (released for the work)
  std::condition_variable stop_cv;
  bool stopping = false;
  std::thread publisher;

  static void OnPushData(dds_entity_t reader, void* arg) {
    static_cast<Impl*>(arg)->TakePushes(reader);
  }
  static void OnWrenchData(dds_entity_t reader, void* arg) {
    static_cast<Impl*>(arg)->TakeWrenches(reader);
  }
  static void OnTargetData(dds_entity_t reader, void* arg) {
    static_cast<Impl*>(arg)->TakeTeleop(reader, TeleopTopic::kTarget);
  }
  static void OnTargetTwistData(dds_entity_t reader, void* arg) {
    static_cast<Impl*>(arg)->TakeTeleop(reader, TeleopTopic::kTwistStamped);
  }
  static void OnTwistData(dds_entity_t reader, void* arg) {
    static_cast<Impl*>(arg)->TakeTeleop(reader, TeleopTopic::kTwist);
  }
  static void OnTeleopLiveliness(dds_entity_t, const dds_liveliness_changed_status_t status,
                                 void* arg) {
    if (status.alive_count_change < 0 || status.not_alive_count_change > 0) {
      static_cast<Impl*>(arg)->EndTeleopWriter(status.last_publication_handle);
    }
  }
  static void OnLiveliness(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg) {
    if (status.alive_count_change < 0 || status.not_alive_count_change > 0) {
      static_cast<Impl*>(arg)->EndWriter(status.last_publication_handle);
    }
  }

  static std::string WrenchClient(dds_instance_handle_t writer) {
    return "wrench-" + std::to_string(writer);
  }

  void EndClientLocked(const std::string& client_id) {
    session.EndClient(client_id);
    ++stats.clients_ended;
  }

  // Ends every push client of one push writer (mutex held).
  void EndPushWriterLocked(dds_instance_handle_t writer) {
    auto it = writer_clients.find(writer);
    if (it == writer_clients.end()) return;
    for (const std::string& client : it->second) {
      EndClientLocked(client);
      last_push_seq.erase({writer, client});
    }
    writer_clients.erase(it);
  }

  // Liveliness of a writer lost (or the writer deleted): end every push it sent.
  void EndWriter(dds_instance_handle_t writer) {
    std::lock_guard<std::mutex> lock(mutex);
    EndPushWriterLocked(writer);
    if (wrench_last.erase(writer) > 0) EndClientLocked(WrenchClient(writer));
  }

  enum class TeleopTopic { kTarget, kTwistStamped, kTwist };

  // The client id of a teleoperation writer (mutex held).
  const std::string& TeleopClientLocked(dds_entity_t reader, dds_instance_handle_t writer) {
    auto it = teleop_writers.find(writer);
    if (it != teleop_writers.end()) return it->second;
    std::string id = "dds/" + std::to_string(writer);
    if (dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, writer)) {
      id = detail::TeleopClientId(e->key);
      dds_builtintopic_free_endpoint(e);
    }
    return teleop_writers.emplace(writer, std::move(id)).first->second;
  }

  // A teleoperation writer's liveliness is lost, or it is gone: it owns the target no more.
  void EndTeleopWriter(dds_instance_handle_t writer) {
    std::string client;
    {
      std::lock_guard<std::mutex> lock(mutex);
      auto it = teleop_writers.find(writer);
      if (it == teleop_writers.end()) return;
      client = it->second;
      teleop_writers.erase(it);
      ++stats.teleop_writers_ended;
    }
    session.EndTeleopClient(client);
  }

  void TakeTeleop(dds_entity_t reader, TeleopTopic topic) {
    void* samples[kTakeBatch] = {};
    dds_sample_info_t infos[kTakeBatch];
    for (;;) {
      const dds_return_t n = dds_take(reader, samples, infos, kTakeBatch, kTakeBatch);
      if (n <= 0) break;
      std::vector<dds_instance_handle_t> gone;
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (int i = 0; i < n; ++i) {
          const dds_sample_info_t& info = infos[i];
          if (!info.valid_data) {
            if (info.instance_state != DDS_IST_ALIVE) gone.push_back(info.publication_handle);
            continue;
          }
          const std::string& client = TeleopClientLocked(reader, info.publication_handle);
          hri::TeleopSample sample;
          std::string why;
          std::int64_t stamp_ns = 0;
          if (topic == TeleopTopic::kTarget) {
            const auto* m = static_cast<const geometry_msgs_msg_dds__PoseStamped_*>(samples[i]);
            why = detail::TeleopFromPose(*m, client, sample);
            stamp_ns = FromStamp(m->header.stamp);
            ++stats.target_samples;
          } else if (topic == TeleopTopic::kTwistStamped) {
            const auto* m = static_cast<const geometry_msgs_msg_dds__TwistStamped_*>(samples[i]);
            why = detail::TeleopFromTwist(m->twist, m->header.frame_id, client, sample);
            stamp_ns = FromStamp(m->header.stamp);
            ++stats.twist_samples;
          } else {
            const auto* m = static_cast<const geometry_msgs_msg_dds__Twist_*>(samples[i]);
            why = detail::TeleopFromTwist(*m, "", client, sample);
            ++stats.twist_samples;
          }
          if (!why.empty()) {
            ++stats.teleop_bad_frame;
            continue;
          }
          const std::uint64_t mark_from = marks->written();
          const hri::TeleopResult r = session.SubmitTeleop(sample);
          if (r.verdict == hri::TeleopVerdict::kAccepted) {
            if (stamp_ns > 0) {
              teleop_pending.push_back(TeleopPending{r.id, mark_from, stamp_ns, SteadySeconds()});
            }
          } else {
            ++stats.teleop_refused;
          }
        }
      }
      dds_return_loan(reader, samples, n);
      for (const dds_instance_handle_t writer : gone) EndTeleopWriter(writer);
      if (n < kTakeBatch) break;
    }
  }

  // Submits one push and books its ack (mutex held).
  void SubmitLocked(const hri::Push& push, std::uint32_t seq, std::int64_t stamp_ns, bool ack) {
    const std::uint64_t mark_from = marks->written();
    const hri::SubmitResult result = session.SubmitPush(push);
    const double now = SteadySeconds();
    if (result.verdict == hri::PushVerdict::kAccepted) {
      pending.push_back(Pending{push.client_id, seq, result.id, mark_from, stamp_ns, now});
    } else if (ack) {
      acks.push_back(
          Ack{push.client_id, seq, hri::VerdictName(result.verdict), false, 0, 0.0, now});
      while (acks.size() > kMaxAcks) acks.pop_front();
    }
  }

  void TakePushes(dds_entity_t reader) {
    void* samples[kTakeBatch] = {};
    dds_sample_info_t infos[kTakeBatch];
    for (;;) {
      const dds_return_t n = dds_take(reader, samples, infos, kTakeBatch, kTakeBatch);
      if (n <= 0) break;
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (int i = 0; i < n; ++i) {
          const auto* s = static_cast<const hrisim_msgs_msg_dds__Push_*>(samples[i]);
          const dds_sample_info_t& info = infos[i];
          if (info.valid_data) {
            const std::string client = s->client_id != nullptr ? s->client_id : "";
            writer_clients[info.publication_handle].insert(client);
            ++stats.push_samples;
            // A resent sample (same writer, client and seq: `hrisim push` resends when no status
            // acknowledged the first) is applied once.
            std::uint32_t& last_seq = last_push_seq[{info.publication_handle, client}];
            if (s->seq != 0 && s->seq <= last_seq) {
              ++stats.duplicates;
            } else {
              if (s->seq != 0) last_seq = s->seq;
              SubmitLocked(detail::PushFromSample(*s), s->seq, FromStamp(s->header.stamp), true);
            }
          }
          // One instance for the whole keyless topic: disposed by a writer (the sample's: its
          // pushes end), or every writer gone (all pushes end). A deleted writer's pushes also end
          // through its liveliness (OnLiveliness), with or without a dispose.
          if (info.instance_state == DDS_IST_NOT_ALIVE_NO_WRITERS) {
            while (!writer_clients.empty()) EndPushWriterLocked(writer_clients.begin()->first);
          } else if (info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED) {
            EndPushWriterLocked(info.publication_handle);
          }
        }
      }
      dds_return_loan(reader, samples, n);
      if (n < kTakeBatch) break;
    }
  }

  void TakeWrenches(dds_entity_t reader) {
    void* samples[kTakeBatch] = {};
    dds_sample_info_t infos[kTakeBatch];
    for (;;) {
      const dds_return_t n = dds_take(reader, samples, infos, kTakeBatch, kTakeBatch);
      if (n <= 0) break;
      std::shared_ptr<const hri::Snapshot> snapshot = session.Latest();
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (int i = 0; i < n; ++i) {
          const auto* s = static_cast<const geometry_msgs_msg_dds__WrenchStamped_*>(samples[i]);
          const dds_sample_info_t& info = infos[i];
          const std::string client = WrenchClient(info.publication_handle);
          if (!info.valid_data) {
            if (info.instance_state != DDS_IST_ALIVE) {
              // unkeyed topic: disposed by one writer, or every writer gone
              if (info.instance_state == DDS_IST_NOT_ALIVE_NO_WRITERS) {
                for (const auto& [writer, last] : wrench_last)
                  EndClientLocked(WrenchClient(writer));
                wrench_last.clear();
              } else if (wrench_last.erase(info.publication_handle) > 0) {
                EndClientLocked(client);
              }
            }
            continue;
          }
          ++stats.wrench_samples;
          const double now = SteadySeconds();
          auto [it, inserted] = wrench_last.try_emplace(info.publication_handle, -1.0);
          if (!inserted && now - it->second < kWrenchMinInterval) {
            ++stats.coalesced;  // a newer sample follows within the hold; keeps the rate bounded
            continue;
          }
          it->second = now;
          const hri::Push push = detail::PushFromWrench(*s, client, link_names, snapshot.get());
          // The newest sample replaces the previous one of this writer.
          session.EndClient(client);
          SubmitLocked(push, 0, FromStamp(s->header.stamp), false);
        }
      }
      dds_return_loan(reader, samples, n);
      if (n < kTakeBatch) break;
    }
  }

  // Matches accepted pushes to the ticks that applied them (publisher thread).
  void ResolvePending() {
    const double now = SteadySeconds();
    std::lock_guard<std::mutex> lock(mutex);
    for (auto it = pending.begin(); it != pending.end();) {
      std::int64_t wall_ns = 0;
      double sim_time = 0.0;
      const std::uint64_t end = marks->written();
      if (marks->FindApplying(it->mark_from, it->id, wall_ns, sim_time) < end) {
        if (it->stamp_ns > 0)
          latencies.push_back(1e-9 * static_cast<double>(wall_ns - it->stamp_ns));
        if (it->seq != 0 || it->client_id.rfind("wrench-", 0) != 0) {
          acks.push_back(Ack{it->client_id, it->seq, "accepted", true, wall_ns, sim_time, now});
        }
        it = pending.erase(it);
      } else if (now - it->received > kPendingKeep) {
        it = pending.erase(it);  // ended before any tick (EndClient, scenario change)
      } else {
        ++it;
      }
    }
    for (auto it = teleop_pending.begin(); it != teleop_pending.end();) {
      std::int64_t wall_ns = 0;
      double sim_time = 0.0;
      if (marks->FindApplying(it->mark_from, it->id, wall_ns, sim_time, /*teleop=*/true) <
          marks->written()) {
        teleop_latencies.push_back(1e-9 * static_cast<double>(wall_ns - it->stamp_ns));
        it = teleop_pending.erase(it);
      } else if (now - it->received > kPendingKeep) {
        it = teleop_pending.erase(it);  // superseded in the same tick's batch, or a reset
      } else {
        ++it;
      }
    }
    for (std::vector<double>* v : {&latencies, &teleop_latencies}) {
      if (v->size() > 1000000) v->erase(v->begin(), v->begin() + 500000);
    }
    while (!acks.empty() && (now - acks.front().shown_since > kAckKeep || acks.size() > kMaxAcks)) {
      acks.pop_front();
    }
  }

  void PublishJointState(const hri::Snapshot& snap) {
    static const char* kNames[7] = {"joint_1", "joint_2", "joint_3", "joint_4",
                                    "joint_5", "joint_6", "joint_7"};
    detail::JointStateArrays arrays;
    for (int i = 0; i < 7; ++i) {
      arrays.names[i] = const_cast<char*>(kNames[i]);
      arrays.position[i] = snap.q[i];
      arrays.velocity[i] = snap.dq[i];
      arrays.effort[i] = snap.tau[i];
    }
    const sensor_msgs_msg_dds__JointState_ msg = detail::JointStateSample(WallClockNs(), arrays);
    if (dds_write(joint_writer, &msg) == DDS_RETCODE_OK) {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.joint_states_published;
    }
  }

  // The observer's estimate as a wrench at the tool tip, in the world frame and the tool frame.
  void PublishToolWrench(const hri::Snapshot& snap) {
    const Eigen::Matrix3d to_tool = snap.tool_pose.linear().transpose();
    const hri::ToolWrench wrench = hri::EstimatedToolWrench(snap, *session.model());
    const std::int64_t now = WallClockNs();
    bool ok = true;
    for (const bool tool : {false, true}) {
      const Eigen::Vector3d f = tool ? Eigen::Vector3d(to_tool * wrench.force) : wrench.force;
      const Eigen::Vector3d t = tool ? Eigen::Vector3d(to_tool * wrench.torque) : wrench.torque;
      geometry_msgs_msg_dds__WrenchStamped_ msg{};
      msg.header.stamp = ToStamp(now);
      msg.header.frame_id = const_cast<char*>(tool ? "tool" : "world");
      msg.wrench.force = {f.x(), f.y(), f.z()};
      msg.wrench.torque = {t.x(), t.y(), t.z()};
      ok = dds_write(tool ? tool_wrench_tool_writer : tool_wrench_writer, &msg) == DDS_RETCODE_OK &&
           ok;
    }
    if (ok) {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.tool_wrench_published;
    }
  }

  void PublishStatus(const hri::Snapshot& snap) {
    // The one status (hri/simulation/session_status.h), with the bridge's own fields.
    hri::SessionStatus status = hri::MakeSessionStatus(snap, session.teleop_ownership(),
                                                       session.recording_status(), WallClockNs());
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const Ack& a : acks) {
        status.recent_acks.push_back(hri::StatusPushAck{a.client_id, a.seq, a.verdict, a.applied,
                                                        a.applied_wall_ns, a.applied_sim_time});
      }
      status.samples_received = stats.push_samples + stats.wrench_samples;
      status.samples_coalesced = stats.coalesced;
    }
    hrisim_msgs_msg_dds__Status_ msg{};
    std::vector<hrisim_msgs_msg_dds__PushAck_> acks_out;
    detail::StatusSample(status, acks_out, msg);
    if (dds_write(status_writer, &msg) == DDS_RETCODE_OK) {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.status_published;
    }
  }

  void PublishLoop() {
    hri::TryFifoPriority(hri::kDdsPublisherPriority);  // below the sim thread, when permitted
    using Clock = std::chrono::steady_clock;
    const auto joint_period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / options.joint_state_rate_hz));
    const auto status_period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / options.status_rate_hz));
    auto next_joint = Clock::now();
    auto next_status = next_joint;
    std::unique_lock<std::mutex> lock(stop_mutex);
    while (!stopping) {
      const auto due = std::min(next_joint, next_status);
      if (stop_cv.wait_until(lock, due, [this] { return stopping; })) break;
      lock.unlock();
      ResolvePending();
      const std::shared_ptr<const hri::Snapshot> snap = session.Latest();
      const auto now = Clock::now();
      if (snap && now >= next_joint) {
        PublishJointState(*snap);
        PublishToolWrench(*snap);
        next_joint += joint_period;
        if (now - next_joint > 10 * joint_period) next_joint = now + joint_period;  // resync
      }
      if (snap && now >= next_status) {
        PublishStatus(*snap);
        next_status += status_period;
        if (now - next_status > 10 * status_period) next_status = now + status_period;
      }
      lock.lock();
    }
  }
};

DdsBridge::DdsBridge(hri::LiveSession& session, const DdsOptions& options)
    : impl_(std::make_unique<Impl>(session, options)) {
  Impl& d = *impl_;
  const std::shared_ptr<const hri::Snapshot> snap = session.Latest();
  const double control_rate = snap && snap->scene ? 1.0 / snap->scene->control_period : 500.0;
  if (options.domain < 0 || options.domain > 232) {
    throw std::invalid_argument("domain: " + std::to_string(options.domain) +
                                " is outside [0, 232]");
  }
  if (!(options.joint_state_rate_hz > 0.0) || options.joint_state_rate_hz > control_rate + 1e-9) {
    throw std::invalid_argument("joint_state_rate_hz: must be in (0, " +
                                std::to_string(control_rate) + "] (the control rate)");
  }
  if (!(options.status_rate_hz > 0.0) || options.status_rate_hz > control_rate + 1e-9) {
    throw std::invalid_argument("status_rate_hz: must be in (0, " + std::to_string(control_rate) +
                                "] (the control rate)");
  }
  if (!options.twist_topic.empty()) {
    if (const std::string why = CheckTwistTopic(options.twist_topic); !why.empty()) {
      throw std::invalid_argument("twist_topic: " + why);
    }
  }
  for (const control::Joint& joint : session.model()->joints())
    d.link_names.push_back(joint.link_name);

  d.participant =
      Check(dds_create_participant(static_cast<dds_domainid_t>(options.domain), nullptr, nullptr),
            "dds_create_participant");
  try {
    const dds_entity_t push_topic =
        detail::CreateTopic(d.participant, &hrisim_msgs_msg_dds__Push__desc, detail::kPushTopic);
    const dds_entity_t wrench_topic = detail::CreateTopic(
        d.participant, &geometry_msgs_msg_dds__WrenchStamped__desc, detail::kWrenchTopic);
    const dds_entity_t joint_topic = detail::CreateTopic(
        d.participant, &sensor_msgs_msg_dds__JointState__desc, detail::kJointStatesTopic);
    const dds_entity_t status_topic = detail::CreateTopic(
        d.participant, &hrisim_msgs_msg_dds__Status__desc, detail::kStatusTopic);

    const dds_entity_t target_topic = detail::CreateTopic(
        d.participant, &geometry_msgs_msg_dds__PoseStamped__desc, detail::kTargetTopic);
    const dds_entity_t target_twist_topic = detail::CreateTopic(
        d.participant, &geometry_msgs_msg_dds__TwistStamped__desc, detail::kTargetTwistTopic);
    const dds_entity_t tool_wrench_topic = detail::CreateTopic(
        d.participant, &geometry_msgs_msg_dds__WrenchStamped__desc, detail::kToolWrenchTopic);
    const dds_entity_t tool_wrench_tool_topic = detail::CreateTopic(
        d.participant, &geometry_msgs_msg_dds__WrenchStamped__desc, detail::kToolWrenchToolTopic);

    detail::Qos reader_qos;
    detail::SetPermissiveReaderQos(reader_qos.get(), 64);
    // Every reader is best effort (it matches every writer: ROS 2 publishers, `hrisim push`,
    // `hrisim target`), with a listener for its data and its writers' liveliness.
    const auto reader_on = [&](dds_entity_t topic, dds_on_data_available_fn on_data,
                               dds_on_liveliness_changed_fn on_liveliness,
                               const std::string& name) {
      dds_listener_t* listener = dds_create_listener(&d);
      dds_lset_data_available(listener, on_data);
      dds_lset_liveliness_changed(listener, on_liveliness);
      const dds_entity_t reader =
          dds_create_reader(d.participant, topic, reader_qos.get(), listener);
      dds_delete_listener(listener);
      return Check(reader, ("dds_create_reader " + name).c_str());
    };
    d.push_reader =
        reader_on(push_topic, &Impl::OnPushData, &Impl::OnLiveliness, detail::kPushTopic);
    d.wrench_reader =
        reader_on(wrench_topic, &Impl::OnWrenchData, &Impl::OnLiveliness, detail::kWrenchTopic);
    d.target_reader = reader_on(target_topic, &Impl::OnTargetData, &Impl::OnTeleopLiveliness,
                                detail::kTargetTopic);
    d.target_twist_reader = reader_on(target_twist_topic, &Impl::OnTargetTwistData,
                                      &Impl::OnTeleopLiveliness, detail::kTargetTwistTopic);
    if (!options.twist_topic.empty()) {
      const std::string name = TwistTopicDdsName(options.twist_topic);
      const dds_entity_t twist_topic =
          detail::CreateTopic(d.participant, &geometry_msgs_msg_dds__Twist__desc, name.c_str());
      d.twist_reader = reader_on(twist_topic, &Impl::OnTwistData, &Impl::OnTeleopLiveliness, name);
    }

    // State out: reliable keep-last writers match both reliable and best-effort readers (a ROS 2
    // subscriber defaults to reliable) and never block on a slow reader.
    detail::Qos writer_qos;
    dds_qset_reliability(writer_qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(10));
    dds_qset_durability(writer_qos.get(), DDS_DURABILITY_VOLATILE);
    dds_qset_history(writer_qos.get(), DDS_HISTORY_KEEP_LAST, 1);
    d.joint_writer = Check(dds_create_writer(d.participant, joint_topic, writer_qos.get(), nullptr),
                           (std::string("dds_create_writer ") + detail::kJointStatesTopic).c_str());
    d.status_writer =
        Check(dds_create_writer(d.participant, status_topic, writer_qos.get(), nullptr),
              (std::string("dds_create_writer ") + detail::kStatusTopic).c_str());
    d.tool_wrench_writer =
        Check(dds_create_writer(d.participant, tool_wrench_topic, writer_qos.get(), nullptr),
              (std::string("dds_create_writer ") + detail::kToolWrenchTopic).c_str());
    d.tool_wrench_tool_writer =
        Check(dds_create_writer(d.participant, tool_wrench_tool_topic, writer_qos.get(), nullptr),
              (std::string("dds_create_writer ") + detail::kToolWrenchToolTopic).c_str());
  } catch (...) {
    dds_delete(d.participant);
    throw;
  }

  // The sim thread's only work for the bridge: one tick mark.
  session.AddTickObserver([marks = d.marks](const hri::Session& s) {
    marks->Record(s.arbiter().last_inserted_id(), s.teleop().last_id, WallClockNs(), s.last().t);
  });
  d.publisher = std::thread([&d] { d.PublishLoop(); });
}

DdsBridge::~DdsBridge() {
  {
    std::lock_guard<std::mutex> lock(impl_->stop_mutex);
    impl_->stopping = true;
  }
  impl_->stop_cv.notify_all();
  if (impl_->publisher.joinable()) impl_->publisher.join();
  dds_delete(impl_->participant);  // waits for running listeners
}

BridgeStats DdsBridge::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

std::vector<double> DdsBridge::TakeTeleopLatencies() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<double> out;
  out.swap(impl_->teleop_latencies);
  return out;
}

std::vector<double> DdsBridge::TakeLatencies() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<double> out;
  out.swap(impl_->latencies);
  return out;
}

const DdsOptions& DdsBridge::options() const { return impl_->options; }

}  // namespace hrisim::net
