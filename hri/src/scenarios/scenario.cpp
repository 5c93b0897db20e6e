// The scenario loader: YAML (yaml-cpp) to hrisim::hri::Scenario, validated against the scenario
// file's keys and ranges (README, "Scenario files"). Every error is a ScenarioError whose message
// starts with the key path.
#include "hrisim/hri/scenarios/scenario.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>
#include <utility>

#include "hrisim/control/controller.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/spelling.h"
#include "hrisim/hri/simulation/push.h"
#include "hrisim/hri/simulation/teleop_input.h"

namespace hrisim::hri {
namespace {

namespace fs = std::filesystem;
using control::ModelError;
using control::RobotModel;

constexpr double kInf = std::numeric_limits<double>::infinity();
// The key path used for errors about the document itself.
constexpr const char* kTopLevel = "(top level)";

// Control characters (a NUL in a key would cut what() short) are written as \xNN.
std::string Printable(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out.push_back(c);
    } else {
      const char* hex = "0123456789abcdef";
      out += {'\\', 'x', hex[u >> 4], hex[u & 15]};
    }
  }
  return out;
}

[[noreturn]] void Fail(const std::string& path, const std::string& reason) {
  throw ScenarioError(Printable((path.empty() ? std::string(kTopLevel) : path) + ": " + reason));
}

// The shortest %g text (6 significant digits at least) that reads back as `v`.
std::string Fmt(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// A limit as people read it (6 significant digits): joint limits of 2.0943951 print as 2.0944.
std::string FmtLimit(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Quote(const std::string& s) {
  constexpr std::size_t kMax = 40;
  return "'" + (s.size() > kMax ? s.substr(0, kMax) + "..." : s) + "'";
}

// What a node is, for "expected X, got Y" messages.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return (node.Tag() == "!" ? "the quoted string " : "") + Quote(node.Scalar());
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string Join(const std::vector<std::string>& items, const std::string& separator = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

std::string Child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// The keys of one mapping, checked against the allowed ones (unknown and duplicate keys are
// errors).
class Fields {
 public:
  // A null node (`key:` with nothing after it) reads as an empty mapping.
  Fields(const YAML::Node& node, std::string path, std::vector<std::string> allowed)
      : path_(std::move(path)), allowed_(std::move(allowed)) {
    if (!node.IsDefined() || node.IsNull()) return;
    if (!node.IsMap()) Fail(path_, "expected a mapping of keys, got " + Describe(node));
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) {
        Fail(path_, "keys must be plain strings, got " + Describe(entry.first));
      }
      const std::string key = entry.first.Scalar();
      if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end()) {
        Fail(Child(path_, key),
             "unknown key" + DidYouMean(key, allowed_) + "; expected one of " + Join(allowed_));
      }
      for (const auto& seen : entries_) {
        if (seen.first == key) Fail(Child(path_, key), "duplicate key");
      }
      entries_.emplace_back(key, entry.second);
    }
  }

  bool Has(const std::string& key) const { return Find(key) != nullptr; }
  std::string PathOf(const std::string& key) const { return Child(path_, key); }
  const std::string& path() const { return path_; }

  // The value of `key` (an undefined node when absent).
  YAML::Node Get(const std::string& key) const {
    const YAML::Node* node = Find(key);
    return node ? *node : YAML::Node(YAML::NodeType::Undefined);
  }
  YAML::Node Require(const std::string& key) const {
    const YAML::Node* node = Find(key);
    if (!node) Fail(PathOf(key), "missing required key");
    return *node;
  }

 private:
  const YAML::Node* Find(const std::string& key) const {
    for (const auto& entry : entries_) {
      if (entry.first == key) return &entry.second;
    }
    return nullptr;
  }

  std::string path_;
  std::vector<std::string> allowed_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;
};

// ---- scalars ----------------------------------------------------------------------------------

double Number(const YAML::Node& node, const std::string& path) {
  // Quoted scalars carry the tag "!": "5" is a string, not a number.
  if (!node.IsScalar() || node.Tag() == "!") Fail(path, "expected a number, got " + Describe(node));
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value)) {
    Fail(path, "expected a number, got " + Describe(node));
  }
  if (!std::isfinite(value)) Fail(path, Quote(node.Scalar()) + " is not a finite number");
  return value;
}

std::string WithUnit(double v, const std::string& unit) {
  return unit.empty() ? Fmt(v) : Fmt(v) + " " + unit;
}

// `value` must lie in the interval; the message reads "5000 is outside (0, 3600] s".
double InRange(double value, const std::string& path, double lo, bool lo_open, double hi,
               bool hi_open, const std::string& unit = "") {
  const bool above_lo = lo_open ? value > lo : value >= lo;
  const bool below_hi = hi_open ? value < hi : value <= hi;
  if (above_lo && below_hi) return value;
  if (std::isinf(hi)) {
    Fail(path, WithUnit(value, unit) + " must be " + (lo_open ? "> " : ">= ") + Fmt(lo) +
                   (unit.empty() ? "" : " " + unit));
  }
  Fail(path, Fmt(value) + " is outside " + (lo_open ? "(" : "[") + Fmt(lo) + ", " + Fmt(hi) +
                 (hi_open ? ")" : "]") + (unit.empty() ? "" : " " + unit));
}

double Positive(const YAML::Node& node, const std::string& path, const std::string& unit = "") {
  return InRange(Number(node, path), path, 0.0, true, kInf, false, unit);
}

double NonNegative(const YAML::Node& node, const std::string& path, const std::string& unit = "") {
  return InRange(Number(node, path), path, 0.0, false, kInf, false, unit);
}

int Integer(const YAML::Node& node, const std::string& path, int lo, int hi) {
  if (!node.IsScalar() || node.Tag() == "!") {
    Fail(path, "expected an integer, got " + Describe(node));
  }
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value) ||
      value != std::floor(value)) {
    Fail(path, "expected an integer, got " + Describe(node));
  }
  if (value < lo || value > hi) {
    Fail(path, Fmt(value) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<int>(value);
}

bool Bool(const YAML::Node& node, const std::string& path) {
  bool value = false;
  if (!node.IsScalar() || node.Tag() == "!" || !YAML::convert<bool>::decode(node, value)) {
    Fail(path, "expected true or false, got " + Describe(node));
  }
  return value;
}

std::string String(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) Fail(path, "expected a string, got " + Describe(node));
  return node.Scalar();
}

// One of `names` (returns its index).
std::size_t Enum(const YAML::Node& node, const std::string& path,
                 const std::vector<std::string>& names) {
  if (!node.IsScalar()) Fail(path, "expected one of " + Join(names) + ", got " + Describe(node));
  const std::string s = node.Scalar();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == s) return i;
  }
  Fail(path, Quote(s) + " is not one of " + Join(names));
}

// ---- lists of numbers -------------------------------------------------------------------------

std::vector<double> Numbers(const YAML::Node& node, const std::string& path, std::size_t n) {
  const std::string expected = "expected " + std::to_string(n) + " numbers";
  if (!node.IsSequence()) Fail(path, expected + ", got " + Describe(node));
  if (node.size() != n) Fail(path, expected + ", got " + std::to_string(node.size()));
  std::vector<double> values(n);
  for (std::size_t i = 0; i < n; ++i) values[i] = Number(node[i], Index(path, i));
  return values;
}

Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& path) {
  const std::vector<double> v = Numbers(node, path, 3);
  return {v[0], v[1], v[2]};
}

// A 3-vector whose norm is at most `max_norm`.
Eigen::Vector3d BoundedVector3(const YAML::Node& node, const std::string& path, double max_norm,
                               const std::string& unit) {
  const Eigen::Vector3d v = Vector3(node, path);
  if (v.norm() > max_norm) {
    Fail(path, "norm " + Fmt(v.norm()) + " " + unit + " is above " + Fmt(max_norm) + " " + unit);
  }
  return v;
}

// ---- sections ---------------------------------------------------------------------------------

void CheckStartsInTime(double start, const std::string& path, double duration) {
  if (start > duration) {
    Fail(path,
         Fmt(start) + " s is after the end of the scenario (duration " + Fmt(duration) + " s)");
  }
}

RobotModel ParseRobot(const YAML::Node& node, RobotSpec& robot) {
  const Fields f(node, "robot",
                 {"urdf", "initial_q", "joint_friction", "friction_scale", "drive_inertia_scale",
                  "model_mass_error"});
  const std::string urdf_path = f.PathOf("urdf");
  const std::string urdf =
      f.Has("urdf") ? String(f.Get("urdf"), urdf_path) : std::string("lwr4/lwr4.urdf");
  if (urdf.empty()) Fail(urdf_path, "expected a path, got an empty string");
  robot.urdf = ResolveAssetPath(urdf);
  std::error_code ec;
  if (!fs::is_regular_file(robot.urdf, ec)) {
    Fail(urdf_path, Quote(urdf) + " not found (looked for " + robot.urdf + ")");
  }
  std::optional<RobotModel> model;
  try {
    model.emplace(RobotModel::FromUrdfFile(robot.urdf));
  } catch (const ModelError& e) {
    Fail(urdf_path, e.what());
  }

  const std::string q_path = f.PathOf("initial_q");
  const std::vector<double> q = Numbers(f.Require("initial_q"), q_path, control::kDof);
  const control::Vector7 lower = model->lower_limits();
  const control::Vector7 upper = model->upper_limits();
  for (int i = 0; i < control::kDof; ++i) {
    if (q[i] < lower[i] || q[i] > upper[i]) {
      Fail(Index(q_path, i), Fmt(q[i]) + " rad is outside " + model->joints()[i].name +
                                 "'s limits [" + FmtLimit(lower[i]) + ", " + FmtLimit(upper[i]) +
                                 "]");
    }
    robot.initial_q[i] = q[i];
  }
  if (f.Has("joint_friction")) {
    robot.joint_friction = Bool(f.Get("joint_friction"), f.PathOf("joint_friction"));
  }
  if (f.Has("friction_scale")) {
    const std::string p = f.PathOf("friction_scale");
    robot.friction_scale = InRange(Number(f.Get("friction_scale"), p), p, 0.0, false, 1.0, false);
  }
  if (f.Has("drive_inertia_scale")) {
    const std::string p = f.PathOf("drive_inertia_scale");
    robot.drive_inertia_scale =
        InRange(Number(f.Get("drive_inertia_scale"), p), p, 0.0, false, 10.0, false);
    model.emplace(model->WithDriveInertiaScale(robot.drive_inertia_scale));
  }
  if (f.Has("model_mass_error")) {
    const std::string p = f.PathOf("model_mass_error");
    robot.model_mass_error =
        InRange(Number(f.Get("model_mass_error"), p), p, -0.5, true, 0.5, true);
  }
  return std::move(*model);
}

void ParseTask(const YAML::Node& node, control::TaskSelection& task) {
  const Fields f(node, "task", {"axes"});
  if (!f.Has("axes")) return;
  const std::string path = f.PathOf("axes");
  const YAML::Node axes = f.Get("axes");
  if (!axes.IsSequence()) Fail(path, "expected a list of axes, got " + Describe(axes));
  if (axes.size() == 0) Fail(path, "expected at least one axis of x, y, z, rx, ry, rz");
  const std::vector<std::string> names = {"x", "y", "z", "rx", "ry", "rz"};
  bool seen[6] = {false, false, false, false, false, false};
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const std::size_t k = Enum(axes[i], Index(path, i), names);
    if (seen[k]) Fail(Index(path, i), Quote(names[k]) + " is listed twice");
    seen[k] = true;
  }
  if ((seen[3] || seen[4] || seen[5]) && !(seen[3] && seen[4] && seen[5])) {
    Fail(path, "rx, ry and rz must be given all together or not at all");
  }
  for (int i = 0; i < 3; ++i) task.position[i] = seen[i];
  task.orientation = seen[3];
}

void ParseController(const YAML::Node& node, const control::TaskSelection& task,
                     ControllerSettings& settings) {
  control::ControllerGains& gains = settings.gains;
  const Fields f(node, "controller",
                 {"Kp", "Ko", "Dv", "KI", "Kgamma", "Kq", "Dq", "Dlambda", "null_space_guard"});
  if (f.Has("Kp")) {
    const std::string p = f.PathOf("Kp");
    const YAML::Node kp = f.Get("Kp");
    if (kp.IsSequence()) {
      if (kp.size() != 3) {
        Fail(p, "expected a number or 3 numbers (x, y, z), got " + std::to_string(kp.size()));
      }
      for (std::size_t i = 0; i < 3; ++i) gains.kp[i] = Positive(kp[i], Index(p, i));
    } else if (kp.IsScalar()) {
      gains.kp.setConstant(Positive(kp, p));
    } else {
      Fail(p, "expected a number or 3 numbers (x, y, z), got " + Describe(kp));
    }
  }
  if (f.Has("Ko")) gains.ko = Positive(f.Get("Ko"), f.PathOf("Ko"));
  if (f.Has("Dv")) {
    const std::string p = f.PathOf("Dv");
    const YAML::Node dv = f.Get("Dv");
    const std::size_t rows = static_cast<std::size_t>(task.rows());
    const std::string expected =
        "expected a number or " + std::to_string(rows) + " numbers (one per task axis)";
    gains.dv.resize(static_cast<Eigen::Index>(rows));
    if (dv.IsSequence()) {
      if (dv.size() != rows) Fail(p, expected + ", got " + std::to_string(dv.size()));
      for (std::size_t i = 0; i < rows; ++i) {
        gains.dv[static_cast<Eigen::Index>(i)] = Positive(dv[i], Index(p, i));
      }
    } else if (dv.IsScalar()) {
      gains.dv.setConstant(Positive(dv, p));
    } else {
      Fail(p, expected + ", got " + Describe(dv));
    }
  }
  if (f.Has("KI")) gains.ki = Positive(f.Get("KI"), f.PathOf("KI"));
  if (f.Has("Kgamma")) {
    gains.kgamma = Positive(f.Get("Kgamma"), f.PathOf("Kgamma"));
    settings.choose_kgamma = false;
  }
  if (f.Has("Kq")) gains.kq = NonNegative(f.Get("Kq"), f.PathOf("Kq"));
  if (f.Has("Dq")) gains.dq = NonNegative(f.Get("Dq"), f.PathOf("Dq"));
  if (f.Has("Dlambda")) gains.dlambda = Positive(f.Get("Dlambda"), f.PathOf("Dlambda"));
  if (f.Has("null_space_guard")) {
    settings.null_space_guard = Bool(f.Get("null_space_guard"), f.PathOf("null_space_guard"));
  }
}

// start, acceleration and duration, shared by both motion kinds.
template <typename Motion>
void ParseTiming(const Fields& f, double scenario_duration, const std::string& unit,
                 Motion& motion) {
  if (f.Has("start")) {
    const std::string p = f.PathOf("start");
    motion.start = NonNegative(f.Get("start"), p, "s");
    CheckStartsInTime(motion.start, p, scenario_duration);
  }
  if (f.Has("acceleration")) {
    motion.acceleration = Positive(f.Get("acceleration"), f.PathOf("acceleration"), unit);
  }
  if (f.Has("duration")) motion.duration = Positive(f.Get("duration"), f.PathOf("duration"), "s");
}

void ParseTrajectory(const YAML::Node& node, double scenario_duration, Trajectory& trajectory) {
  const Fields f(node, "trajectory", {"position", "orientation"});
  if (f.Has("position")) {
    const Fields p(f.Get("position"), f.PathOf("position"),
                   {"to", "delta", "start", "acceleration", "duration"});
    PositionMotion motion;
    if (p.Has("to") && p.Has("delta")) Fail(p.path(), "give either 'to' or 'delta', not both");
    if (p.Has("to")) {
      motion.to = Vector3(p.Get("to"), p.PathOf("to"));
    } else if (p.Has("delta")) {
      motion.delta = Vector3(p.Get("delta"), p.PathOf("delta"));
    } else {
      Fail(p.path(), "give either 'to' (a target, m) or 'delta' (a displacement, m)");
    }
    ParseTiming(p, scenario_duration, "m/s^2", motion);
    trajectory.position = motion;
  }
  if (f.Has("orientation")) {
    const Fields o(f.Get("orientation"), f.PathOf("orientation"),
                   {"to", "start", "acceleration", "duration"});
    OrientationMotion motion;
    const std::string to_path = o.PathOf("to");
    const std::vector<double> q = Numbers(o.Require("to"), to_path, 4);
    Eigen::Quaterniond to(q[0], q[1], q[2], q[3]);
    if (std::abs(to.norm() - 1.0) > 1e-3) {
      Fail(to_path, "norm " + Fmt(to.norm()) +
                        " is not within 1e-3 of 1 (expected a unit quaternion w, x, y, z)");
    }
    to.normalize();
    motion.to = to;
    ParseTiming(o, scenario_duration, "rad/s^2", motion);
    trajectory.orientation = motion;
  }
}

Eigen::Quaterniond UnitQuaternion(const YAML::Node& node, const std::string& path) {
  const std::vector<double> q = Numbers(node, path, 4);
  Eigen::Quaterniond out(q[0], q[1], q[2], q[3]);
  if (std::abs(out.norm() - 1.0) > 1e-3) {
    Fail(path, "norm " + Fmt(out.norm()) +
                   " is not within 1e-3 of 1 (expected a unit quaternion w, x, y, z)");
  }
  return out.normalized();
}

void ParseTeleop(const YAML::Node& node, double scenario_duration, std::optional<Teleop>& out) {
  if (!node.IsDefined()) return;  // `teleop:` alone: teleoperation with the defaults
  const Fields f(node, "teleop", {"limits", "workspace", "commands"});
  Teleop teleop;
  if (f.Has("limits")) {
    const Fields l(f.Get("limits"), f.PathOf("limits"),
                   {"linear_velocity", "linear_acceleration", "linear_jerk", "angular_velocity",
                    "angular_acceleration", "angular_jerk"});
    const auto limit = [&l](const char* key, const char* unit, double& value) {
      if (l.Has(key)) value = Positive(l.Get(key), l.PathOf(key), unit);
    };
    limit("linear_velocity", "m/s", teleop.limits.linear_velocity);
    limit("linear_acceleration", "m/s^2", teleop.limits.linear_acceleration);
    limit("linear_jerk", "m/s^3", teleop.limits.linear_jerk);
    limit("angular_velocity", "rad/s", teleop.limits.angular_velocity);
    limit("angular_acceleration", "rad/s^2", teleop.limits.angular_acceleration);
    limit("angular_jerk", "rad/s^3", teleop.limits.angular_jerk);
  }
  if (f.Has("workspace")) {
    const Fields w(f.Get("workspace"), f.PathOf("workspace"), {"min", "max"});
    const Eigen::Vector3d lo = Vector3(w.Require("min"), w.PathOf("min"));
    const Eigen::Vector3d hi = Vector3(w.Require("max"), w.PathOf("max"));
    if (!(lo.array() < hi.array()).all()) Fail(w.PathOf("max"), "must exceed min on every axis");
    teleop.box = Eigen::AlignedBox3d(lo, hi);
  }
  const YAML::Node list = f.Get("commands");
  if (list.IsDefined() && !list.IsNull()) {
    if (!list.IsSequence()) Fail(f.PathOf("commands"), "expected a list, got " + Describe(list));
    double last = 0.0;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = Index(f.PathOf("commands"), i);
      const Fields c(list[i], path, {"t", "position", "orientation", "twist"});
      TeleopCommand command;
      command.t = NonNegative(c.Require("t"), c.PathOf("t"), "s");
      CheckStartsInTime(command.t, c.PathOf("t"), scenario_duration);
      if (command.t < last) Fail(c.PathOf("t"), "commands must be in time order");
      last = command.t;
      if (c.Has("twist") == c.Has("position")) {
        Fail(path, "give either 'position' (a target, m) or 'twist', not both or neither");
      }
      if (c.Has("twist")) {
        if (c.Has("orientation")) Fail(c.PathOf("orientation"), "a twist has no orientation");
        const Fields tw(c.Get("twist"), c.PathOf("twist"), {"linear", "angular", "frame", "hold"});
        command.twist = true;
        if (tw.Has("linear")) command.linear = Vector3(tw.Get("linear"), tw.PathOf("linear"));
        if (tw.Has("angular")) command.angular = Vector3(tw.Get("angular"), tw.PathOf("angular"));
        if (tw.Has("frame"))
          command.tool_frame = Enum(tw.Get("frame"), tw.PathOf("frame"), {"world", "tool"}) == 1;
        if (tw.Has("hold")) {
          command.hold = InRange(Number(tw.Get("hold"), tw.PathOf("hold")), tw.PathOf("hold"), 0.0,
                                 true, 5.0, false, "s");
        }
      } else {
        command.position = Vector3(c.Get("position"), c.PathOf("position"));
        if (c.Has("orientation")) {
          command.orientation = UnitQuaternion(c.Get("orientation"), c.PathOf("orientation"));
        }
      }
      teleop.commands.push_back(command);
    }
  }
  out = teleop;
}

physics::ObstacleDesc ParseObstacle(const YAML::Node& node, const std::string& path,
                                    std::size_t index) {
  // The shape decides which keys belong; read it first.
  if (!node.IsMap()) Fail(path, "expected a mapping of keys, got " + Describe(node));
  const std::vector<std::string> shapes = {"box", "cylinder", "sphere", "mesh"};
  const std::vector<std::vector<std::string>> shape_keys = {
      {"size"}, {"radius", "length"}, {"radius"}, {"file", "scale"}};
  std::vector<std::string> all = {"name",   "shape",  "position", "size",
                                  "radius", "length", "file",     "scale"};
  const Fields any(node, path, all);
  physics::ObstacleDesc obstacle;
  const std::size_t shape = Enum(any.Require("shape"), any.PathOf("shape"), shapes);
  obstacle.shape = static_cast<physics::ObstacleShape>(shape);
  std::vector<std::string> allowed = {"name", "shape", "position"};
  allowed.insert(allowed.end(), shape_keys[shape].begin(), shape_keys[shape].end());
  for (const std::string& key : all) {
    if (any.Has(key) && std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      Fail(any.PathOf(key),
           "unknown key for a " + shapes[shape] + "; expected one of " + Join(allowed));
    }
  }
  const Fields& f = any;

  if (f.Has("name")) {
    obstacle.name = String(f.Get("name"), f.PathOf("name"));
    if (obstacle.name.empty()) Fail(f.PathOf("name"), "expected a name, got an empty string");
  } else {
    obstacle.name = "obstacle_" + std::to_string(index);
  }
  obstacle.position = Vector3(f.Require("position"), f.PathOf("position"));
  switch (obstacle.shape) {
    case physics::ObstacleShape::kBox: {
      const std::string p = f.PathOf("size");
      const std::vector<double> size = Numbers(f.Require("size"), p, 3);
      for (int i = 0; i < 3; ++i) {
        obstacle.size[i] = InRange(size[i], Index(p, i), 0.0, true, kInf, false, "m");
      }
      break;
    }
    case physics::ObstacleShape::kCylinder:
      obstacle.radius = Positive(f.Require("radius"), f.PathOf("radius"), "m");
      obstacle.length = Positive(f.Require("length"), f.PathOf("length"), "m");
      break;
    case physics::ObstacleShape::kSphere:
      obstacle.radius = Positive(f.Require("radius"), f.PathOf("radius"), "m");
      break;
    case physics::ObstacleShape::kMesh: {
      const std::string p = f.PathOf("file");
      const std::string file = String(f.Require("file"), p);
      if (file.empty()) Fail(p, "expected a path, got an empty string");
      obstacle.mesh_file = ResolveAssetPath(file);
      std::error_code ec;
      if (!fs::is_regular_file(obstacle.mesh_file, ec)) {
        Fail(p, Quote(file) + " not found (looked for " + obstacle.mesh_file + ")");
      }
      if (f.Has("scale")) obstacle.scale = Positive(f.Get("scale"), f.PathOf("scale"));
      break;
    }
  }
  return obstacle;
}

void ParseScene(const YAML::Node& node, Scene& scene) {
  const Fields f(node, "scene", {"table", "obstacles"});
  if (f.Has("table")) scene.table = Bool(f.Get("table"), f.PathOf("table"));
  if (!f.Has("obstacles")) return;
  const std::string path = f.PathOf("obstacles");
  const YAML::Node list = f.Get("obstacles");
  if (list.IsNull()) return;
  if (!list.IsSequence()) Fail(path, "expected a list of obstacles, got " + Describe(list));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = Index(path, i);
    physics::ObstacleDesc obstacle = ParseObstacle(list[i], p, i);
    for (std::size_t j = 0; j < scene.obstacles.size(); ++j) {
      if (scene.obstacles[j].name == obstacle.name) {
        Fail(p + ".name", Quote(obstacle.name) + " is already the name of " + Index(path, j));
      }
    }
    scene.obstacles.push_back(std::move(obstacle));
  }
}

ScriptedPush ParsePush(const YAML::Node& node, const std::string& path, const RobotModel& model,
                       double scenario_duration) {
  const Fields f(node, path, {"start", "duration", "link", "point", "force", "torque", "profile"});
  if (!node.IsMap()) Fail(path, "expected a mapping of keys, got " + Describe(node));
  const PushLimits limits;  // a scripted push obeys the bounds of a live one
  ScriptedPush push;
  if (f.Has("start")) {
    push.start = NonNegative(f.Get("start"), f.PathOf("start"), "s");
    CheckStartsInTime(push.start, f.PathOf("start"), scenario_duration);
  }
  {
    const std::string p = f.PathOf("duration");
    push.duration =
        InRange(Number(f.Require("duration"), p), p, 0.0, true, limits.max_duration, false, "s");
  }
  {
    const std::string p = f.PathOf("link");
    push.link = String(f.Require("link"), p);
    // The links of `hrisim push` and the page: the moving links and `tool` (link_7's frame).
    if (PushableLinkIndex(model, push.link) < 0) {
      bool base = false;
      try {
        base = model.LinkIndex(push.link) < 0;
      } catch (const ModelError&) {
      }
      if (base) Fail(p, Quote(push.link) + " is the fixed base and cannot be pushed");
      std::vector<std::string> links;
      for (const auto& joint : model.joints()) links.push_back(joint.link_name);
      links.push_back("tool");
      Fail(p, "unknown link " + Quote(push.link) + DidYouMean(push.link, links) +
                  "; expected one of " + Join(links));
    }
  }
  if (f.Has("point")) {
    push.point = BoundedVector3(f.Get("point"), f.PathOf("point"), limits.max_point_distance, "m");
  }
  push.force = BoundedVector3(f.Require("force"), f.PathOf("force"), limits.max_force, "N");
  if (f.Has("torque")) {
    push.torque = BoundedVector3(f.Get("torque"), f.PathOf("torque"), limits.max_torque, "N m");
  }
  if (f.Has("profile")) {
    push.profile = static_cast<PushProfile>(
        Enum(f.Get("profile"), f.PathOf("profile"), {"step", "ramp", "half_sine", "fade"}));
  }
  return push;
}

void ParsePushes(const YAML::Node& list, const RobotModel& model, double scenario_duration,
                 std::vector<ScriptedPush>& pushes) {
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) Fail("pushes", "expected a list of pushes, got " + Describe(list));
  for (std::size_t i = 0; i < list.size(); ++i) {
    pushes.push_back(ParsePush(list[i], Index("pushes", i), model, scenario_duration));
  }
}

std::uint64_t Id(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) Fail(path, "expected a whole number >= 0, got " + Describe(node));
  const std::string& text = node.Scalar();
  if (text.empty() || text.size() > 20 ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    Fail(path, "expected a whole number >= 0, got " + Quote(text));
  }
  errno = 0;
  const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
  if (errno == ERANGE) Fail(path, Quote(text) + " is beyond 2^64 - 1");
  return value;
}

// The `inputs` list of a recording turned into a scenario: each entry is `t` and one input.
void ParseInputs(const YAML::Node& list, const RobotModel& model, double scenario_duration,
                 std::vector<ScriptedInput>& inputs) {
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) Fail("inputs", "expected a list of inputs, got " + Describe(list));
  const PushLimits limits;
  const std::vector<std::string> kinds = {"push",   "end_client", "take_control",
                                          "target", "twist",      "teleop_stop"};
  double last = 0.0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = Index("inputs", i);
    std::vector<std::string> allowed = kinds;
    allowed.insert(allowed.begin(), "t");
    const Fields f(list[i], path, allowed);
    if (!list[i].IsMap()) Fail(path, "expected a mapping of keys, got " + Describe(list[i]));
    ScriptedInput scripted;
    scripted.t = NonNegative(f.Require("t"), f.PathOf("t"), "s");
    CheckStartsInTime(scripted.t, f.PathOf("t"), scenario_duration);
    if (scripted.t < last) Fail(f.PathOf("t"), "inputs must be in time order");
    last = scripted.t;
    int given = 0;
    for (const std::string& k : kinds) given += f.Has(k);
    if (given != 1) Fail(path, "give exactly one of " + Join(kinds));
    SessionInput& in = scripted.input;
    if (f.Has("push")) {
      in.kind = SessionInput::Kind::kPush;
      const Fields p(f.Get("push"), f.PathOf("push"),
                     {"id", "client", "link", "point", "force", "torque", "start", "duration",
                      "profile", "force_clamped", "torque_clamped"});
      AdmittedPush& push = in.push;
      push.id = Id(p.Require("id"), p.PathOf("id"));
      if (p.Has("client")) push.client = Id(p.Get("client"), p.PathOf("client"));
      const std::string link = String(p.Require("link"), p.PathOf("link"));
      push.link_index = PushableLinkIndex(model, link);
      if (push.link_index < 0) Fail(p.PathOf("link"), "unknown link " + Quote(link));
      auto vector = [&p](const char* key, double bound, const char* unit,
                         std::array<double, 3>& out) {
        if (!p.Has(key)) return;
        const Eigen::Vector3d v = BoundedVector3(p.Get(key), p.PathOf(key), bound, unit);
        for (int k = 0; k < 3; ++k) out[k] = v[k];
      };
      vector("point", limits.max_point_distance, "m", push.point);
      vector("force", limits.max_force, "N", push.force);
      vector("torque", limits.max_torque, "N m", push.torque);
      push.start = p.Has("start") ? NonNegative(p.Get("start"), p.PathOf("start"), "s") : -1.0;
      push.duration = InRange(Number(p.Require("duration"), p.PathOf("duration")),
                              p.PathOf("duration"), 0.0, true, limits.max_duration, false, "s");
      if (p.Has("profile")) {
        push.profile = static_cast<PushProfile>(
            Enum(p.Get("profile"), p.PathOf("profile"), {"step", "ramp", "half_sine", "fade"}));
      }
      if (p.Has("force_clamped"))
        push.force_clamped = Bool(p.Get("force_clamped"), p.PathOf("force_clamped"));
      if (p.Has("torque_clamped"))
        push.torque_clamped = Bool(p.Get("torque_clamped"), p.PathOf("torque_clamped"));
    } else if (f.Has("end_client")) {
      in.kind = SessionInput::Kind::kEndClient;
      in.client = Id(f.Get("end_client"), f.PathOf("end_client"));
    } else if (f.Has("take_control")) {
      in.kind = SessionInput::Kind::kTakeControl;
      if (!Bool(f.Get("take_control"), f.PathOf("take_control"))) {
        Fail(f.PathOf("take_control"), "must be true (leave the entry out otherwise)");
      }
    } else if (f.Has("teleop_stop")) {
      in.kind = SessionInput::Kind::kTeleopStop;
      if (!Bool(f.Get("teleop_stop"), f.PathOf("teleop_stop"))) {
        Fail(f.PathOf("teleop_stop"), "must be true (leave the entry out otherwise)");
      }
    } else if (f.Has("target")) {
      in.kind = SessionInput::Kind::kTarget;
      const Fields g(f.Get("target"), f.PathOf("target"), {"id", "position", "orientation"});
      if (g.Has("id")) in.teleop_id = Id(g.Get("id"), g.PathOf("id"));
      const Eigen::Vector3d position =
          BoundedVector3(g.Require("position"), g.PathOf("position"), 3.0, "m");
      for (int k = 0; k < 3; ++k) in.values[k] = position[k];
      if (g.Has("orientation")) {
        // Kept as written (not normalised): the live session applied the sample's own numbers,
        // within the admission's tolerance.
        const std::vector<double> q = Numbers(g.Get("orientation"), g.PathOf("orientation"), 4);
        const double norm = Eigen::Vector4d(q[0], q[1], q[2], q[3]).norm();
        const double tolerance = TeleopLimits{}.max_quaternion_error;
        if (!(std::abs(norm - 1.0) <= tolerance)) {
          Fail(g.PathOf("orientation"), "norm " + Fmt(norm) + " is not within " + Fmt(tolerance) +
                                            " of 1 (a unit quaternion w, x, y, z)");
        }
        for (int k = 0; k < 4; ++k) in.values[3 + k] = q[k];
      }
    } else {
      in.kind = SessionInput::Kind::kTwist;
      const Fields tw(f.Get("twist"), f.PathOf("twist"),
                      {"id", "linear", "angular", "frame", "hold"});
      if (tw.Has("id")) in.teleop_id = Id(tw.Get("id"), tw.PathOf("id"));
      Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
      if (tw.Has("linear"))
        linear = BoundedVector3(tw.Get("linear"), tw.PathOf("linear"), 2.0, "m/s");
      if (tw.Has("angular")) {
        angular = BoundedVector3(tw.Get("angular"), tw.PathOf("angular"), 2.0 * std::numbers::pi,
                                 "rad/s");
      }
      for (int k = 0; k < 3; ++k) {
        in.values[k] = linear[k];
        in.values[3 + k] = angular[k];
      }
      if (tw.Has("frame")) {
        in.tool_frame = Enum(tw.Get("frame"), tw.PathOf("frame"), {"world", "tool"}) == 1;
      }
      if (tw.Has("hold")) {
        in.hold = InRange(Number(tw.Get("hold"), tw.PathOf("hold")), tw.PathOf("hold"), 0.0, true,
                          5.0, false, "s");
      }
    }
    inputs.push_back(scripted);
  }
}

void ParseExpect(const YAML::Node& node, Expectations& expect, const char* section = "expect") {
  std::vector<std::string> keys = {"max_position_error",       "max_orientation_error_deg",
                                   "max_final_position_error", "max_final_orientation_error_deg",
                                   "max_final_joint_error",    "min_final_joint_error",
                                   "max_observer_error_rms",   "min_contact_ticks",
                                   "max_contact_ticks"};
  if (std::string(section) == "expect") keys.push_back("allow_reflexes");  // `expect` alone
  const Fields f(node, section, keys);
  const auto number = [&f](const char* key, std::optional<double>& out) {
    if (f.Has(key)) out = NonNegative(f.Get(key), f.PathOf(key));
  };
  number("max_position_error", expect.max_position_error);
  number("max_orientation_error_deg", expect.max_orientation_error_deg);
  number("max_final_position_error", expect.max_final_position_error);
  number("max_final_orientation_error_deg", expect.max_final_orientation_error_deg);
  number("max_final_joint_error", expect.max_final_joint_error);
  number("min_final_joint_error", expect.min_final_joint_error);
  number("max_observer_error_rms", expect.max_observer_error_rms);
  const auto ticks = [&f](const char* key, std::optional<int>& out) {
    if (f.Has(key)) out = Integer(f.Get(key), f.PathOf(key), 0, std::numeric_limits<int>::max());
  };
  ticks("min_contact_ticks", expect.min_contact_ticks);
  ticks("max_contact_ticks", expect.max_contact_ticks);
  if (f.Has("allow_reflexes")) {
    const std::string path = f.PathOf("allow_reflexes");
    const YAML::Node list = f.Get("allow_reflexes");
    if (!list.IsSequence()) Fail(path, "expected a list of reflex names, got " + Describe(list));
    std::string known;
    for (const char* name : control::kReflexNames) {
      known += std::string(known.empty() ? "" : ", ") + name;
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string name = String(list[i], Index(path, i));
      bool valid = false;
      for (const char* candidate : control::kReflexNames) valid = valid || name == candidate;
      if (!valid) Fail(Index(path, i), "unknown reflex " + Quote(name) + " (one of " + known + ")");
      expect.allow_reflexes.push_back(name);
    }
  }
}

bool ValidName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// Sees only where each document starts.
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { last = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  YAML::Mark last = YAML::Mark::null_mark();
};

// The number of YAML documents in the text (throws YAML::Exception on a syntax error). Not
// YAML::LoadAll: yaml-cpp 0.7 and 0.8 loop there for ever, allocating a null document per turn,
// when the parser stops on a token no rule takes (a stray ',' or '!' where a node should begin;
// tests/fuzz/corpus/scenario/regression_loadall_hang.yaml is such a text).
std::size_t CountDocuments(const std::string& yaml_text) {
  std::istringstream in(yaml_text);
  YAML::Parser parser(in);
  DocumentStarts starts;
  std::size_t count = 0;
  int previous = -1;
  while (parser.HandleNextDocument(starts)) {
    if (starts.last.pos == previous) {  // no progress: the parser is stuck on this token
      throw YAML::ParserException(starts.last, "unexpected text where a value should start");
    }
    previous = starts.last.pos;
    ++count;
  }
  return count;
}

Scenario ParseDocument(const YAML::Node& root) {
  if (!root.IsDefined() || root.IsNull()) Fail(kTopLevel, "the scenario is empty");
  const Fields f(root, "",
                 {"name", "description", "duration", "run_until", "control_period",
                  "physics_substeps", "plant", "robot", "task", "controller", "trajectory",
                  "teleop", "scene", "pushes", "inputs", "expect", "regression"});
  Scenario s;
  s.name = String(f.Require("name"), "name");
  if (!ValidName(s.name)) {
    Fail("name", Quote(s.name) + " must match [a-z0-9_-]+ and have at most 64 characters");
  }
  if (f.Has("description")) s.description = String(f.Get("description"), "description");
  s.duration =
      InRange(Number(f.Require("duration"), "duration"), "duration", 0.0, true, 3600.0, false, "s");
  if (f.Has("run_until")) {
    s.run_until = InRange(Number(f.Get("run_until"), "run_until"), "run_until", 0.0, true,
                          s.duration + 3600.0, false, "s");
  }
  if (f.Has("control_period")) {
    s.control_period = InRange(Number(f.Get("control_period"), "control_period"), "control_period",
                               0.0005, false, 0.1, false, "s");
  }
  if (f.Has("physics_substeps")) {
    s.physics_substeps = Integer(f.Get("physics_substeps"), "physics_substeps", 1, 100);
  }
  if (f.Has("plant")) {
    s.plant = static_cast<PlantKind>(Enum(f.Get("plant"), "plant", {"ideal", "bullet"}));
  }
  const RobotModel model = ParseRobot(f.Require("robot"), s.robot);
  if (f.Has("teleop") && !f.Has("task")) {
    // Teleoperation drives the whole pose by default (r = 1: the elbow stays compliant).
    s.task.position = {true, true, true};
    s.task.orientation = true;
  }
  ParseTask(f.Get("task"), s.task);
  ParseController(f.Get("controller"), s.task, s.controller);
  ParseTrajectory(f.Get("trajectory"), s.duration, s.trajectory);
  ParseTeleop(f.Get("teleop"), s.duration, s.teleop);
  if (s.teleop && (s.trajectory.position || s.trajectory.orientation)) {
    Fail("teleop", "give either 'trajectory' or 'teleop', not both");
  }
  ParseScene(f.Get("scene"), s.scene);
  ParsePushes(f.Get("pushes"), model, s.duration, s.pushes);
  ParseInputs(f.Get("inputs"), model, s.run_time(), s.inputs);
  ParseExpect(f.Get("expect"), s.expect);
  ParseExpect(f.Get("regression"), s.regression, "regression");
  return s;
}

}  // namespace

Scenario ParseScenario(const std::string& yaml_text) {
  YAML::Node document;
  std::size_t documents = 0;
  try {
    documents = CountDocuments(yaml_text);
    if (documents == 1) document = YAML::Load(yaml_text);  // the first document only
  } catch (const YAML::Exception& e) {
    // Marks are 0-based; people count lines from 1.
    std::string reason = "YAML syntax error";
    if (!e.mark.is_null()) {
      reason += " at line " + std::to_string(e.mark.line + 1) + ", column " +
                std::to_string(e.mark.column + 1);
    }
    Fail(kTopLevel, reason + ": " + e.msg);
  }
  if (documents > 1) {
    Fail(kTopLevel, "expected one YAML document, got " + std::to_string(documents));
  }
  try {
    Scenario scenario = ParseDocument(document);
    scenario.source_text = yaml_text;
    return scenario;
  } catch (const YAML::Exception& e) {  // should not happen: every access is checked first
    Fail(kTopLevel, std::string("YAML error: ") + e.what());
  }
}

Scenario LoadScenarioFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw ScenarioError("cannot open scenario file (it is a directory)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ScenarioError(std::string("cannot open scenario file (") + std::strerror(errno) + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError("cannot read scenario file");
  Scenario scenario = ParseScenario(text.str());
  scenario.source_path = path;
  return scenario;
}

std::string AssetsDir() {
  const char* env = std::getenv("HRISIM_ASSETS_DIR");
  if (env != nullptr && *env != '\0') return env;
  return HRISIM_ASSETS_DIR;
}

std::string ResolveAssetPath(const std::string& path) {
  const fs::path p(path);
  if (p.is_absolute()) return p.lexically_normal().string();
  return (fs::path(AssetsDir()) / p).lexically_normal().string();
}

}  // namespace hrisim::hri
