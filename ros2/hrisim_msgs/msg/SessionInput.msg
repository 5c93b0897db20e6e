# One input a live session took before a control tick, with that tick.
uint64 segment  # sessions handed over before the one that took it (0: the first)
int64 tick  # ticks that session had done when it took the input
string kind  # push end_client pause resume take_control target twist teleop_stop swap end
uint64 push_id
uint64 push_client
int32 push_link_index  # 0..6: link_1..link_7
float64[3] push_point  # m, link frame
float64[3] push_force  # N, world
float64[3] push_torque  # N m, world
float64 push_start  # s, sim time; < 0: this tick
float64 push_duration  # s
string push_profile  # step ramp half_sine fade
bool push_force_clamped
bool push_torque_clamped
uint64 client  # end_client: the client's key
float64[7] values  # target: x y z (m), w x y z; twist: linear (m/s), angular (rad/s)
bool tool_frame  # twist in the tool frame
uint64 teleop_id
float64 hold  # s a twist holds
bool restart  # swap: a restart by itself
string scenario  # swap: the new session's scenario (YAML)
string trajectory_hash  # swap, end: FNV-1a of q and dq of every tick so far (hex)
