// The session's status as one plain struct: what rt/hrisim/status carries
// (hrisim_msgs/msg/Status, net/idl/HrisimMsgs.idl), the bag's /hrisim/status and the viewer
// state's "status" object. It is built once from a snapshot (MakeSessionStatus); the DDS bridge,
// the bag and the viewer each serialize this one struct, the last two through
// VisitSessionStatus, which names every field in the message's order (status_fields_test holds
// the IDL, the bag's .msg text and the JSON to its names and types). World frame, SI units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <concepts>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/hri/simulation/snapshot.h"

namespace hrisim::hri {

/// std_msgs/Header of the status: its time (CLOCK_REALTIME, ns) and frame ("world").
struct StatusHeader {
  std::int64_t stamp_ns = 0;
  std::string frame_id = "world";
};

/// geometry_msgs/Pose: a position (m) and a unit quaternion.
struct StatusPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// hrisim_msgs/PushAck: what became of a recent push (the DDS bridge's; empty elsewhere).
struct StatusPushAck {
  std::string client_id;
  std::uint32_t seq = 0;
  std::string verdict;  ///< "accepted", "non_finite", "unknown_link", ...
  bool applied = false;
  std::int64_t applied_stamp_ns = 0;  ///< CLOCK_REALTIME of the tick that applied it
  double applied_sim_time = 0.0;      ///< s
};

/// hrisim_msgs/msg/Status, field for field (net/idl/HrisimMsgs.idl says what each means).
struct SessionStatus {
  StatusHeader header;
  std::string scenario;
  std::string mode;  ///< SessionModeName
  double sim_time = 0.0;
  StatusPose tool_pose, desired_pose;
  double position_error = 0.0, orientation_error = 0.0, joint_error_norm = 0.0;
  std::array<double, 7> gamma{};
  std::uint32_t active_pushes = 0;
  std::uint64_t pushes_accepted = 0, pushes_applied = 0, pushes_rejected = 0;
  std::uint64_t rejected_non_finite = 0, rejected_unknown_link = 0, rejected_point_too_far = 0,
                rejected_bad_duration = 0, rejected_oversized_string = 0,
                rejected_too_many_clients = 0, rejected_rate_limited = 0;
  std::uint64_t force_clamped = 0, torque_clamped = 0;
  std::uint64_t samples_received = 0, samples_coalesced = 0;  ///< the DDS bridge's (0 elsewhere)
  double realtime_factor = 0.0;
  std::vector<StatusPushAck> recent_acks;  ///< the DDS bridge's (empty elsewhere)
  std::string reflex;                      ///< the reflex that stopped the arm, "" when none
  double reflex_time = 0.0;
  std::uint32_t reflex_joint = 0;  ///< 1..7, 0 when not a joint reflex
  double reflex_value = 0.0, reflex_limit = 0.0;
  bool teleop_live = false;
  std::string teleop_owner;
  std::uint64_t teleop_busy = 0, teleop_dropped = 0, teleop_clipped = 0;
  std::string teleop_message;
  bool teleop_has_target = false;
  /// The target in use when teleop_has_target; else position 0 and the desired orientation.
  StatusPose teleop_target;
  bool teleop_at_rest = true;
  std::string recording;   ///< "off", "recording DIR" or "stopped: why"
  std::string controller;  ///< the law that runs (controller.type)
};

/// The status of `snapshot` at `stamp_ns`, with what the live session adds: the teleoperation
/// owner and its counters, and the recording's state.
SessionStatus MakeSessionStatus(const Snapshot& snapshot, const TeleopOwnership& owner,
                                const std::string& recording, std::int64_t stamp_ns);

/// Calls visit(name, field) for every field of `s` (a SessionStatus, const or not) in the
/// message's order, header first; the field is a StatusHeader, std::string, double,
/// std::uint32_t, std::uint64_t, bool, StatusPose, std::array<double, 7> or
/// std::vector<StatusPushAck>, const when `s` is.
template <typename Status, typename Visit>
requires std::same_as<std::remove_cvref_t<Status>, SessionStatus>
void VisitSessionStatus(Status&& s, Visit&& visit) {
  visit("header", s.header);
  visit("scenario", s.scenario);
  visit("mode", s.mode);
  visit("sim_time", s.sim_time);
  visit("tool_pose", s.tool_pose);
  visit("desired_pose", s.desired_pose);
  visit("position_error", s.position_error);
  visit("orientation_error", s.orientation_error);
  visit("joint_error_norm", s.joint_error_norm);
  visit("gamma", s.gamma);
  visit("active_pushes", s.active_pushes);
  visit("pushes_accepted", s.pushes_accepted);
  visit("pushes_applied", s.pushes_applied);
  visit("pushes_rejected", s.pushes_rejected);
  visit("rejected_non_finite", s.rejected_non_finite);
  visit("rejected_unknown_link", s.rejected_unknown_link);
  visit("rejected_point_too_far", s.rejected_point_too_far);
  visit("rejected_bad_duration", s.rejected_bad_duration);
  visit("rejected_oversized_string", s.rejected_oversized_string);
  visit("rejected_too_many_clients", s.rejected_too_many_clients);
  visit("rejected_rate_limited", s.rejected_rate_limited);
  visit("force_clamped", s.force_clamped);
  visit("torque_clamped", s.torque_clamped);
  visit("samples_received", s.samples_received);
  visit("samples_coalesced", s.samples_coalesced);
  visit("realtime_factor", s.realtime_factor);
  visit("recent_acks", s.recent_acks);
  visit("reflex", s.reflex);
  visit("reflex_time", s.reflex_time);
  visit("reflex_joint", s.reflex_joint);
  visit("reflex_value", s.reflex_value);
  visit("reflex_limit", s.reflex_limit);
  visit("teleop_live", s.teleop_live);
  visit("teleop_owner", s.teleop_owner);
  visit("teleop_busy", s.teleop_busy);
  visit("teleop_dropped", s.teleop_dropped);
  visit("teleop_clipped", s.teleop_clipped);
  visit("teleop_message", s.teleop_message);
  visit("teleop_has_target", s.teleop_has_target);
  visit("teleop_target", s.teleop_target);
  visit("teleop_at_rest", s.teleop_at_rest);
  visit("recording", s.recording);
  visit("controller", s.controller);
}

/// The field names of VisitSessionStatus, in its order.
std::vector<std::string> SessionStatusFieldNames();

}  // namespace hrisim::hri
