// Received DDS samples as pushes: the pure part of the bridge's listeners (no participant needed;
// the fuzzer tests/fuzz/fuzz_push.cpp calls it too). Internal: it includes the generated types.
#pragma once

#include <string>
#include <vector>

#include "Geometry.h"
#include "HrisimMsgs.h"
#include "hrisim/hri/simulation/push.h"
#include "hrisim/hri/simulation/session_status.h"
#include "hrisim/hri/simulation/snapshot.h"
#include "hrisim/hri/simulation/teleop_input.h"
#include "hrisim/net/dds_client.h"

namespace hrisim::net::detail {

/// How long (s) each rt/hrisim/wrench sample acts (README's limits: "DDS wrench sample hold").
inline constexpr double kWrenchHold = 0.1;

/// Index 0..6 of `link` among `link_names` (link_1..link_7; "tool" is link_7), -1 when unknown.
int SampleLinkIndex(const std::vector<std::string>& link_names, const std::string& link);

/// An rt/hrisim/push sample as a push (source "dds", step profile, starting now), fields copied
/// unchanged: the arbiter validates them. Null strings read as empty.
hri::Push PushFromSample(const hrisim_msgs_msg_dds__Push_& sample);

/// An rt/hrisim/wrench sample of one writer (`client_id`) as a push of kWrenchHold s on the link
/// named by header.frame_id at its origin. Force and torque are in that link's frame: they are
/// turned into the world frame with the snapshot's link pose when the link is known (else passed
/// on unchanged, and the arbiter rejects the unknown link).
hri::Push PushFromWrench(const geometry_msgs_msg_dds__WrenchStamped_& sample,
                         const std::string& client_id, const std::vector<std::string>& link_names,
                         const hri::Snapshot* snapshot);

/// An rt/hrisim/target sample as a teleoperation target (world frame; header.frame_id must be
/// "world" or empty). Returns "" or why it is refused; the admission checks the values.
std::string TeleopFromPose(const geometry_msgs_msg_dds__PoseStamped_& sample,
                           const std::string& client_id, hri::TeleopSample& out);
/// A twist sample (frame "world", "tool", or "" for world) as a teleoperation twist.
std::string TeleopFromTwist(const geometry_msgs_msg_dds__Twist_& twist, const char* frame_id,
                            const std::string& client_id, hri::TeleopSample& out);

/// `status` as the rt/hrisim/status sample `msg`, every field: its strings point into `status`
/// and its recent_acks into `acks` (both must outlive `msg`).
void StatusSample(const hri::SessionStatus& status,
                  std::vector<hrisim_msgs_msg_dds__PushAck_>& acks,
                  hrisim_msgs_msg_dds__Status_& msg);

/// The longest text field of a status a client reads, bytes (the simulator's longest, a recording's
/// path or a clipped target's message, are far shorter).
inline constexpr std::size_t kMaxStatusText = 1024;

/// An rt/hrisim/status sample as the clients read it (`hrisim push`, `hrisim target`): text cut at
/// kMaxStatusText bytes with control characters written as \xNN (the commands print it), null as
/// empty; numbers copied unchanged.
StatusView StatusFromSample(const hrisim_msgs_msg_dds__Status_& sample);

}  // namespace hrisim::net::detail
