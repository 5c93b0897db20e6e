# The external law's counters (topic /hrisim/controller/status, 10 Hz). header.stamp: wall clock.
# mode: "lockstep" or "realtime"; state: "waiting" (no answer yet), "running" or the fault that
# stopped the arm ("controller_timeout").
std_msgs/Header header
string mode
string state
uint64 states_published
uint64 commands_received
uint64 commands_applied
uint64 rejected_size  # effort not of 7 values
uint64 rejected_non_finite  # an effort NaN or infinite
uint64 rejected_names  # names given but not the URDF's 7 joints
uint64 commands_clamped  # an effort beyond its URDF limit (clamped to it)
uint64 unmatched  # valid commands whose stamp answered no state the law still awaited
uint64 faults  # controller_timeout reported
builtin_interfaces/Time last_state_stamp
builtin_interfaces/Time last_command_stamp
float64 round_trip_p50  # s, state written to its command taken in
float64 round_trip_p99
float64 round_trip_max
