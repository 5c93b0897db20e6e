#include "dds_samples.h"

#include "dds_common.h"

namespace hrisim::net::detail {
namespace {

// A text field of a status as a client may print it: at most kMaxStatusText bytes (cut before a
// UTF-8 continuation byte), control characters written as \xNN; null reads as empty.
std::string StatusText(const char* text) {
  if (text == nullptr) return "";
  std::size_t n = 0;
  while (n < kMaxStatusText && text[n] != '\0') ++n;
  if (text[n] != '\0') {
    while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xc0) == 0x80) --n;
  }
  std::string out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) {
      static const char* kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace

int SampleLinkIndex(const std::vector<std::string>& link_names, const std::string& link) {
  if (link == "tool") return 6;
  for (std::size_t i = 0; i < link_names.size(); ++i) {
    if (link_names[i] == link) return static_cast<int>(i);
  }
  return -1;
}

hri::Push PushFromSample(const hrisim_msgs_msg_dds__Push_& s) {
  hri::Push push;
  push.link = s.link != nullptr ? s.link : "";
  push.point = {s.point.x, s.point.y, s.point.z};
  push.force = {s.force.x, s.force.y, s.force.z};
  push.torque = {s.torque.x, s.torque.y, s.torque.z};
  push.start = -1.0;
  push.duration = s.duration;
  push.profile = hri::PushProfile::kStep;
  push.source = hri::PushSource::kDds;
  push.client_id = s.client_id != nullptr ? s.client_id : "";
  return push;
}

hri::Push PushFromWrench(const geometry_msgs_msg_dds__WrenchStamped_& s,
                         const std::string& client_id, const std::vector<std::string>& link_names,
                         const hri::Snapshot* snapshot) {
  hri::Push push;
  push.link = s.header.frame_id != nullptr ? s.header.frame_id : "";
  const Eigen::Vector3d f(s.wrench.force.x, s.wrench.force.y, s.wrench.force.z);
  const Eigen::Vector3d t(s.wrench.torque.x, s.wrench.torque.y, s.wrench.torque.z);
  const int link = SampleLinkIndex(link_names, push.link);
  if (link >= 0 && link < static_cast<int>(snapshot ? snapshot->link_poses.size() : 0)) {
    const Eigen::Matrix3d r = snapshot->link_poses[static_cast<std::size_t>(link)].linear();
    push.force = r * f;  // link frame to world
    push.torque = r * t;
  } else {
    push.force = f;  // the arbiter rejects the unknown link (and counts it)
    push.torque = t;
  }
  push.start = -1.0;
  push.duration = kWrenchHold;
  push.source = hri::PushSource::kDds;
  push.client_id = client_id;
  return push;
}

std::string TeleopFromPose(const geometry_msgs_msg_dds__PoseStamped_& s,
                           const std::string& client_id, hri::TeleopSample& out) {
  const std::string frame = s.header.frame_id != nullptr ? s.header.frame_id : "";
  if (!frame.empty() && frame != "world") {
    return "header.frame_id: '" + frame.substr(0, 64) + "' (targets are in the world frame)";
  }
  out = hri::TeleopSample{};
  out.kind = hri::TeleopSample::Kind::kTarget;
  out.position = {s.pose.position.x, s.pose.position.y, s.pose.position.z};
  const auto& q = s.pose.orientation;
  out.orientation = {q.w, q.x, q.y, q.z};
  out.source = hri::PushSource::kDds;
  out.client_id = client_id;
  return "";
}

std::string TeleopFromTwist(const geometry_msgs_msg_dds__Twist_& t, const char* frame_id,
                            const std::string& client_id, hri::TeleopSample& out) {
  const std::string frame = frame_id != nullptr ? frame_id : "";
  if (!frame.empty() && frame != "world" && frame != "tool") {
    return "header.frame_id: '" + frame.substr(0, 64) + "' (expected world or tool)";
  }
  out = hri::TeleopSample{};
  out.kind = hri::TeleopSample::Kind::kTwist;
  out.linear = {t.linear.x, t.linear.y, t.linear.z};
  out.angular = {t.angular.x, t.angular.y, t.angular.z};
  out.tool_frame = frame == "tool";
  out.source = hri::PushSource::kDds;
  out.client_id = client_id;
  return "";
}

namespace {
char* Text(const std::string& s) { return const_cast<char*>(s.c_str()); }
geometry_msgs_msg_dds__Pose_ Pose(const hri::StatusPose& p) {
  geometry_msgs_msg_dds__Pose_ out{};
  out.position = {p.position.x(), p.position.y(), p.position.z()};
  out.orientation = {p.orientation.x(), p.orientation.y(), p.orientation.z(), p.orientation.w()};
  return out;
}
}  // namespace

void StatusSample(const hri::SessionStatus& s, std::vector<hrisim_msgs_msg_dds__PushAck_>& acks,
                  hrisim_msgs_msg_dds__Status_& msg) {
  msg = hrisim_msgs_msg_dds__Status_{};
  msg.header.stamp = ToStamp(s.header.stamp_ns);
  msg.header.frame_id = Text(s.header.frame_id);
  msg.scenario = Text(s.scenario);
  msg.mode = Text(s.mode);
  msg.sim_time = s.sim_time;
  msg.tool_pose = Pose(s.tool_pose);
  msg.desired_pose = Pose(s.desired_pose);
  msg.position_error = s.position_error;
  msg.orientation_error = s.orientation_error;
  msg.joint_error_norm = s.joint_error_norm;
  for (std::size_t i = 0; i < 7; ++i) msg.gamma[i] = s.gamma[i];
  msg.active_pushes = s.active_pushes;
  msg.pushes_accepted = s.pushes_accepted;
  msg.pushes_applied = s.pushes_applied;
  msg.pushes_rejected = s.pushes_rejected;
  msg.rejected_non_finite = s.rejected_non_finite;
  msg.rejected_unknown_link = s.rejected_unknown_link;
  msg.rejected_point_too_far = s.rejected_point_too_far;
  msg.rejected_bad_duration = s.rejected_bad_duration;
  msg.rejected_oversized_string = s.rejected_oversized_string;
  msg.rejected_too_many_clients = s.rejected_too_many_clients;
  msg.rejected_rate_limited = s.rejected_rate_limited;
  msg.force_clamped = s.force_clamped;
  msg.torque_clamped = s.torque_clamped;
  msg.samples_received = s.samples_received;
  msg.samples_coalesced = s.samples_coalesced;
  msg.realtime_factor = s.realtime_factor;
  acks.clear();
  for (const hri::StatusPushAck& a : s.recent_acks) {
    hrisim_msgs_msg_dds__PushAck_ out{};
    out.client_id = Text(a.client_id);
    out.seq = a.seq;
    out.verdict = Text(a.verdict);
    out.applied = a.applied;
    out.applied_stamp = ToStamp(a.applied_stamp_ns);
    out.applied_sim_time = a.applied_sim_time;
    acks.push_back(out);
  }
  msg.recent_acks._length = msg.recent_acks._maximum = static_cast<uint32_t>(acks.size());
  msg.recent_acks._buffer = acks.data();
  msg.recent_acks._release = false;
  msg.reflex = Text(s.reflex);
  msg.reflex_time = s.reflex_time;
  msg.reflex_joint = s.reflex_joint;
  msg.reflex_value = s.reflex_value;
  msg.reflex_limit = s.reflex_limit;
  msg.teleop_live = s.teleop_live;
  msg.teleop_owner = Text(s.teleop_owner);
  msg.teleop_busy = s.teleop_busy;
  msg.teleop_dropped = s.teleop_dropped;
  msg.teleop_clipped = s.teleop_clipped;
  msg.teleop_message = Text(s.teleop_message);
  msg.teleop_has_target = s.teleop_has_target;
  msg.teleop_target = Pose(s.teleop_target);
  msg.teleop_at_rest = s.teleop_at_rest;
  msg.recording = Text(s.recording);
  msg.controller = Text(s.controller);
}

StatusView StatusFromSample(const hrisim_msgs_msg_dds__Status_& status) {
  const hrisim_msgs_msg_dds__Status_* s = &status;
  StatusView v;
  v.scenario = StatusText(s->scenario);
  v.mode = StatusText(s->mode);
  v.reflex = StatusText(s->reflex);
  v.reflex_time = s->reflex_time;
  v.reflex_joint = s->reflex_joint;
  v.reflex_value = s->reflex_value;
  v.reflex_limit = s->reflex_limit;
  v.sim_time = s->sim_time;
  v.tool_position = {s->tool_pose.position.x, s->tool_pose.position.y, s->tool_pose.position.z};
  v.tool_orientation = {s->tool_pose.orientation.w, s->tool_pose.orientation.x,
                        s->tool_pose.orientation.y, s->tool_pose.orientation.z};
  v.desired_position = {s->desired_pose.position.x, s->desired_pose.position.y,
                        s->desired_pose.position.z};
  v.desired_orientation = {s->desired_pose.orientation.w, s->desired_pose.orientation.x,
                           s->desired_pose.orientation.y, s->desired_pose.orientation.z};
  v.position_error = s->position_error;
  v.orientation_error = s->orientation_error;
  v.joint_error_norm = s->joint_error_norm;
  for (int j = 0; j < 7; ++j) v.gamma[j] = s->gamma[j];
  v.active_pushes = s->active_pushes;
  v.pushes_accepted = s->pushes_accepted;
  v.pushes_applied = s->pushes_applied;
  v.pushes_rejected = s->pushes_rejected;
  v.rejected_by = {s->rejected_non_finite,       s->rejected_unknown_link,
                   s->rejected_point_too_far,    s->rejected_bad_duration,
                   s->rejected_oversized_string, s->rejected_too_many_clients,
                   s->rejected_rate_limited};
  v.force_clamped = s->force_clamped;
  v.torque_clamped = s->torque_clamped;
  v.realtime_factor = s->realtime_factor;
  for (uint32_t k = 0; k < s->recent_acks._length; ++k) {
    const hrisim_msgs_msg_dds__PushAck_& a = s->recent_acks._buffer[k];
    v.acks.push_back(PushAckView{StatusText(a.client_id), a.seq, StatusText(a.verdict), a.applied,
                                 a.applied_sim_time, FromStamp(a.applied_stamp)});
  }
  v.teleop_live = s->teleop_live;
  v.teleop_owner = StatusText(s->teleop_owner);
  v.teleop_busy = s->teleop_busy;
  v.teleop_dropped = s->teleop_dropped;
  v.teleop_clipped = s->teleop_clipped;
  v.teleop_message = StatusText(s->teleop_message);
  if (s->teleop_has_target) {
    const auto& t = s->teleop_target;
    v.teleop_target = std::array<double, 3>{t.position.x, t.position.y, t.position.z};
    v.teleop_target_orientation = {t.orientation.w, t.orientation.x, t.orientation.y,
                                   t.orientation.z};
  }
  v.teleop_at_rest = s->teleop_at_rest;
  v.recording = StatusText(s->recording);
  v.controller = StatusText(s->controller);
  return v;
}

}  // namespace hrisim::net::detail
