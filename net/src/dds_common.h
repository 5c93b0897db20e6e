// Internal helpers shared by the bridge and the clients (Cyclone DDS C API).
#pragma once

#include <dds/dds.h>

#include <array>
#include <cstdint>
#include <string>

#include "Geometry.h"
#include "HrisimMsgs.h"
#include "JointState.h"
#include "hrisim/hri/simulation/topics.h"
#include "hrisim/net/dds_bridge.h"

namespace hrisim::net::detail {

// The DDS names of the topics (hri/include/hrisim/hri/simulation/topics.h holds them all).
inline constexpr const char* kPushTopic = hri::topics::kPush.dds;
inline constexpr const char* kWrenchTopic = hri::topics::kWrench.dds;
inline constexpr const char* kJointStatesTopic = hri::topics::kJointStates.dds;
inline constexpr const char* kStatusTopic = hri::topics::kStatus.dds;
inline constexpr const char* kTargetTopic = hri::topics::kTarget.dds;
inline constexpr const char* kTargetTwistTopic = hri::topics::kTargetTwist.dds;
inline constexpr const char* kToolWrenchTopic = hri::topics::kToolWrench.dds;
inline constexpr const char* kToolWrenchToolTopic = hri::topics::kToolWrenchTool.dds;

/// The teleoperation client id of a DDS writer: "dds/" and its participant's GUID prefix in hex
/// (the same in every process, so a client finds itself as the owner in the status; the writers
/// of one participant are one operator).
inline std::string TeleopClientId(const dds_guid_t& guid) {
  static const char* kHex = "0123456789abcdef";
  std::string id = "dds/";
  for (int i = 0; i < 12; ++i) {
    const unsigned char b = guid.v[i];
    id += kHex[b >> 4];
    id += kHex[b & 15];
  }
  return id;
}

/// Throws DdsError when a DDS call returned an error.
inline dds_entity_t Check(dds_entity_t entity, const char* what) {
  if (entity < 0) {
    throw DdsError(std::string(what) + ": " + dds_strretcode(entity));
  }
  return entity;
}

/// A topic of type `descriptor` named `name`; throws DdsError naming it.
inline dds_entity_t CreateTopic(dds_entity_t participant, const dds_topic_descriptor_t* descriptor,
                                const char* name) {
  return Check(dds_create_topic(participant, descriptor, name, nullptr, nullptr),
               (std::string("dds_create_topic ") + name).c_str());
}

/// A QoS object freed at scope end.
class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(qos_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

/// Reader QoS that matches any writer: best effort, volatile, automatic liveliness (any lease).
inline void SetPermissiveReaderQos(dds_qos_t* qos, int32_t depth) {
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
}

inline builtin_interfaces_msg_dds__Time_ ToStamp(std::int64_t ns) {
  builtin_interfaces_msg_dds__Time_ t;
  t.sec = static_cast<int32_t>(ns / 1000000000);
  t.nanosec = static_cast<uint32_t>(ns % 1000000000);
  return t;
}

inline std::int64_t FromStamp(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000 + static_cast<std::int64_t>(t.nanosec);
}

/// The arrays a JointState sample of the 7 joints points into (they must outlive the sample).
struct JointStateArrays {
  std::array<char*, 7> names{};
  std::array<double, 7> position{}, velocity{}, effort{};  ///< rad, rad/s, N m
};

/// A JointState sample stamped `stamp_ns` (ns) whose names and values point into `arrays`.
inline sensor_msgs_msg_dds__JointState_ JointStateSample(std::int64_t stamp_ns,
                                                         JointStateArrays& arrays) {
  sensor_msgs_msg_dds__JointState_ msg{};
  msg.header.stamp = ToStamp(stamp_ns);
  msg.header.frame_id = const_cast<char*>("");
  msg.name._length = msg.name._maximum = 7;
  msg.name._buffer = arrays.names.data();
  msg.name._release = false;
  const auto set = [](dds_sequence_double& seq, std::array<double, 7>& values) {
    seq._length = seq._maximum = 7;
    seq._buffer = values.data();
    seq._release = false;
  };
  set(msg.position, arrays.position);
  set(msg.velocity, arrays.velocity);
  set(msg.effort, arrays.effort);
  return msg;
}

}  // namespace hrisim::net::detail
