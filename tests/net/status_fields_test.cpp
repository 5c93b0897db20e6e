// One status, three outputs: the IDL of rt/hrisim/status (net/idl/HrisimMsgs.idl, parsed here), the
// bag's .msg definition of hrisim_msgs/msg/Status (the text the bag stores, parsed here) and the
// viewer state's "status" object carry the fields of hri::SessionStatus, by name, in order and
// by type, PushAck's fields too. With a distinct value in every field, the bag's CDR equals Cyclone
// DDS's own serialization of the sample the bridge writes (so the bridge maps every field to its
// own), and the JSON holds each value under its name. No participant: no network, no label.
#include <dds/ddsi/ddsi_cdrstream.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "HrisimMsgs.h"
#include "dds_samples.h"
#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/simulation/session_status.h"
#include "hrisim/hri/simulation/topics.h"
#include "status_json.h"

namespace hrisim {
namespace {

using nlohmann::json;
using Fields = std::vector<std::pair<std::string, std::string>>;  // name, kind

// The kinds the three descriptions share: "header", "string", "float64", "uint32", "uint64",
// "bool", "pose", "float64[7]", "acks" (a sequence of PushAck).
struct KindOf {
  Fields& out;
  void operator()(const char* n, const hri::StatusHeader&) const { out.emplace_back(n, "header"); }
  void operator()(const char* n, const std::string&) const { out.emplace_back(n, "string"); }
  void operator()(const char* n, double) const { out.emplace_back(n, "float64"); }
  void operator()(const char* n, std::uint32_t) const { out.emplace_back(n, "uint32"); }
  void operator()(const char* n, std::uint64_t) const { out.emplace_back(n, "uint64"); }
  void operator()(const char* n, bool) const { out.emplace_back(n, "bool"); }
  void operator()(const char* n, const hri::StatusPose&) const { out.emplace_back(n, "pose"); }
  void operator()(const char* n, const std::array<double, 7>&) const {
    out.emplace_back(n, "float64[7]");
  }
  void operator()(const char* n, const std::vector<hri::StatusPushAck>&) const {
    out.emplace_back(n, "acks");
  }
};

Fields StructFields() {
  Fields f;
  hri::VisitSessionStatus(hri::SessionStatus{}, KindOf{f});
  return f;
}

std::string Trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// The members of `struct NAME {...};` in the IDL text: "TYPE NAME;" or "TYPE NAME[N];" lines
// (comments and annotations dropped), the type as the IDL writes it and "[N]" appended.
Fields IdlStruct(const std::string& idl, const std::string& name) {
  const std::size_t start = idl.find("struct " + name + " {");
  EXPECT_NE(start, std::string::npos) << name;
  const std::size_t end = idl.find("};", start);
  std::istringstream body(idl.substr(start, end - start));
  std::string line;
  std::getline(body, line);  // "struct NAME {"
  Fields fields;
  while (std::getline(body, line)) {
    if (const std::size_t c = line.find("//"); c != std::string::npos) line.resize(c);
    line = Trim(line);
    while (!line.empty() && line[0] == '@') line = Trim(line.substr(line.find(' ')));
    if (line.empty()) continue;
    EXPECT_EQ(line.back(), ';') << line;
    line.pop_back();
    const std::size_t space = line.rfind(' ');
    std::string type = line.substr(0, space), member = line.substr(space + 1);
    if (const std::size_t b = member.find('['); b != std::string::npos) {
      type += member.substr(b);
      member.resize(b);
    }
    fields.emplace_back(member, type);
  }
  return fields;
}

// The IDL's types as the shared kinds.
std::string IdlKind(const std::string& type) {
  static const std::map<std::string, std::string> kinds = {
      {"std_msgs::msg::dds_::Header_", "header"},
      {"string", "string"},
      {"double", "float64"},
      {"uint32", "uint32"},
      {"uint64", "uint64"},
      {"boolean", "bool"},
      {"geometry_msgs::msg::dds_::Pose_", "pose"},
      {"double[7]", "float64[7]"},
      {"sequence<hrisim_msgs::msg::dds_::PushAck_>", "acks"},
      {"builtin_interfaces::msg::dds_::Time_", "time"}};
  const auto found = kinds.find(type);
  return found == kinds.end() ? "unknown IDL type " + type : found->second;
}

// The fields of the .msg section of `type` in a definition ("TYPE NAME" lines up to the next
// "=====" separator; the first section when `type` is empty, else the one after "MSG: type").
Fields MsgSection(const std::string& definition, const std::string& type) {
  std::size_t start = 0;
  if (!type.empty()) {
    start = definition.find("MSG: " + type + "\n");
    EXPECT_NE(start, std::string::npos) << type;
    start = definition.find('\n', start) + 1;
  }
  const std::size_t end = definition.find("\n=====", start);
  std::istringstream body(definition.substr(start, end - start));
  Fields fields;
  for (std::string line; std::getline(body, line);) {
    if (const std::size_t c = line.find('#'); c != std::string::npos) line.resize(c);
    line = Trim(line);
    if (line.empty()) continue;
    const std::size_t space = line.find(' ');
    fields.emplace_back(Trim(line.substr(space + 1)), line.substr(0, space));
  }
  return fields;
}

std::string MsgKind(const std::string& type) {
  static const std::map<std::string, std::string> kinds = {
      {"std_msgs/Header", "header"},  {"string", "string"},
      {"float64", "float64"},         {"uint32", "uint32"},
      {"uint64", "uint64"},           {"bool", "bool"},
      {"geometry_msgs/Pose", "pose"}, {"float64[7]", "float64[7]"},
      {"PushAck[]", "acks"},          {"builtin_interfaces/Time", "time"}};
  const auto found = kinds.find(type);
  return found == kinds.end() ? "unknown .msg type " + type : found->second;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Every field of a status gets a value of its own: numbers count up from 1 (no two equal, none
// zero), texts name their field, a pose and gamma take seven numbers in turn, two acks.
struct Distinct {
  double next = 1.0;
  double Take() { return next++; }
  void operator()(const char*, hri::StatusHeader& h) {
    h.stamp_ns = 1700000000123456789LL + static_cast<std::int64_t>(Take());
    h.frame_id = "world";
  }
  void operator()(const char* n, std::string& v) { v = std::string("text of ") + n; }
  void operator()(const char*, double& v) { v = Take() + 0.25; }
  void operator()(const char*, std::uint32_t& v) { v = static_cast<std::uint32_t>(Take()); }
  void operator()(const char*, std::uint64_t& v) {
    v = (std::uint64_t{1} << 40) + static_cast<std::uint64_t>(Take());
  }
  void operator()(const char*, bool& v) { v = static_cast<long>(Take()) % 2 == 1; }
  void operator()(const char*, hri::StatusPose& p) {
    p.position = Eigen::Vector3d(Take(), Take(), Take());
    p.orientation = Eigen::Quaterniond(Take(), Take(), Take(), Take());  // not unit: distinct
  }
  void operator()(const char*, std::array<double, 7>& v) {
    for (double& x : v) x = Take() + 0.5;
  }
  void operator()(const char*, std::vector<hri::StatusPushAck>& acks) {
    acks = {{"client a", 7, "accepted", true, 1700000000000000001LL, 1.5},
            {"client b", 9, "unknown_link", false, 0, 0.0}};
  }
};

hri::SessionStatus DistinctStatus() {
  hri::SessionStatus s;
  hri::VisitSessionStatus(s, Distinct{});
  return s;
}

TEST(StatusFields, TheIdlTheBagsMsgAndTheJsonCarryTheStructsFieldsInOrder) {
  const Fields fields = StructFields();
  ASSERT_EQ(fields.size(), 43u);  // the header and the 42 fields of hrisim_msgs/msg/Status
  EXPECT_EQ(hri::SessionStatusFieldNames().size(), fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    EXPECT_EQ(hri::SessionStatusFieldNames()[i], fields[i].first);
  }

  // The IDL the bridge's types are generated from.
  const std::string idl = ReadFile(HRISIM_IDL_DIR "/HrisimMsgs.idl");
  ASSERT_FALSE(idl.empty()) << HRISIM_IDL_DIR "/HrisimMsgs.idl";
  const Fields idl_fields = IdlStruct(idl, "Status_");
  ASSERT_EQ(idl_fields.size(), fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    EXPECT_EQ(idl_fields[i].first, fields[i].first) << "IDL member " << i;
    EXPECT_EQ(IdlKind(idl_fields[i].second), fields[i].second) << idl_fields[i].first;
  }

  // The definition the bag stores with its topic.
  const std::string& definition = hri::cdr::Definition(hri::topics::kStatus.type);
  ASSERT_FALSE(definition.empty());
  const Fields msg_fields = MsgSection(definition, "");
  ASSERT_EQ(msg_fields.size(), fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    EXPECT_EQ(msg_fields[i].first, fields[i].first) << ".msg field " << i;
    EXPECT_EQ(MsgKind(msg_fields[i].second), fields[i].second) << msg_fields[i].first;
  }

  // PushAck, the element of recent_acks, in both and in the JSON.
  const Fields idl_ack = IdlStruct(idl, "PushAck_");
  const Fields msg_ack = MsgSection(definition, "hrisim_msgs/PushAck");
  const Fields ack = {{"client_id", "string"},   {"seq", "uint32"},
                      {"verdict", "string"},     {"applied", "bool"},
                      {"applied_stamp", "time"}, {"applied_sim_time", "float64"}};
  ASSERT_EQ(idl_ack.size(), ack.size());
  ASSERT_EQ(msg_ack.size(), ack.size());
  for (std::size_t i = 0; i < ack.size(); ++i) {
    EXPECT_EQ(idl_ack[i].first, ack[i].first);
    EXPECT_EQ(IdlKind(idl_ack[i].second), ack[i].second) << idl_ack[i].first;
    EXPECT_EQ(msg_ack[i].first, ack[i].first);
    EXPECT_EQ(MsgKind(msg_ack[i].second), ack[i].second) << msg_ack[i].first;
  }

  // The viewer's JSON: the same keys (an object's keys come sorted), each value of its kind.
  const hri::SessionStatus status = DistinctStatus();
  const json j = net::detail::SessionStatusJson(status);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.size(), fields.size());
  for (const auto& [name, kind] : fields) {
    ASSERT_TRUE(j.contains(name)) << name;
    const json& v = j[name];
    if (kind == "header") {
      EXPECT_TRUE(v["stamp"].contains("sec") && v["stamp"].contains("nanosec")) << v;
      EXPECT_EQ(v["frame_id"], "world");
    } else if (kind == "string") {
      EXPECT_EQ(v, "text of " + name);
    } else if (kind == "float64") {
      EXPECT_TRUE(v.is_number_float()) << name;
    } else if (kind == "uint32" || kind == "uint64") {
      EXPECT_TRUE(v.is_number_unsigned()) << name;
    } else if (kind == "bool") {
      EXPECT_TRUE(v.is_boolean()) << name;
    } else if (kind == "pose") {
      EXPECT_EQ(v["position"].size(), 3u) << name;
      EXPECT_EQ(v["orientation"].size(), 4u) << name;
    } else if (kind == "float64[7]") {
      EXPECT_EQ(v.size(), 7u) << name;
    } else if (kind == "acks") {
      ASSERT_EQ(v.size(), 2u);
      EXPECT_EQ(v[0].size(), ack.size());
      for (const auto& [field, ack_kind] : ack) EXPECT_TRUE(v[0].contains(field)) << field;
    } else {
      ADD_FAILURE() << "kind " << kind;
    }
  }
}

// The values, not only the names: Cyclone DDS serializes the sample the bridge builds from a
// status (detail::StatusSample) to the bytes of the bag's CDR of the same status (both XCDR1,
// little endian; the bag's 4-byte encapsulation header aside), and the JSON holds each number.
TEST(StatusFields, EveryFieldReachesTheDdsSampleTheBagAndTheJson) {
  const hri::SessionStatus status = DistinctStatus();
  const std::vector<std::uint8_t> bag = hri::cdr::Status(status);
  ASSERT_GT(bag.size(), 4u);
  EXPECT_EQ(bag[0], 0x00);  // CDR_LE
  EXPECT_EQ(bag[1], 0x01);

  hrisim_msgs_msg_dds__Status_ msg{};
  std::vector<hrisim_msgs_msg_dds__PushAck_> acks;
  net::detail::StatusSample(status, acks, msg);
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, 1 /* XCDR1 */);
  dds_stream_writeLE(&os, reinterpret_cast<const char*>(&msg),
                     hrisim_msgs_msg_dds__Status__desc.m_ops);
  const std::vector<std::uint8_t> dds(os.x.m_buffer, os.x.m_buffer + os.x.m_index);
  dds_ostreamLE_fini(&os);
  ASSERT_EQ(dds.size(), bag.size() - 4);
  std::size_t first_difference = dds.size();
  for (std::size_t i = 0; i < dds.size(); ++i) {
    if (dds[i] != bag[i + 4]) {
      first_difference = i;
      break;
    }
  }
  EXPECT_EQ(first_difference, dds.size())
      << "the DDS sample and the bag differ at byte " << first_difference << " of " << dds.size();

  // The JSON's numbers are the struct's (each field's own: they are all distinct).
  const json j = net::detail::SessionStatusJson(status);
  struct Check {
    const json& j;
    void operator()(const char* n, const hri::StatusHeader& h) const {
      EXPECT_EQ(j[n]["stamp"]["sec"].get<std::int64_t>(), h.stamp_ns / 1000000000);
      EXPECT_EQ(j[n]["stamp"]["nanosec"].get<std::int64_t>(), h.stamp_ns % 1000000000);
    }
    void operator()(const char* n, const std::string& v) const { EXPECT_EQ(j[n], v) << n; }
    void operator()(const char* n, double v) const { EXPECT_EQ(j[n].get<double>(), v) << n; }
    void operator()(const char* n, std::uint32_t v) const { EXPECT_EQ(j[n], v) << n; }
    void operator()(const char* n, std::uint64_t v) const { EXPECT_EQ(j[n], v) << n; }
    void operator()(const char* n, bool v) const { EXPECT_EQ(j[n], v) << n; }
    void operator()(const char* n, const hri::StatusPose& p) const {
      const json& pos = j[n]["position"];
      const json& q = j[n]["orientation"];
      EXPECT_EQ(pos["x"], p.position.x()) << n;
      EXPECT_EQ(pos["y"], p.position.y()) << n;
      EXPECT_EQ(pos["z"], p.position.z()) << n;
      EXPECT_EQ(q["x"], p.orientation.x()) << n;
      EXPECT_EQ(q["y"], p.orientation.y()) << n;
      EXPECT_EQ(q["z"], p.orientation.z()) << n;
      EXPECT_EQ(q["w"], p.orientation.w()) << n;
    }
    void operator()(const char* n, const std::array<double, 7>& v) const {
      for (std::size_t i = 0; i < 7; ++i) EXPECT_EQ(j[n][i], v[i]) << n;
    }
    void operator()(const char* n, const std::vector<hri::StatusPushAck>& acks) const {
      ASSERT_EQ(j[n].size(), acks.size());
      for (std::size_t i = 0; i < acks.size(); ++i) {
        EXPECT_EQ(j[n][i]["client_id"], acks[i].client_id);
        EXPECT_EQ(j[n][i]["seq"], acks[i].seq);
        EXPECT_EQ(j[n][i]["verdict"], acks[i].verdict);
        EXPECT_EQ(j[n][i]["applied"], acks[i].applied);
        EXPECT_EQ(j[n][i]["applied_sim_time"], acks[i].applied_sim_time);
      }
    }
  };
  hri::VisitSessionStatus(status, Check{j});
}

// A snapshot's status: what MakeSessionStatus takes from where (a push, a reflex, a teleoperation
// target; the owner and the recording from the live session; the bridge's fields empty).
TEST(StatusFields, AStatusIsBuiltFromTheSnapshotOwnerAndRecording) {
  hri::Snapshot snap;
  snap.scenario = "case1";
  snap.mode = hri::SessionMode::kReflex;
  snap.sim_time = 3.5;
  snap.tool_pose.translation() = Eigen::Vector3d(0.5, -0.1, 0.2);
  snap.desired_position = Eigen::Vector3d(0.5, -0.1, 0.21);
  snap.desired_orientation = Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0);
  snap.position_error = 0.01;
  snap.gamma << 1, 2, 3, 4, 5, 6, 7;
  snap.pushes.resize(2);
  snap.push_counters.accepted = 5;
  snap.push_counters.rejected[static_cast<int>(hri::PushVerdict::kRateLimited)] = 3;
  snap.push_counters.rejected[static_cast<int>(hri::PushVerdict::kNonFinite)] = 1;
  snap.reflex = control::Reflex{"joint_velocity", 2, 1.9, 1.7, 100, 3.25};
  snap.teleop.live = true;
  snap.teleop.clipped = 2;
  snap.teleop.message = "moved into the workspace";
  snap.controller = "cartesian_impedance";
  hri::TeleopOwnership owner;
  owner.owner = "dds/abc";
  owner.counters.busy = 4;
  owner.counters.dropped = 6;
  hri::SessionStatus s = hri::MakeSessionStatus(snap, owner, "recording /tmp/x", 42);
  EXPECT_EQ(s.header.stamp_ns, 42);
  EXPECT_EQ(s.scenario, "case1");
  EXPECT_EQ(s.mode, "reflex");
  EXPECT_EQ(s.active_pushes, 2u);
  EXPECT_EQ(s.pushes_rejected, 4u);
  EXPECT_EQ(s.rejected_rate_limited, 3u);
  EXPECT_EQ(s.rejected_non_finite, 1u);
  EXPECT_EQ(s.reflex, "joint_velocity");
  EXPECT_EQ(s.reflex_joint, 3u);  // 1-based
  EXPECT_EQ(s.reflex_time, 3.25);
  EXPECT_EQ(s.gamma[6], 7.0);
  EXPECT_EQ(s.teleop_owner, "dds/abc");
  EXPECT_EQ(s.teleop_busy, 4u);
  EXPECT_EQ(s.teleop_dropped, 6u);
  EXPECT_EQ(s.teleop_message, "moved into the workspace");
  EXPECT_FALSE(s.teleop_has_target);  // no target: position 0, the desired orientation
  EXPECT_EQ(s.teleop_target.position, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.teleop_target.orientation.coeffs(), snap.desired_orientation.coeffs());
  EXPECT_EQ(s.recording, "recording /tmp/x");
  EXPECT_EQ(s.controller, "cartesian_impedance");
  EXPECT_EQ(s.samples_received, 0u);
  EXPECT_TRUE(s.recent_acks.empty());
  snap.teleop.target = Eigen::Vector3d(0.4, 0.0, 0.3);
  snap.teleop.target_orientation = Eigen::Quaterniond(0.0, 0.0, 1.0, 0.0);
  s = hri::MakeSessionStatus(snap, owner, "off", 0);
  EXPECT_TRUE(s.teleop_has_target);
  EXPECT_EQ(s.teleop_target.position, Eigen::Vector3d(0.4, 0.0, 0.3));
  EXPECT_EQ(s.teleop_target.orientation.coeffs(), snap.teleop.target_orientation->coeffs());
}

// Every topic's DDS name is "rt" and its ROS 2 name (also checked at compile time), and the bag
// stores a definition for the type of each topic it records.
TEST(StatusFields, OneTableOfTopics) {
  for (const hri::topics::Topic& t : hri::topics::kAll) {
    EXPECT_EQ(std::string(t.dds), "rt" + std::string(t.ros)) << t.ros;
  }
  for (const hri::topics::Topic& t :
       {hri::topics::kJointStates, hri::topics::kStatus, hri::topics::kToolWrench,
        hri::topics::kSession, hri::topics::kInputs}) {
    EXPECT_FALSE(hri::cdr::Definition(t.type).empty()) << t.ros << ": " << t.type;
  }
  EXPECT_STREQ(hri::topics::kStatus.dds, "rt/hrisim/status");
  EXPECT_STREQ(hri::topics::kStatus.ros, "/hrisim/status");
}

}  // namespace
}  // namespace hrisim
