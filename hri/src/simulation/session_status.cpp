#include "hrisim/hri/simulation/session_status.h"

namespace hrisim::hri {

SessionStatus MakeSessionStatus(const Snapshot& snap, const TeleopOwnership& owner,
                                const std::string& recording, std::int64_t stamp_ns) {
  SessionStatus s;
  s.header.stamp_ns = stamp_ns;
  s.scenario = snap.scenario;
  s.mode = SessionModeName(snap.mode);
  s.sim_time = snap.sim_time;
  s.tool_pose.position = snap.tool_pose.translation();
  s.tool_pose.orientation = Eigen::Quaterniond(snap.tool_pose.linear());
  s.desired_pose.position = snap.desired_position;
  s.desired_pose.orientation = snap.desired_orientation;
  s.position_error = snap.position_error;
  s.orientation_error = snap.orientation_error;
  s.joint_error_norm = snap.joint_error_norm;
  for (int i = 0; i < 7; ++i) s.gamma[static_cast<std::size_t>(i)] = snap.gamma[i];
  s.active_pushes = static_cast<std::uint32_t>(snap.pushes.size());
  const PushCounters& c = snap.push_counters;
  auto rejected = [&c](PushVerdict v) { return c.rejected[static_cast<int>(v)]; };
  s.pushes_accepted = c.accepted;
  s.pushes_applied = c.applied;
  s.pushes_rejected = c.rejected_total();
  s.rejected_non_finite = rejected(PushVerdict::kNonFinite);
  s.rejected_unknown_link = rejected(PushVerdict::kUnknownLink);
  s.rejected_point_too_far = rejected(PushVerdict::kPointTooFar);
  s.rejected_bad_duration = rejected(PushVerdict::kBadDuration);
  s.rejected_oversized_string = rejected(PushVerdict::kOversizedString);
  s.rejected_too_many_clients = rejected(PushVerdict::kTooManyClients);
  s.rejected_rate_limited = rejected(PushVerdict::kRateLimited);
  s.force_clamped = c.force_clamped;
  s.torque_clamped = c.torque_clamped;
  s.realtime_factor = snap.realtime_factor;
  if (snap.reflex) {
    s.reflex = snap.reflex->name;
    s.reflex_time = snap.reflex->t;
    s.reflex_joint = static_cast<std::uint32_t>(snap.reflex->joint + 1);
    s.reflex_value = snap.reflex->value;
    s.reflex_limit = snap.reflex->limit;
  }
  s.teleop_live = snap.teleop.live;
  s.teleop_owner = owner.owner;
  s.teleop_busy = owner.counters.busy;
  s.teleop_dropped = owner.counters.dropped;
  s.teleop_clipped = snap.teleop.clipped;
  s.teleop_message = snap.teleop.message;
  s.teleop_has_target = snap.teleop.target.has_value();
  s.teleop_target.position = snap.teleop.target.value_or(Eigen::Vector3d::Zero());
  s.teleop_target.orientation = snap.teleop.target_orientation.value_or(snap.desired_orientation);
  s.teleop_at_rest = snap.teleop.at_rest;
  s.recording = recording;
  s.controller = snap.controller;
  return s;
}

std::vector<std::string> SessionStatusFieldNames() {
  std::vector<std::string> names;
  VisitSessionStatus(SessionStatus{},
                     [&names](const char* name, const auto&) { names.emplace_back(name); });
  return names;
}

}  // namespace hrisim::hri
