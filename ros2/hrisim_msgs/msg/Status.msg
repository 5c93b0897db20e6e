# The session's state (topic /hrisim/status), world frame, SI units.
std_msgs/Header header
string scenario
string mode
float64 sim_time
geometry_msgs/Pose tool_pose
geometry_msgs/Pose desired_pose
float64 position_error
float64 orientation_error
float64 joint_error_norm
float64[7] gamma
uint32 active_pushes
uint64 pushes_accepted
uint64 pushes_applied
uint64 pushes_rejected
uint64 rejected_non_finite
uint64 rejected_unknown_link
uint64 rejected_point_too_far
uint64 rejected_bad_duration
uint64 rejected_oversized_string
uint64 rejected_too_many_clients
uint64 rejected_rate_limited
uint64 force_clamped
uint64 torque_clamped
uint64 samples_received
uint64 samples_coalesced
float64 realtime_factor
PushAck[] recent_acks
# The reflex that stopped the arm (mode "reflex"): its name ("" when none), the session time it
# tripped at (s), the joint (1..7, 0 when not a joint reflex), the value and the limit it crossed.
string reflex
float64 reflex_time
uint32 reflex_joint
float64 reflex_value
float64 reflex_limit
# Teleoperation: whether an operator has taken control, who owns the target ("" when none; DDS
# writers are "dds/" and their GUID in hex), the samples refused because another source owned it
# and those dropped as non-finite or oversized, the targets moved into the workspace (the newest
# one's reason), the target in use (valid when teleop_has_target) and whether the reference is at
# rest.
bool teleop_live
string teleop_owner
uint64 teleop_busy
uint64 teleop_dropped
uint64 teleop_clipped
string teleop_message
bool teleop_has_target
geometry_msgs/Pose teleop_target
bool teleop_at_rest
# The recording: "off", "recording DIR", or "stopped: " and why it stopped (a full disk).
string recording
# The control law that runs (controller.type).
string controller
