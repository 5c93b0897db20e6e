// The scenario file (YAML, README "Scenario files") as plain objects. Angles in radians, SI units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hrisim/control/controller.h"
#include "hrisim/control/error.h"
#include "hrisim/control/online_reference.h"
#include "hrisim/hri/simulation/session_input.h"
#include "hrisim/physics/scene.h"

namespace hrisim::control {
class RobotDescription;
}

namespace hrisim::hri {

/// A scenario that cannot be used; the message starts with the key path (`pushes[2].force: ...`).
class ScenarioError : public hrisim::Error {
 public:
  using hrisim::Error::Error;
};

enum class PlantKind { kIdeal, kBullet };

/// The controller as a scenario sets it: the paper's gains (docs/CONTROLLER.md section 4; the
/// defaults are the paper's) and how K_gamma and the null-space guard are chosen.
/// Gains a scenario gives the Cartesian impedance baseline; absent ones are matched to the paper's
/// (control::MatchedImpedanceGains).
struct CartesianImpedanceSettings {
  std::optional<Eigen::Vector3d> stiffness, damping;  ///< K (N/m), D (N s/m) per world axis
  std::optional<double> rotational_stiffness, rotational_damping;  ///< N m/rad, N m s/rad
  std::optional<double> null_stiffness, null_damping;              ///< N m/rad, N m s/rad
};

/// Gains a scenario gives the joint impedance baseline; absent ones are matched to the paper's.
struct JointImpedanceSettings {
  std::optional<control::Vector7> stiffness, damping;  ///< N m/rad, N m s/rad per joint
};

struct ControllerSettings {
  /// The law (control::ControlLawRegistry): null_space_compliance (the paper's),
  /// cartesian_impedance, joint_impedance or external (a controller in another process, over DDS).
  std::string type = "null_space_compliance";
  CartesianImpedanceSettings cartesian;
  JointImpedanceSettings joint;
  control::ExternalLawOptions external;  ///< timeout (wall s), max_age (ticks)
  control::ControllerGains gains;  ///< dv empty: 20 per position row, 10 per angular row
  /// True: K_gamma from the eigenvalue test (docs/CONTROLLER.md 6.5); false: gains.kgamma.
  bool choose_kgamma = true;
  /// The null-space guard (speed damping, limit push, tool floor); false: the paper's law alone.
  bool null_space_guard = true;
};

/// Straight-line motion of the tool tip with a trapezoidal timing law.
struct PositionMotion {
  std::optional<Eigen::Vector3d> to;     ///< absolute target, m, world
  std::optional<Eigen::Vector3d> delta;  ///< or a displacement from the initial position, m
  double start = 0.0;                    ///< s
  double acceleration = 0.15;            ///< m/s^2
  std::optional<double> duration;        ///< s; absent = the shortest feasible (bang-bang)
};

/// Axis-angle motion of the tool orientation with a trapezoidal timing law.
struct OrientationMotion {
  Eigen::Quaterniond to = Eigen::Quaterniond::Identity();  ///< normalised, world
  double start = 0.0;                                      ///< s
  double acceleration = 0.15;                              ///< rad/s^2
  std::optional<double> duration;                          ///< s
};

struct Trajectory {
  std::optional<PositionMotion> position;        ///< absent: hold the initial position
  std::optional<OrientationMotion> orientation;  ///< absent: hold the initial orientation
};

/// One scripted teleoperation command at sim time `t`: a pose target, or a twist that holds for
/// `hold` seconds (as a streamed sample does).
struct TeleopCommand {
  double t = 0.0;  ///< s
  bool twist = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< target, m, world
  std::optional<Eigen::Quaterniond> orientation;       ///< target, world; absent: keep the last
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();    ///< twist, m/s
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();   ///< twist, rad/s
  bool tool_frame = false;                             ///< the twist is in the tool frame
  double hold = 0.1;                                   ///< s a twist holds
};

/// Teleoperation in place of a planned trajectory: the online reference generator's limits and
/// workspace box, and a timed list of commands (in time order).
struct Teleop {
  control::MotionLimits limits;
  Eigen::AlignedBox3d box{Eigen::Vector3d(-1.0, -1.0, 0.0), Eigen::Vector3d(1.0, 1.0, 1.5)};  ///< m
  std::vector<TeleopCommand> commands;
};

/// The table (physics::TableSize) and static obstacles standing on it, world frame.
struct Scene {
  bool table = true;
  std::vector<physics::ObstacleDesc> obstacles;  ///< mesh_file: resolved against the assets folder
};

/// A scripted push: a force (N) and torque (N m), world frame, at a point of a link (link frame,
/// m).
struct ScriptedPush {
  double start = 0.0;     ///< s
  double duration = 0.0;  ///< s
  std::string link;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  PushProfile profile = PushProfile::kStep;
};

/// Pass criteria; each present one becomes a check in summary.json.
struct Expectations {
  std::optional<double> max_position_error;         ///< m, over the constrained position rows
  std::optional<double> max_orientation_error_deg;  ///< geodesic
  std::optional<double> max_final_position_error;   ///< m, at the end of the run
  std::optional<double> max_final_orientation_error_deg;
  std::optional<double> max_final_joint_error;   ///< rad, ||q_d - q|| at the end
  std::optional<double> min_final_joint_error;   ///< rad: the arm stays where it was pushed
  std::optional<double> max_observer_error_rms;  ///< N m, ||gamma + tau_ext|| RMS
  std::optional<int> min_contact_ticks;
  std::optional<int> max_contact_ticks;
  /// Reflexes that may fire without failing the run (by name; any other one fails it).
  std::vector<std::string> allow_reflexes;
};

struct RobotSpec {
  std::string urdf;  ///< absolute path (resolved against the assets folder)
  /// The URDF as read when the scenario was parsed: the session's model and the Bullet world are
  /// built from it while `urdf` names the file it was read from (else `urdf` is read again).
  std::shared_ptr<const control::RobotDescription> description;
  Eigen::Matrix<double, 7, 1> initial_q = Eigen::Matrix<double, 7, 1>::Zero();  ///< rad
  bool joint_friction = false;
  /// Factor on the identified friction set (docs/robot_model.md), [0, 1]: the residue that the
  /// LWR4's joint torque control leaves on the link side.
  double friction_scale = 0.05;
  /// Factor on the URDF's drive (reflected rotor) inertias, [0, 10]; 0 gives the bare links.
  double drive_inertia_scale = 1.0;
  /// How the drives' rotors enter the dynamics of the model and of the Bullet plant.
  control::DriveModel drive_model = control::DriveModel::kGeared;
  double model_mass_error = 0.0;  ///< relative, (-0.5, 0.5)
};

struct Scenario {
  std::string name;
  std::string description;
  double duration = 0.0;  ///< s, (0, 3600]
  /// s of sim time to run to instead of `duration` (a recorded session that ended before or after
  /// its scenario's end); past `duration` the arm holds the final reference, as a live session
  /// does. (0, duration + 3600].
  std::optional<double> run_until;
  double control_period = 0.002;  ///< s
  int physics_substeps = 2;
  PlantKind plant = PlantKind::kBullet;  ///< the Bullet world unless the scenario says ideal
  RobotSpec robot;
  control::TaskSelection task;  ///< default: x, y and the orientation rows
  ControllerSettings controller;
  Trajectory trajectory;
  std::optional<Teleop> teleop;  ///< present: the tool follows teleoperation, not `trajectory`
  Scene scene;
  std::vector<ScriptedPush> pushes;
  Expectations expect;  ///< what the run must show (the paper's bounds for its cases)
  /// Regression bounds beside `expect`, from measured runs (about 2.5 times their values), checked
  /// as "regression.<key>"; no allow_reflexes (expect decides on reflexes).
  Expectations regression;
  /// Inputs recorded from a live session (`inputs`, in time order), each applied before the tick at
  /// its time exactly as the live session applied it.
  std::vector<ScriptedInput> inputs;
  /// The sim time a run ends at, s: `run_until` when given, else `duration`.
  double run_time() const { return run_until.value_or(duration); }
  std::string source_path;  ///< file it was read from ("" for text)
  std::string source_text;  ///< the YAML text it was parsed from
};

/// Reads and validates a scenario file. Throws ScenarioError naming the key path.
Scenario LoadScenarioFile(const std::string& path);
/// Parses and validates scenario YAML text. Throws ScenarioError naming the key path.
Scenario ParseScenario(const std::string& yaml_text);

/// The assets folder: $HRISIM_ASSETS_DIR when set, else the source tree's assets/.
std::string AssetsDir();
/// Resolves a path relative to the assets folder (absolute paths pass through).
std::string ResolveAssetPath(const std::string& path);

}  // namespace hrisim::hri
