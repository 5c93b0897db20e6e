# The reference of one control tick (topic /hrisim/controller/reference), world frame, SI units.
# header.stamp: the tick's sim time, the stamp of the joint state of the same tick.
std_msgs/Header header
geometry_msgs/Pose pose  # desired pose of the tool tip frame
geometry_msgs/Twist twist  # its velocity: m/s, rad/s
geometry_msgs/Accel accel  # its acceleration: m/s^2, rad/s^2
float64[7] joint_position  # q_d, rad
float64[7] joint_velocity  # dq_d, rad/s
float64[7] joint_acceleration  # ddq_d, rad/s^2
