#include "hrisim/net/dds_client.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "dds_common.h"
#include "dds_samples.h"

namespace hrisim::net {

using detail::Check;
using detail::FromStamp;
using detail::ToStamp;

std::int64_t WallClockNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

struct PushClient::Impl {
  std::string client_id;
  dds_entity_t participant = 0, writer = 0, status_reader = 0;
  std::uint32_t seq = 0;
};

PushClient::PushClient(int domain, std::string client_id) : impl_(std::make_unique<Impl>()) {
  impl_->client_id = std::move(client_id);
  impl_->participant =
      Check(dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr),
            "dds_create_participant");
  try {
    const dds_entity_t push_topic = detail::CreateTopic(
        impl_->participant, &hrisim_msgs_msg_dds__Push__desc, detail::kPushTopic);
    const dds_entity_t status_topic = detail::CreateTopic(
        impl_->participant, &hrisim_msgs_msg_dds__Status__desc, detail::kStatusTopic);
    // The deadman writer: reliable, keep last 1, volatile, lifespan 300 ms, liveliness
    // MANUAL_BY_TOPIC with a 500 ms lease (README, "DDS and ROS 2").
    detail::Qos wq;
    dds_qset_reliability(wq.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(wq.get(), DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_durability(wq.get(), DDS_DURABILITY_VOLATILE);
    dds_qset_lifespan(wq.get(), DDS_MSECS(300));
    dds_qset_liveliness(wq.get(), DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(500));
    dds_qset_writer_data_lifecycle(wq.get(), true);  // deleting the writer disposes its push
    impl_->writer = Check(dds_create_writer(impl_->participant, push_topic, wq.get(), nullptr),
                          (std::string("dds_create_writer ") + detail::kPushTopic).c_str());
    detail::Qos rq;
    detail::SetPermissiveReaderQos(rq.get(), 8);
    impl_->status_reader =
        Check(dds_create_reader(impl_->participant, status_topic, rq.get(), nullptr),
              (std::string("dds_create_reader ") + detail::kStatusTopic).c_str());
  } catch (...) {
    dds_delete(impl_->participant);
    throw;
  }
}

PushClient::~PushClient() { dds_delete(impl_->participant); }

bool PushClient::WaitForSimulator(double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    dds_publication_matched_status_t pub{};
    dds_subscription_matched_status_t sub{};
    dds_get_publication_matched_status(impl_->writer, &pub);
    dds_get_subscription_matched_status(impl_->status_reader, &sub);
    if (pub.current_count > 0 && sub.current_count > 0) return true;
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::uint32_t PushClient::Send(const PushRequest& request, std::uint32_t resend_seq) {
  hrisim_msgs_msg_dds__Push_ msg{};
  msg.header.stamp = ToStamp(WallClockNs());
  msg.header.frame_id = const_cast<char*>("world");
  msg.client_id = const_cast<char*>(impl_->client_id.c_str());
  msg.link = const_cast<char*>(request.link.c_str());
  msg.point = {request.point[0], request.point[1], request.point[2]};
  msg.force = {request.force[0], request.force[1], request.force[2]};
  msg.torque = {request.torque[0], request.torque[1], request.torque[2]};
  msg.duration = request.duration;
  msg.seq = resend_seq != 0 ? resend_seq : ++impl_->seq;
  const dds_return_t rc = dds_write(impl_->writer, &msg);
  if (rc != DDS_RETCODE_OK) throw DdsError(std::string("dds_write: ") + dds_strretcode(rc));
  return msg.seq;
}

void PushClient::AssertLiveliness() { dds_assert_liveliness(impl_->writer); }

namespace {

// The newest valid status in `reader` (taken), if any.
std::optional<StatusView> TakeNewestStatus(dds_entity_t reader) {
  std::optional<StatusView> newest;
  void* samples[8] = {};
  dds_sample_info_t infos[8];
  for (;;) {
    const dds_return_t n = dds_take(reader, samples, infos, 8, 8);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      newest =
          detail::StatusFromSample(*static_cast<const hrisim_msgs_msg_dds__Status_*>(samples[i]));
    }
    dds_return_loan(reader, samples, n);
    if (n < 8) break;
  }
  return newest;
}

}  // namespace

std::optional<StatusView> PushClient::TakeStatus() {
  return TakeNewestStatus(impl_->status_reader);
}

const std::string& PushClient::client_id() const { return impl_->client_id; }

struct TeleopClient::Impl {
  dds_entity_t participant = 0, target_writer = 0, twist_writer = 0, status_reader = 0;
  std::string client_id;
};

TeleopClient::TeleopClient(int domain, double liveliness_lease) : impl_(std::make_unique<Impl>()) {
  impl_->participant =
      Check(dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr),
            "dds_create_participant");
  try {
    const dds_entity_t target_topic = detail::CreateTopic(
        impl_->participant, &geometry_msgs_msg_dds__PoseStamped__desc, detail::kTargetTopic);
    const dds_entity_t twist_topic = detail::CreateTopic(
        impl_->participant, &geometry_msgs_msg_dds__TwistStamped__desc, detail::kTargetTwistTopic);
    const dds_entity_t status_topic = detail::CreateTopic(
        impl_->participant, &hrisim_msgs_msg_dds__Status__desc, detail::kStatusTopic);
    detail::Qos wq;
    dds_qset_reliability(wq.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(10));
    dds_qset_history(wq.get(), DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_durability(wq.get(), DDS_DURABILITY_VOLATILE);
    dds_qset_liveliness(wq.get(), DDS_LIVELINESS_AUTOMATIC,
                        static_cast<dds_duration_t>(liveliness_lease * 1e9));
    impl_->target_writer =
        Check(dds_create_writer(impl_->participant, target_topic, wq.get(), nullptr),
              (std::string("dds_create_writer ") + detail::kTargetTopic).c_str());
    impl_->twist_writer =
        Check(dds_create_writer(impl_->participant, twist_topic, wq.get(), nullptr),
              (std::string("dds_create_writer ") + detail::kTargetTwistTopic).c_str());
    detail::Qos rq;
    detail::SetPermissiveReaderQos(rq.get(), 8);
    impl_->status_reader =
        Check(dds_create_reader(impl_->participant, status_topic, rq.get(), nullptr),
              (std::string("dds_create_reader ") + detail::kStatusTopic).c_str());
    dds_guid_t guid{};
    Check(dds_get_guid(impl_->target_writer, &guid), "dds_get_guid");
    impl_->client_id = detail::TeleopClientId(guid);
  } catch (...) {
    dds_delete(impl_->participant);
    throw;
  }
}

TeleopClient::~TeleopClient() { dds_delete(impl_->participant); }

bool TeleopClient::WaitForSimulator(double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    dds_publication_matched_status_t target{}, twist{};
    dds_subscription_matched_status_t status{};
    dds_get_publication_matched_status(impl_->target_writer, &target);
    dds_get_publication_matched_status(impl_->twist_writer, &twist);
    dds_get_subscription_matched_status(impl_->status_reader, &status);
    if (target.current_count > 0 && twist.current_count > 0 && status.current_count > 0) {
      return true;
    }
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void TeleopClient::SendTarget(const std::array<double, 3>& position,
                              const std::array<double, 4>& orientation, std::int64_t stamp_ns) {
  geometry_msgs_msg_dds__PoseStamped_ msg{};
  msg.header.stamp = ToStamp(stamp_ns != 0 ? stamp_ns : WallClockNs());
  msg.header.frame_id = const_cast<char*>("world");
  msg.pose.position = {position[0], position[1], position[2]};
  msg.pose.orientation = {orientation[1], orientation[2], orientation[3], orientation[0]};
  const dds_return_t rc = dds_write(impl_->target_writer, &msg);
  if (rc != DDS_RETCODE_OK) throw DdsError(std::string("dds_write: ") + dds_strretcode(rc));
}

void TeleopClient::SendTwist(const std::array<double, 3>& linear,
                             const std::array<double, 3>& angular, const std::string& frame,
                             std::int64_t stamp_ns) {
  geometry_msgs_msg_dds__TwistStamped_ msg{};
  msg.header.stamp = ToStamp(stamp_ns != 0 ? stamp_ns : WallClockNs());
  msg.header.frame_id = const_cast<char*>(frame.c_str());
  msg.twist.linear = {linear[0], linear[1], linear[2]};
  msg.twist.angular = {angular[0], angular[1], angular[2]};
  const dds_return_t rc = dds_write(impl_->twist_writer, &msg);
  if (rc != DDS_RETCODE_OK) throw DdsError(std::string("dds_write: ") + dds_strretcode(rc));
}

std::optional<StatusView> TeleopClient::TakeStatus() {
  return TakeNewestStatus(impl_->status_reader);
}

const std::string& TeleopClient::client_id() const { return impl_->client_id; }

PushAnswer AnswerOf(const StatusView& status, const std::string& client_id, std::uint32_t seq) {
  PushAnswer answer;
  for (const PushAckView& ack : status.acks) {
    // An ack of any of this push's samples is its answer (a late one stops the resending).
    if (ack.client_id != client_id || ack.seq != seq) continue;
    if (ack.verdict != "accepted") return PushAnswer{PushAnswer::State::kRejected, ack};
    if (ack.applied) {
      answer = PushAnswer{PushAnswer::State::kApplied, ack};
    } else if (answer.state == PushAnswer::State::kNone) {
      answer = PushAnswer{PushAnswer::State::kAccepted, ack};
    }
  }
  return answer;
}

namespace {

constexpr int kRefusedStatuses = 6;  // 0.3 s of 20 Hz statuses naming another owner
constexpr double kSamePoint = 1e-5;  // m: a reference or clipped target on the goal
constexpr double kSameAngle = 1e-4;  // rad

double Distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

}  // namespace

double QuaternionAngle(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  // A quaternion that is not a rotation (a peer's status may hold anything) is at no angle: NaN,
  // which no tolerance admits (std::min(1.0, |dot|) would read a NaN or a long one as 0 rad).
  double dot = 0.0, na = 0.0, nb = 0.0;
  for (int i = 0; i < 4; ++i) {
    dot += a[i] * b[i];
    na += a[i] * a[i];
    nb += b[i] * b[i];
  }
  if (!(std::abs(na - 1.0) <= 1e-6) || !(std::abs(nb - 1.0) <= 1e-6)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return 2.0 * std::acos(std::min(1.0, std::abs(dot)));
}

TargetWatch::TargetWatch(std::string client_id, const std::array<double, 3>& position,
                         const std::optional<std::array<double, 4>>& orientation, double tolerance,
                         double angle_tolerance)
    : client_id_(std::move(client_id)),
      position_(position),
      orientation_(orientation),
      tolerance_(tolerance),
      angle_tolerance_(angle_tolerance),
      goal_(position) {}

TargetWatch::State TargetWatch::Update(const StatusView& s, std::string& note) {
  if (s.mode == "reflex") return State::kReflex;
  if (s.teleop_owner == client_id_ && s.teleop_target) {
    owned_ = true;
    refused_ = 0;
    // The simulator clips a target out of reach to the nearest point it can reach, the same
    // point for every resend: the tool goes there, and the command says so.
    goal_ = *s.teleop_target;
    clipped_ = Distance(goal_, position_) > kSamePoint;
    if (clipped_ && !clip_reported_) {
      note = s.teleop_message;
      clip_reported_ = true;
    }
    distance_ = Distance(s.tool_position, goal_);
    angle_ = orientation_ ? QuaternionAngle(s.tool_orientation, *orientation_) : 0.0;
    // Done when the tool is within the tolerances and the reference rests on the goal: the
    // simulator then holds the goal after this client's ownership lapses.
    const bool reference_there =
        s.teleop_at_rest && Distance(s.desired_position, goal_) <= kSamePoint &&
        (!orientation_ || QuaternionAngle(s.desired_orientation, *orientation_) <= kSameAngle);
    if (reference_there && distance_ <= tolerance_ && angle_ <= angle_tolerance_) {
      return State::kReached;
    }
  } else if (!s.teleop_owner.empty() && s.teleop_owner != client_id_ &&
             ++refused_ >= kRefusedStatuses && !owned_) {
    // Another source owns the target. (A status that names this client before its target is in
    // place, between the admission and the tick that applies it, is no refusal.)
    return State::kBusy;
  }
  return State::kWaiting;
}

}  // namespace hrisim::net
