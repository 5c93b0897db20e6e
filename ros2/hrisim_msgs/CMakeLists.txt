# hrisim's messages for a ROS 2 workspace: colcon build --packages-select hrisim_msgs.
cmake_minimum_required(VERSION 3.8)
project(hrisim_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Push.msg"
  "msg/PushAck.msg"
  "msg/Status.msg"
  "msg/SessionInput.msg"
  "msg/ControllerReference.msg"
  "msg/ControllerStatus.msg"
  DEPENDENCIES builtin_interfaces geometry_msgs std_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
