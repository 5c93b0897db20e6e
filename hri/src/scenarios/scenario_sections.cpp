// The scenario file's sections but pushes and inputs: robot, task, controller, trajectory,
// teleop, scene, and expect or regression (scenario_sections.h).
#include "scenario_sections.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "hrisim/control/robot_description.h"
#include "yaml_fields.h"

namespace hrisim::hri::scenario_yaml {
namespace {

namespace fs = std::filesystem;
using control::ModelError;
using control::RobotModel;

}  // namespace

RobotModel ParseRobot(const YAML::Node& node, RobotSpec& robot) {
  const Fields f(node, "robot",
                 {"urdf", "initial_q", "joint_friction", "friction_scale", "drive_inertia_scale",
                  "drive_model", "model_mass_error"});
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
    robot.description = std::make_shared<const control::RobotDescription>(
        control::RobotDescription::FromUrdfFile(robot.urdf));
    model.emplace(RobotModel::FromDescription(*robot.description));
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
  if (f.Has("drive_model")) {
    const std::string p = f.PathOf("drive_model");
    const std::string form = String(f.Get("drive_model"), p);
    if (form == "geared") {
      robot.drive_model = control::DriveModel::kGeared;
    } else if (form == "folded") {
      robot.drive_model = control::DriveModel::kFolded;
    } else {
      Fail(p, Quote(form) + " is not a drive model (geared or folded)");
    }
    model.emplace(model->WithDriveModel(robot.drive_model));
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

namespace {

// The keys of each law in the controller section, "type" first.
const std::vector<std::pair<std::string, std::vector<std::string>>>& ControllerKeys() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> keys = {
      {"null_space_compliance",
       {"type", "Kp", "Ko", "Dv", "KI", "Kgamma", "Kq", "Dq", "Dlambda", "null_space_guard"}},
      {"cartesian_impedance", {"type", "K", "Kr", "D", "Dr", "Kn", "Dn"}},
      {"joint_impedance", {"type", "K", "D"}},
      {"external", {"type", "timeout", "max_age"}},
  };
  return keys;
}

// A number for all, or one per entry (`names` says what the entries are).
template <int N>
Eigen::Matrix<double, N, 1> PerAxis(const YAML::Node& node, const std::string& path,
                                    const std::string& names, const std::string& unit) {
  Eigen::Matrix<double, N, 1> values;
  const std::string expected =
      "expected a number or " + std::to_string(N) + " numbers (" + names + ")";
  if (node.IsSequence()) {
    if (node.size() != N) Fail(path, expected + ", got " + std::to_string(node.size()));
    for (int i = 0; i < N; ++i) values[i] = NonNegative(node[i], Index(path, i), unit);
  } else if (node.IsScalar()) {
    values.setConstant(NonNegative(node, path, unit));
  } else {
    Fail(path, expected + ", got " + Describe(node));
  }
  return values;
}

void ParsePaperGains(const Fields& f, const control::TaskSelection& task,
                     ControllerSettings& settings) {
  control::ControllerGains& gains = settings.gains;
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

void ParseCartesianGains(const Fields& f, CartesianImpedanceSettings& gains) {
  if (f.Has("K")) gains.stiffness = PerAxis<3>(f.Get("K"), f.PathOf("K"), "x, y, z", "N/m");
  if (f.Has("D")) gains.damping = PerAxis<3>(f.Get("D"), f.PathOf("D"), "x, y, z", "N s/m");
  if (f.Has("Kr")) gains.rotational_stiffness = NonNegative(f.Get("Kr"), f.PathOf("Kr"), "N m/rad");
  if (f.Has("Dr")) {
    gains.rotational_damping = NonNegative(f.Get("Dr"), f.PathOf("Dr"), "N m s/rad");
  }
  if (f.Has("Kn")) gains.null_stiffness = NonNegative(f.Get("Kn"), f.PathOf("Kn"), "N m/rad");
  if (f.Has("Dn")) gains.null_damping = NonNegative(f.Get("Dn"), f.PathOf("Dn"), "N m s/rad");
}

void ParseJointGains(const Fields& f, JointImpedanceSettings& gains) {
  const std::string joints = "one per joint";
  if (f.Has("K")) gains.stiffness = PerAxis<7>(f.Get("K"), f.PathOf("K"), joints, "N m/rad");
  if (f.Has("D")) gains.damping = PerAxis<7>(f.Get("D"), f.PathOf("D"), joints, "N m s/rad");
}

}  // namespace

void ParseController(const YAML::Node& node, const control::TaskSelection& task,
                     ControllerSettings& settings) {
  const auto& all = ControllerKeys();
  std::vector<std::string> types;
  for (const auto& entry : all) types.push_back(entry.first);
  if (node.IsMap() && node["type"].IsDefined()) {
    settings.type = types[Enum(node["type"], Child("controller", "type"), types)];
  }
  const std::vector<std::string>* keys = nullptr;
  for (const auto& entry : all) {
    if (entry.first == settings.type) keys = &entry.second;
  }
  if (node.IsMap()) {
    // A gain of another law is named as such, before the generic unknown-key message.
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) continue;
      const std::string key = entry.first.Scalar();
      if (std::find(keys->begin(), keys->end(), key) != keys->end()) continue;
      for (const auto& [other, other_keys] : all) {
        if (std::find(other_keys.begin(), other_keys.end(), key) != other_keys.end()) {
          Fail(Child("controller", key), "a gain of " + other + ", not of " + settings.type +
                                             " (controller.type); its keys: " + Join(*keys));
        }
      }
    }
  }
  const Fields f(node, "controller", *keys);
  if (settings.type == "null_space_compliance") {
    ParsePaperGains(f, task, settings);
  } else if (settings.type == "cartesian_impedance") {
    ParseCartesianGains(f, settings.cartesian);
  } else if (settings.type == "joint_impedance") {
    ParseJointGains(f, settings.joint);
  } else {
    if (f.Has("timeout")) {
      settings.external.timeout = InRange(Number(f.Get("timeout"), f.PathOf("timeout")),
                                          f.PathOf("timeout"), 0.0, true, 60.0, false, "s");
    }
    if (f.Has("max_age")) {
      settings.external.max_age = Integer(f.Get("max_age"), f.PathOf("max_age"), 1, 1000);
    }
  }
}

namespace {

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

}  // namespace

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
namespace {

Eigen::Quaterniond UnitQuaternion(const YAML::Node& node, const std::string& path) {
  const std::vector<double> q = Numbers(node, path, 4);
  Eigen::Quaterniond out(q[0], q[1], q[2], q[3]);
  if (std::abs(out.norm() - 1.0) > 1e-3) {
    Fail(path, "norm " + Fmt(out.norm()) +
                   " is not within 1e-3 of 1 (expected a unit quaternion w, x, y, z)");
  }
  return out.normalized();
}

}  // namespace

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
namespace {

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

}  // namespace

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
void ParseExpect(const YAML::Node& node, Expectations& expect, const char* section) {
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
}  // namespace hrisim::hri::scenario_yaml
