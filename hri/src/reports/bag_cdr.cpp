// CDR (CDR_LE, XCDR1 alignment) encoders and decoders of the recorded message types, and their
// definitions in the ROS 2 .msg format for the bag's message_definitions table.
#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/simulation/session_status.h"
#include "hrisim/hri/simulation/teleop_input.h"
#include "hrisim/hri/simulation/topics.h"
#include "hrisim_msg_text.h"

namespace hrisim::hri::cdr {
namespace {

// A CDR_LE buffer: the 4-byte encapsulation header, then the data, aligned relative to its start.
class Buffer {
 public:
  Buffer() : bytes_{0x00, 0x01, 0x00, 0x00} {}
  void Align(std::size_t n) {
    while ((bytes_.size() - 4) % n != 0) bytes_.push_back(0);
  }
  template <typename T>
  void Put(T value) {
    Align(sizeof(T));
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));  // little endian (x86-64, aarch64)
    bytes_.insert(bytes_.end(), raw, raw + sizeof(T));
  }
  void PutBool(bool b) { Put<std::uint8_t>(b ? 1 : 0); }
  void PutString(const std::string& s) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  void PutStamp(std::int64_t ns) {
    Put<std::int32_t>(static_cast<std::int32_t>(ns / 1000000000));
    Put<std::uint32_t>(static_cast<std::uint32_t>(ns % 1000000000));
  }
  void PutDoubles(const control::Vector7& v) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(v.size()));
    for (int i = 0; i < v.size(); ++i) Put<double>(v[i]);
  }
  void PutPose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    for (int i = 0; i < 3; ++i) Put<double>(p[i]);
    for (double c : {q.x(), q.y(), q.z(), q.w()}) Put<double>(c);
  }
  std::vector<std::uint8_t> Take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Reads what Buffer wrote; every read is checked against the end (BagError naming `what`).
class Reader {
 public:
  Reader(const std::vector<std::uint8_t>& bytes, const std::string& what)
      : bytes_(bytes), what_(what) {
    if (bytes_.size() < 4 || bytes_[0] != 0x00 || bytes_[1] != 0x01) {
      throw BagError(what_ + ": not a little-endian CDR message");
    }
    at_ = 4;
  }
  template <typename T>
  T Get() {
    while ((at_ - 4) % sizeof(T) != 0) ++at_;
    Need(sizeof(T));
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  bool GetBool() { return Get<std::uint8_t>() != 0; }
  std::string GetString() {
    const std::uint32_t n = Get<std::uint32_t>();
    if (n == 0) throw BagError(what_ + ": a string without its terminating zero");
    Need(n);
    if (bytes_[at_ + n - 1] != 0) throw BagError(what_ + ": a string without its terminating zero");
    std::string s(reinterpret_cast<const char*>(bytes_.data() + at_), n - 1);
    at_ += n;
    return s;
  }

 private:
  void Need(std::size_t n) const {
    if (at_ + n > bytes_.size()) throw BagError(what_ + ": the message is cut short");
  }
  const std::vector<std::uint8_t>& bytes_;
  std::string what_;
  std::size_t at_ = 0;
};

constexpr double kMaxTwistHold = 5.0;  // s, as a scenario's twist `hold`

// The 3-vector at v, its norm as a scenario's bounded vectors take it.
double Norm3(const double* v) { return Eigen::Map<const Eigen::Vector3d>(v).norm(); }

bool Finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

std::string Text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// The bounds of live inputs (README, Limits; a scenario's `inputs` take the same): a recording
// whose inputs lie beyond them was not made by a live session, and a replay or the scenario it
// becomes would apply what no session admits. Throws BagError naming the field.
void CheckInputBounds(const SessionInput& in, const std::string& what) {
  const PushLimits push_limits;
  const TeleopLimits teleop;
  auto fail = [&what](const char* field, const std::string& why) {
    throw BagError(what + ": " + field + ": " + why);
  };
  auto bounded = [&fail](const char* field, const double* v, double limit, const char* unit) {
    if (!Finite(v, 3)) fail(field, "values must be finite");
    if (Norm3(v) > limit) {
      fail(field, "norm " + Text(Norm3(v)) + " " + unit + " is above " + Text(limit) + " " + unit);
    }
  };
  const double* v = in.values.data();
  switch (in.kind) {
    case SessionInput::Kind::kPush: {
      const AdmittedPush& p = in.push;
      bounded("push_point", p.point.data(), push_limits.max_point_distance, "m");
      bounded("push_force", p.force.data(), push_limits.max_force, "N");
      bounded("push_torque", p.torque.data(), push_limits.max_torque, "N m");
      if (!std::isfinite(p.start)) fail("push_start", "must be finite");
      if (!(p.duration > 0.0) || p.duration > push_limits.max_duration) {
        fail("push_duration",
             Text(p.duration) + " s is outside (0, " + Text(push_limits.max_duration) + "] s");
      }
      break;
    }
    case SessionInput::Kind::kTarget: {
      bounded("values", v, teleop.max_target_distance, "m");
      if (!Finite(v + 3, 4)) fail("values", "the orientation must be finite");
      const bool keep = v[3] == 0.0 && v[4] == 0.0 && v[5] == 0.0 && v[6] == 0.0;
      const double norm = Eigen::Map<const Eigen::Vector4d>(v + 3).norm();
      if (!keep && !(std::abs(norm - 1.0) <= teleop.max_quaternion_error)) {
        fail("values",
             "the orientation (w, x, y, z) must be all zero (keep it) or of norm within " +
                 Text(teleop.max_quaternion_error) + " of 1; its norm is " + Text(norm));
      }
      break;
    }
    case SessionInput::Kind::kTwist:
      bounded("values", v, teleop.max_linear_speed, "m/s");
      bounded("values", v + 3, teleop.max_angular_speed, "rad/s");
      if (!(in.hold > 0.0) || in.hold > kMaxTwistHold) {
        fail("hold", Text(in.hold) + " s is outside (0, " + Text(kMaxTwistHold) + "] s");
      }
      break;
    default:
      break;
  }
}

}  // namespace

std::vector<std::uint8_t> JointState(std::int64_t stamp_ns, const control::Vector7& position,
                                     const control::Vector7& velocity,
                                     const control::Vector7& effort) {
  Buffer b;
  b.PutStamp(stamp_ns);
  b.PutString("");
  b.Put<std::uint32_t>(7);
  for (int i = 1; i <= 7; ++i) b.PutString("joint_" + std::to_string(i));
  b.PutDoubles(position);
  b.PutDoubles(velocity);
  b.PutDoubles(effort);
  return b.Take();
}

std::vector<std::uint8_t> String(const std::string& text) {
  Buffer b;
  b.PutString(text);
  return b.Take();
}

std::vector<std::uint8_t> WrenchStamped(std::int64_t stamp_ns, const std::string& frame_id,
                                        const Eigen::Vector3d& force,
                                        const Eigen::Vector3d& torque) {
  Buffer b;
  b.PutStamp(stamp_ns);
  b.PutString(frame_id);
  for (const Eigen::Vector3d* v : {&force, &torque}) {
    for (int i = 0; i < 3; ++i) b.Put<double>((*v)[i]);
  }
  return b.Take();
}

std::vector<std::uint8_t> Input(const JournalEntry& entry, const std::string& scenario_text) {
  const SessionInput& in = entry.input;
  Buffer b;
  b.Put<std::uint64_t>(entry.segment);
  b.Put<std::int64_t>(entry.tick);
  b.PutString(SessionInputKindName(in.kind));
  const AdmittedPush& p = in.push;
  b.Put<std::uint64_t>(p.id);
  b.Put<std::uint64_t>(p.client);
  b.Put<std::int32_t>(p.link_index);
  for (const std::array<double, 3>* v : {&p.point, &p.force, &p.torque}) {
    for (double c : *v) b.Put<double>(c);
  }
  b.Put<double>(p.start);
  b.Put<double>(p.duration);
  b.PutString(PushProfileName(p.profile));
  b.PutBool(p.force_clamped);
  b.PutBool(p.torque_clamped);
  b.Put<std::uint64_t>(in.client);
  for (double v : in.values) b.Put<double>(v);
  b.PutBool(in.tool_frame);
  b.Put<std::uint64_t>(in.teleop_id);
  b.Put<double>(in.hold);
  b.PutBool(in.restart);
  b.PutString(scenario_text);
  b.PutString(in.kind == SessionInput::Kind::kSwap || in.kind == SessionInput::Kind::kEnd
                  ? TrajectoryHash::Hex(entry.hash)
                  : "");
  return b.Take();
}

RecordedInput DecodeInput(const std::vector<std::uint8_t>& data, const std::string& what) {
  Reader r(data, what);
  RecordedInput out;
  JournalEntry& e = out.entry;
  SessionInput& in = e.input;
  e.segment = r.Get<std::uint64_t>();
  e.tick = static_cast<long>(r.Get<std::int64_t>());
  const std::string kind = r.GetString();
  if (!SessionInputKindFromName(kind, in.kind)) {
    throw BagError(what + ": kind '" + kind + "' is not an input kind of this hrisim");
  }
  AdmittedPush& p = in.push;
  p.id = r.Get<std::uint64_t>();
  p.client = r.Get<std::uint64_t>();
  p.link_index = r.Get<std::int32_t>();
  for (std::array<double, 3>* v : {&p.point, &p.force, &p.torque}) {
    for (double& c : *v) c = r.Get<double>();
  }
  p.start = r.Get<double>();
  p.duration = r.Get<double>();
  const std::string profile = r.GetString();
  bool known = false;
  for (PushProfile candidate :
       {PushProfile::kStep, PushProfile::kRamp, PushProfile::kHalfSine, PushProfile::kFade}) {
    if (profile == PushProfileName(candidate)) {
      p.profile = candidate;
      known = true;
    }
  }
  if (!known) throw BagError(what + ": push profile '" + profile + "' unknown");
  p.force_clamped = r.GetBool();
  p.torque_clamped = r.GetBool();
  in.client = r.Get<std::uint64_t>();
  for (double& v : in.values) v = r.Get<double>();
  in.tool_frame = r.GetBool();
  in.teleop_id = r.Get<std::uint64_t>();
  in.hold = r.Get<double>();
  in.restart = r.GetBool();
  out.scenario_text = r.GetString();
  const std::string hash = r.GetString();
  if (!hash.empty()) {
    char* end = nullptr;
    e.hash = std::strtoull(hash.c_str(), &end, 16);
    if (hash.size() != 16 || end == nullptr || *end != '\0') {
      throw BagError(what + ": trajectory_hash '" + hash + "' is not 16 hex digits");
    }
  }
  if (e.tick < 0) throw BagError(what + ": tick " + std::to_string(e.tick) + " is negative");
  if (p.link_index < 0 || p.link_index > 6) {
    throw BagError(what + ": push link_index " + std::to_string(p.link_index) + " is not in 0..6");
  }
  CheckInputBounds(in, what);
  return out;
}

std::string DecodeString(const std::vector<std::uint8_t>& data, const std::string& what) {
  Reader r(data, what);
  return r.GetString();
}

std::vector<std::uint8_t> Status(const SessionStatus& status) {
  Buffer b;
  // Every field of the one status struct, in the message's order (VisitSessionStatus).
  struct Put {
    Buffer& b;
    void operator()(const char*, const StatusHeader& h) const {
      b.PutStamp(h.stamp_ns);
      b.PutString(h.frame_id);
    }
    void operator()(const char*, const std::string& v) const { b.PutString(v); }
    void operator()(const char*, double v) const { b.Put<double>(v); }
    void operator()(const char*, std::uint32_t v) const { b.Put<std::uint32_t>(v); }
    void operator()(const char*, std::uint64_t v) const { b.Put<std::uint64_t>(v); }
    void operator()(const char*, bool v) const { b.PutBool(v); }
    void operator()(const char*, const StatusPose& p) const {
      b.PutPose(p.position, p.orientation);
    }
    void operator()(const char*, const std::array<double, 7>& v) const {
      for (double x : v) b.Put<double>(x);  // a fixed array: no length
    }
    void operator()(const char*, const std::vector<StatusPushAck>& acks) const {
      b.Put<std::uint32_t>(static_cast<std::uint32_t>(acks.size()));
      for (const StatusPushAck& a : acks) {
        b.PutString(a.client_id);
        b.Put<std::uint32_t>(a.seq);
        b.PutString(a.verdict);
        b.PutBool(a.applied);
        b.PutStamp(a.applied_stamp_ns);
        b.Put<double>(a.applied_sim_time);
      }
    }
  };
  VisitSessionStatus(status, Put{b});
  return b.Take();
}

const std::string& Definition(const std::string& type) {
  static const std::string kSeparator =
      "\n================================================================================\nMSG: ";
  static const std::string kTime = "int32 sec\nuint32 nanosec";
  static const std::string kHeader = "builtin_interfaces/Time stamp\nstring frame_id";
  static const std::string kPose = "Point position\nQuaternion orientation";
  static const std::string kPoint = "float64 x\nfloat64 y\nfloat64 z";
  static const std::string kQuaternion = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1";
  static const std::string kVector3 = "float64 x\nfloat64 y\nfloat64 z";
  static const std::map<std::string, std::string> kDefinitions = {
      {topics::kSession.type, "string data"},
      {topics::kJointStates.type,
       "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
       "float64[] effort" +
           kSeparator + "std_msgs/Header\n" + kHeader + kSeparator + "builtin_interfaces/Time\n" +
           kTime},
      {topics::kToolWrench.type, "std_msgs/Header header\nWrench wrench" + kSeparator +
                                     "std_msgs/Header\n" + kHeader + kSeparator +
                                     "builtin_interfaces/Time\n" + kTime + kSeparator +
                                     "geometry_msgs/Wrench\nVector3 force\nVector3 torque" +
                                     kSeparator + "geometry_msgs/Vector3\n" + kVector3},
      // hrisim's own types: the .msg text of ros2/hrisim_msgs (hrisim_msg_text.h), then the
      // dependencies.
      {topics::kInputs.type, msg_text::kSessionInput},
      {topics::kStatus.type, std::string(msg_text::kStatus) + kSeparator + "std_msgs/Header\n" +
                                 kHeader + kSeparator + "builtin_interfaces/Time\n" + kTime +
                                 kSeparator + "geometry_msgs/Pose\n" + kPose + kSeparator +
                                 "geometry_msgs/Point\n" + kPoint + kSeparator +
                                 "geometry_msgs/Quaternion\n" + kQuaternion + kSeparator +
                                 "hrisim_msgs/PushAck\n" + msg_text::kPushAck},
  };
  static const std::string kNone;
  const auto found = kDefinitions.find(type);
  return found == kDefinitions.end() ? kNone : found->second;
}

}  // namespace hrisim::hri::cdr
