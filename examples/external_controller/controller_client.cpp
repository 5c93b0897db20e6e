#include "controller_client.h"

#include <algorithm>
#include <chrono>

#include "ControllerMsgs.h"
#include "JointState.h"
#include "String.h"

namespace hrisim::examples {
namespace {

constexpr const char* kDescriptionTopic = "rt/robot_description";
constexpr const char* kStateTopic = "rt/hrisim/controller/joint_states";
constexpr const char* kReferenceTopic = "rt/hrisim/controller/reference";
constexpr const char* kCommandTopic = "rt/hrisim/joint_command";
constexpr std::size_t kReferencesKept = 32;

dds_entity_t Check(dds_entity_t entity, const std::string& what) {
  if (entity < 0) throw ClientError(what + ": " + dds_strretcode(entity));
  return entity;
}

std::int64_t StampNs(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000 + static_cast<std::int64_t>(t.nanosec);
}

builtin_interfaces_msg_dds__Time_ ToStamp(std::int64_t ns) {
  builtin_interfaces_msg_dds__Time_ t;
  t.sec = static_cast<int32_t>(ns / 1000000000);
  t.nanosec = static_cast<uint32_t>(ns % 1000000000);
  return t;
}

// Keep last `depth`, `durability`, reliable or best effort.
dds_qos_t* MakeQos(int depth, dds_durability_kind_t durability, bool reliable) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(10));
  dds_qset_durability(qos, durability);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  return qos;
}

bool Copy7(const dds_sequence_double& seq, std::array<double, 7>& out) {
  if (seq._length != 7 || seq._buffer == nullptr) return false;
  std::copy(seq._buffer, seq._buffer + 7, out.begin());
  return true;
}

}  // namespace

ControllerClient::ControllerClient(int domain) {
  participant_ =
      Check(dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr),
            "dds_create_participant");
  try {
    Create();
  } catch (...) {
    dds_delete(participant_);
    throw;
  }
}

void ControllerClient::Create() {
  const auto topic = [this](const dds_topic_descriptor_t* desc, const char* name) {
    return Check(dds_create_topic(participant_, desc, name, nullptr, nullptr),
                 std::string("dds_create_topic ") + name);
  };
  const dds_entity_t description_topic = topic(&std_msgs_msg_dds__String__desc, kDescriptionTopic);
  const dds_entity_t state_topic = topic(&sensor_msgs_msg_dds__JointState__desc, kStateTopic);
  const dds_entity_t reference_topic =
      topic(&hrisim_msgs_msg_dds__ControllerReference__desc, kReferenceTopic);
  const dds_entity_t command_topic = topic(&sensor_msgs_msg_dds__JointState__desc, kCommandTopic);
  // rt/robot_description is latched (reliable, transient local), as robot_state_publisher
  // writes it. States and references are read best effort: a lost sample is never waited for
  // (the next tick brings a newer one; in lockstep hrisim writes an unanswered state again).
  dds_qos_t* latched = MakeQos(1, DDS_DURABILITY_TRANSIENT_LOCAL, true);
  dds_qos_t* newest = MakeQos(1, DDS_DURABILITY_VOLATILE, false);
  dds_qos_t* recent = MakeQos(static_cast<int>(kReferencesKept), DDS_DURABILITY_VOLATILE, false);
  dds_qos_t* command = MakeQos(1, DDS_DURABILITY_VOLATILE, true);
  description_reader_ = dds_create_reader(participant_, description_topic, latched, nullptr);
  state_reader_ = dds_create_reader(participant_, state_topic, newest, nullptr);
  reference_reader_ = dds_create_reader(participant_, reference_topic, recent, nullptr);
  command_writer_ = dds_create_writer(participant_, command_topic, command, nullptr);
  for (dds_qos_t* qos : {latched, newest, recent, command}) dds_delete_qos(qos);
  Check(description_reader_, "dds_create_reader rt/robot_description");
  Check(state_reader_, "dds_create_reader rt/hrisim/controller/joint_states");
  Check(reference_reader_, "dds_create_reader rt/hrisim/controller/reference");
  Check(command_writer_, "dds_create_writer rt/hrisim/joint_command");
  // One waitset for the description, one for the ticks: a URDF left unread never wakes the
  // tick loop.
  description_waitset_ = Check(dds_create_waitset(participant_), "dds_create_waitset");
  waitset_ = Check(dds_create_waitset(participant_), "dds_create_waitset");
  const auto attach = [](dds_entity_t waitset, dds_entity_t reader) {
    const dds_entity_t condition =
        Check(dds_create_readcondition(reader, DDS_ANY_STATE), "dds_create_readcondition");
    Check(dds_waitset_attach(waitset, condition, reader), "dds_waitset_attach");
  };
  attach(description_waitset_, description_reader_);
  attach(waitset_, state_reader_);
  attach(waitset_, reference_reader_);
}

ControllerClient::~ControllerClient() { dds_delete(participant_); }

std::optional<std::string> ControllerClient::NewDescription() {
  void* samples[1] = {nullptr};
  dds_sample_info_t info;
  std::optional<std::string> urdf;
  while (dds_take(description_reader_, samples, &info, 1, 1) > 0) {
    const auto* m = static_cast<const std_msgs_msg_dds__String_*>(samples[0]);
    if (info.valid_data && m->data != nullptr) urdf = m->data;
    dds_return_loan(description_reader_, samples, 1);
  }
  return urdf;
}

std::optional<std::string> ControllerClient::WaitForDescription(double timeout) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  for (;;) {
    if (std::optional<std::string> urdf = NewDescription()) return urdf;
    const auto left = end - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) return std::nullopt;
    dds_waitset_wait(description_waitset_, nullptr, 0,
                     std::chrono::duration_cast<std::chrono::nanoseconds>(left).count());
  }
}

void ControllerClient::TakeReferences() {
  void* samples[8] = {};
  dds_sample_info_t infos[8];
  for (;;) {
    const dds_return_t n = dds_take(reference_reader_, samples, infos, 8, 8);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* m = static_cast<const hrisim_msgs_msg_dds__ControllerReference_*>(samples[i]);
      references_.emplace_back(StampNs(m->header.stamp), Tick{});
      Tick& t = references_.back().second;
      t.position = {m->pose.position.x, m->pose.position.y, m->pose.position.z};
      t.orientation = {m->pose.orientation.x, m->pose.orientation.y, m->pose.orientation.z,
                       m->pose.orientation.w};
      t.velocity = {m->twist.linear.x, m->twist.linear.y, m->twist.linear.z};
      t.angular_velocity = {m->twist.angular.x, m->twist.angular.y, m->twist.angular.z};
      t.acceleration = {m->accel.linear.x, m->accel.linear.y, m->accel.linear.z};
      t.angular_acceleration = {m->accel.angular.x, m->accel.angular.y, m->accel.angular.z};
      std::copy(m->joint_position, m->joint_position + 7, t.q_d.begin());
      std::copy(m->joint_velocity, m->joint_velocity + 7, t.dq_d.begin());
      std::copy(m->joint_acceleration, m->joint_acceleration + 7, t.ddq_d.begin());
    }
    dds_return_loan(reference_reader_, samples, n);
    if (n < 8) break;
  }
  while (references_.size() > kReferencesKept) references_.pop_front();
}

std::optional<Tick> ControllerClient::WaitForTick(double timeout) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  std::optional<Tick> state;  // the newest state, waiting for its reference
  for (;;) {
    TakeReferences();
    void* samples[1] = {nullptr};
    dds_sample_info_t info;
    while (dds_take(state_reader_, samples, &info, 1, 1) > 0) {
      const auto* m = static_cast<const sensor_msgs_msg_dds__JointState_*>(samples[0]);
      Tick t;
      if (info.valid_data && Copy7(m->position, t.q) && Copy7(m->velocity, t.dq) &&
          Copy7(m->effort, t.effort)) {
        seen_simulator_ = true;
        t.stamp_ns = StampNs(m->header.stamp);
        for (std::uint32_t i = 0; i < m->name._length; ++i) {
          t.names.emplace_back(m->name._buffer[i] != nullptr ? m->name._buffer[i] : "");
        }
        state = std::move(t);
      }
      dds_return_loan(state_reader_, samples, 1);
    }
    if (state) {
      auto it = std::find_if(references_.rbegin(), references_.rend(),
                             [&](const auto& r) { return r.first == state->stamp_ns; });
      if (it != references_.rend()) {
        Tick tick = std::move(*state);
        const Tick& r = it->second;
        tick.position = r.position;
        tick.orientation = r.orientation;
        tick.velocity = r.velocity;
        tick.angular_velocity = r.angular_velocity;
        tick.acceleration = r.acceleration;
        tick.angular_acceleration = r.angular_acceleration;
        tick.q_d = r.q_d;
        tick.dq_d = r.dq_d;
        tick.ddq_d = r.ddq_d;
        return tick;
      }
    }
    const auto left = end - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) return std::nullopt;
    dds_waitset_wait(waitset_, nullptr, 0,
                     std::chrono::duration_cast<std::chrono::nanoseconds>(left).count());
  }
}

void ControllerClient::Answer(std::int64_t stamp_ns, const std::vector<double>& effort,
                              const std::vector<std::string>& names) {
  std::vector<char*> name_ptrs;
  for (const std::string& n : names) name_ptrs.push_back(const_cast<char*>(n.c_str()));
  std::vector<double> values = effort;
  sensor_msgs_msg_dds__JointState_ msg{};
  msg.header.stamp = ToStamp(stamp_ns);
  msg.header.frame_id = const_cast<char*>("");
  msg.name._length = msg.name._maximum = static_cast<uint32_t>(name_ptrs.size());
  msg.name._buffer = name_ptrs.data();
  msg.effort._length = msg.effort._maximum = static_cast<uint32_t>(values.size());
  msg.effort._buffer = values.data();
  dds_write(command_writer_, &msg);
}

bool ControllerClient::SimulatorGone() const {
  dds_subscription_matched_status_t status{};
  dds_get_subscription_matched_status(state_reader_, &status);
  if (status.current_count > 0) seen_simulator_ = true;
  return seen_simulator_ && status.current_count == 0;
}

}  // namespace hrisim::examples
