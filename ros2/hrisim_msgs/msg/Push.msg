# One push (topic /hrisim/push). header.stamp: when the client sent it (latency runs from it).
std_msgs/Header header
string client_id  # the client: its pushes end together
string link  # link_1 .. link_7, or tool
geometry_msgs/Vector3 point  # m, link frame
geometry_msgs/Vector3 force  # N, world frame
geometry_msgs/Vector3 torque  # N m, world frame
float64 duration  # s, at most 5
uint32 seq  # numbers the client's pushes; 0: every sample is a new push
