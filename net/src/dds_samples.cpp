#include "dds_samples.h"

namespace hrisim::net::detail {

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

}  // namespace hrisim::net::detail
