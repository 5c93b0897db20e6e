// The topics of hrisim's messages, each in one place: its ROS 2 name (what `ros2 topic list` and
// a bag show), the DDS name ROS 2 gives it ("rt" and the ROS 2 name), and its type. The DDS
// bridge and its clients use the DDS names, the bags the ROS 2 names.
#pragma once

#include <string_view>

namespace hrisim::hri::topics {

/// One topic: names and type as C strings (the DDS C API takes them so).
struct Topic {
  const char* ros;   ///< "/hrisim/status"
  const char* dds;   ///< "rt/hrisim/status"
  const char* type;  ///< "hrisim_msgs/msg/Status"
};

/// True when `dds` is the DDS name ROS 2 gives `ros`: "rt" followed by it.
constexpr bool IsDdsNameOf(std::string_view dds, std::string_view ros) {
  return dds.size() == ros.size() + 2 && dds.substr(0, 2) == "rt" && dds.substr(2) == ros;
}

// In over DDS: pushes, wrench streams, teleoperation targets and twists.
inline constexpr Topic kPush{"/hrisim/push", "rt/hrisim/push", "hrisim_msgs/msg/Push"};
inline constexpr Topic kWrench{"/hrisim/wrench", "rt/hrisim/wrench",
                               "geometry_msgs/msg/WrenchStamped"};
inline constexpr Topic kTarget{"/hrisim/target", "rt/hrisim/target",
                               "geometry_msgs/msg/PoseStamped"};
inline constexpr Topic kTargetTwist{"/hrisim/target_twist", "rt/hrisim/target_twist",
                                    "geometry_msgs/msg/TwistStamped"};
// Out over DDS, and recorded in a live session's bag.
inline constexpr Topic kJointStates{"/hrisim/joint_states", "rt/hrisim/joint_states",
                                    "sensor_msgs/msg/JointState"};
inline constexpr Topic kStatus{"/hrisim/status", "rt/hrisim/status", "hrisim_msgs/msg/Status"};
inline constexpr Topic kToolWrench{"/hrisim/tool_wrench", "rt/hrisim/tool_wrench",
                                   "geometry_msgs/msg/WrenchStamped"};
/// Out over DDS only: the tool wrench in the tool frame.
inline constexpr Topic kToolWrenchTool{"/hrisim/tool_wrench_tool", "rt/hrisim/tool_wrench_tool",
                                       "geometry_msgs/msg/WrenchStamped"};
// In bags only: the session (the hrisim version and the scenario's text) and the inputs.
inline constexpr Topic kSession{"/hrisim/session", "rt/hrisim/session", "std_msgs/msg/String"};
inline constexpr Topic kInputs{"/hrisim/inputs", "rt/hrisim/inputs",
                               "hrisim_msgs/msg/SessionInput"};

/// Every topic above.
inline constexpr Topic kAll[] = {kPush,   kWrench,     kTarget,         kTargetTwist, kJointStates,
                                 kStatus, kToolWrench, kToolWrenchTool, kSession,     kInputs};

static_assert(
    [] {
      for (const Topic& t : kAll) {
        if (!IsDdsNameOf(t.dds, t.ros)) return false;
      }
      return true;
    }(),
    "a topic's DDS name is not \"rt\" and its ROS 2 name");

}  // namespace hrisim::hri::topics
