// The constant robot model (built once from a URDF) and its per-caller workspace, split as
// Pinocchio splits Model and Data. All quantities are in the world frame (z up, base at the origin)
// and SI units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hrisim/control/error.h"

namespace hrisim::control {

inline constexpr int kDof = 7;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector7 = Eigen::Matrix<double, kDof, 1>;
using Matrix7 = Eigen::Matrix<double, kDof, kDof>;
using Matrix6x7 = Eigen::Matrix<double, 6, kDof>;

/// Thrown when a URDF cannot be read or does not describe a 7-joint serial arm with valid data.
class ModelError : public hrisim::Error {
 public:
  using hrisim::Error::Error;
};

/// Position (rad), speed (rad/s) and torque (N m) limits of one revolute joint.
struct JointLimits {
  double lower = 0.0;
  double upper = 0.0;
  double velocity = 0.0;
  double effort = 0.0;
};

/// Mass (kg), centre of mass (m) and inertia about the centre of mass (kg m^2), in the link frame.
struct RigidBodyInertia {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();
};

/// How the model carries each drive's rotor.
enum class DriveModel {
  /// The rotor sits on the parent link and turns N times its joint: I_a on B's diagonal and
  /// I_a / N cross terms (the real drive; MuJoCo's and Pinocchio's armature when N is not given).
  kGeared,
  /// The rotor turns with its own link: I_a z z^T added to the link's inertia.
  kFolded,
};

/// Name of a drive model as the scenario and the CLI spell it ("geared" or "folded").
const char* DriveModelName(DriveModel drive_model);

/// The rotor of one drive as the dynamics use it in the geared form (all zero when folded).
struct GearedRotor {
  double armature = 0.0;       ///< I_a, kg m^2: on the joint's own diagonal of B
  double coupling = 0.0;       ///< I_a / N, kg m^2: with the parent link's rotation
  double axial_inertia = 0.0;  ///< I_a / N^2, kg m^2: the rotor's own inertia about its axis
};

/// One moving joint and the link it drives (with every link rigidly fixed to it merged in).
struct Joint {
  std::string name;
  std::string link_name;
  Eigen::Isometry3d parent_to_joint =
      Eigen::Isometry3d::Identity();                ///< previous link frame to this one
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit rotation axis in this joint's frame
  JointLimits limits;
  RigidBodyInertia link_inertia;  ///< the link's own merged inertia, in this joint's frame
  /// Reflected rotor inertia of the joint's drive, kg m^2 (the URDF's <drive> extension).
  double drive_inertia = 0.0;
  /// Gear ratio N of the drive (the rotor turns N times per joint turn; <drive gear_ratio>); 0
  /// when not given, the pure-armature limit N -> infinity.
  double gear_ratio = 0.0;
  /// Identified drive friction in front of the joint torque loop (<drive>): Coulomb, N m, and
  /// viscous, N m s/rad.
  double coulomb_friction = 0.0;
  double viscous_friction = 0.0;
  /// What the dynamics use: link_inertia, plus drive_inertia * axis axis^T in the folded form (a
  /// rotor turning with the link about the joint axis), in this joint's frame.
  RigidBodyInertia inertia;
  /// The rotor on the parent link that drives this joint, in the geared form.
  GearedRotor rotor;
};

class RobotDescription;

/// The constant model of a 7-joint serial arm from its base link to an end-effector frame.
class RobotModel {
 public:
  /// The chain of `robot` from its root link to `tip_frame`, with every link fixed to a moving
  /// one merged into it. Throws ModelError unless it is a serial chain of 7 revolute joints.
  static RobotModel FromDescription(const RobotDescription& robot,
                                    const std::string& tip_frame = "tool_tip");
  /// Reads a URDF file (RobotDescription::FromUrdfFile), then FromDescription. Throws ModelError.
  static RobotModel FromUrdfFile(const std::string& path,
                                 const std::string& tip_frame = "tool_tip");
  /// Parses URDF text (RobotDescription::FromUrdfString), then FromDescription. Throws ModelError.
  static RobotModel FromUrdfString(const std::string& urdf_xml,
                                   const std::string& tip_frame = "tool_tip");

  /// The seven moving joints, base to tip.
  const std::array<Joint, kDof>& joints() const { return joints_; }
  /// Name of the root (fixed, world-attached) link.
  const std::string& base_link_name() const { return base_link_name_; }
  /// Name of the end-effector frame.
  const std::string& tip_frame_name() const { return tip_frame_name_; }
  /// Fixed transform from the last moving link's frame to the end-effector frame.
  const Eigen::Isometry3d& last_link_to_tip() const { return last_link_to_tip_; }
  /// Gravity acceleration in the world frame, m/s^2 (default (0, 0, -9.81)).
  const Eigen::Vector3d& gravity() const { return gravity_; }
  /// Index 0..6 of the moving link named `link_name` (-1 for the base link); throws ModelError if
  /// unknown.
  int LinkIndex(const std::string& link_name) const;
  /// Total moving mass, kg (links 1..7 and everything fixed to them).
  double moving_mass() const;

  /// Lower position limits, rad.
  Vector7 lower_limits() const;
  /// Upper position limits, rad.
  Vector7 upper_limits() const;
  /// Speed limits, rad/s.
  Vector7 velocity_limits() const;
  /// Torque limits, N m.
  Vector7 effort_limits() const;

  /// Reflected drive inertias, kg m^2, one per joint.
  Vector7 drive_inertias() const;
  /// Gear ratios of the drives (0 where not given).
  Vector7 gear_ratios() const;
  /// How the dynamics carry the rotors (kGeared unless changed with WithDriveModel).
  DriveModel drive_model() const { return drive_model_; }
  /// Identified Coulomb friction of each drive, N m.
  Vector7 coulomb_frictions() const;
  /// Identified viscous friction of each drive, N m s/rad.
  Vector7 viscous_frictions() const;

  /// A copy whose masses and inertias are scaled by (1 + relative_error); kinematics unchanged.
  RobotModel WithMassError(double relative_error) const;
  /// A copy whose drive inertias are scaled by `scale` (>= 0; 0 gives the bare links).
  RobotModel WithDriveInertiaScale(double scale) const;
  /// A copy whose dynamics carry the rotors in `drive_model`'s form.
  RobotModel WithDriveModel(DriveModel drive_model) const;

 private:
  RobotModel() = default;
  std::array<Joint, kDof> joints_;
  std::string base_link_name_;
  std::string tip_frame_name_;
  Eigen::Isometry3d last_link_to_tip_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d gravity_{0.0, 0.0, -9.81};
  DriveModel drive_model_ = DriveModel::kGeared;
  static RobotModel BuildFromDescription(const RobotDescription& robot,
                                         const std::string& tip_frame);
  void UpdateJointInertias();
};

/// Results and workspace of the model algorithms for one caller (allocated once, reused every
/// call).
struct ModelData {
  std::array<Eigen::Isometry3d, kDof> link_pose_world;      ///< pose of each moving link frame
  std::array<Eigen::Vector3d, kDof> axis_world;             ///< joint axes, world
  std::array<Eigen::Vector3d, kDof> link_angular_velocity;  ///< rad/s, world
  std::array<Eigen::Vector3d, kDof> origin_velocity;  ///< velocity of each link origin, m/s, world
  Eigen::Isometry3d tip_pose_world = Eigen::Isometry3d::Identity();
  Vector6 tip_twist = Vector6::Zero();         ///< [linear; angular] velocity of the tip, world
  Matrix6x7 tip_jacobian = Matrix6x7::Zero();  ///< rows: linear then angular, world axes
  Matrix6x7 tip_jacobian_dot = Matrix6x7::Zero();
  Matrix7 mass_matrix = Matrix7::Zero();      ///< B(q), kg m^2
  Matrix7 coriolis_matrix = Matrix7::Zero();  ///< C(q, dq) with dB/dt = C + C^T, N m s
  Vector7 coriolis_torque = Vector7::Zero();  ///< C(q, dq) dq, N m
  Vector7 gravity_torque = Vector7::Zero();   ///< g(q), N m
  Vector7 rnea_torque = Vector7::Zero();      ///< output of Rnea, N m
};

/// Link frames and the tip pose at q (rad), world frame.
void ForwardKinematics(const RobotModel& model, ModelData& data, const Vector7& q);
/// Link frames, velocities and the tip twist at (q, dq), world frame.
void ForwardKinematicsVelocity(const RobotModel& model, ModelData& data, const Vector7& q,
                               const Vector7& dq);
/// Geometric Jacobian of the tip at q into data.tip_jacobian (linear rows first, world axes).
const Matrix6x7& ComputeTipJacobian(const RobotModel& model, ModelData& data, const Vector7& q);
/// The wrench at the tip [force, N; torque about the tip, N m], world axes, that best explains
/// the joint torques `tau_ext` (N m) at q: the damped least-squares solution of J^T w = tau_ext
/// (what a haptic device renders from the observer's estimate).
Vector6 TipWrenchFromJointTorque(const RobotModel& model, ModelData& data, const Vector7& q,
                                 const Vector7& tau_ext);
/// Time derivative of the tip Jacobian at (q, dq) into data.tip_jacobian_dot (also fills the
/// Jacobian).
const Matrix6x7& ComputeTipJacobianDot(const RobotModel& model, ModelData& data, const Vector7& q,
                                       const Vector7& dq);
/// Geometric Jacobian of a point fixed to a link (index -1..6, point in link frame, m), world axes.
/// Uses the link frames of the last forward-kinematics call.
Matrix6x7 PointJacobian(const RobotModel& model, const ModelData& data, int link_index,
                        const Eigen::Vector3d& point_in_link);
/// Mass matrix B(q) into data.mass_matrix (composite rigid body algorithm), kg m^2.
const Matrix7& ComputeMassMatrix(const RobotModel& model, ModelData& data, const Vector7& q);
/// Coriolis matrix C(q, dq) into data.coriolis_matrix, Christoffel-consistent: dB/dt = C + C^T.
const Matrix7& ComputeCoriolisMatrix(const RobotModel& model, ModelData& data, const Vector7& q,
                                     const Vector7& dq);
/// Gravity torque g(q) into data.gravity_torque, N m.
const Vector7& ComputeGravity(const RobotModel& model, ModelData& data, const Vector7& q);
/// Inverse dynamics tau = B ddq + C dq (+ g when with_gravity) by recursive Newton-Euler, N m.
const Vector7& Rnea(const RobotModel& model, ModelData& data, const Vector7& q, const Vector7& dq,
                    const Vector7& ddq, bool with_gravity = true);
/// C(q, dq) dq by recursive Newton-Euler at zero acceleration and zero gravity, N m.
const Vector7& ComputeCoriolisTorque(const RobotModel& model, ModelData& data, const Vector7& q,
                                     const Vector7& dq);
/// Everything a controller tick needs in one pass: kinematics, tip J and dJ/dt, B, C, C dq and g.
void UpdateModel(const RobotModel& model, ModelData& data, const Vector7& q, const Vector7& dq);
/// Joint accelerations B^-1 (tau - C dq - g), rad/s^2 (tau in N m).
Vector7 ForwardDynamics(const RobotModel& model, ModelData& data, const Vector7& q,
                        const Vector7& dq, const Vector7& tau);
/// Advances (q, dq) by dt (s) with one RK4 step of B ddq = tau_net - C dq - g, tau_net held (N m).
void IntegrateRk4(const RobotModel& model, ModelData& data, Vector7& q, Vector7& dq,
                  const Vector7& tau_net, double dt);
/// As above, with a state-dependent joint torque (N m, of q and dq) added at every RK4 stage.
void IntegrateRk4(const RobotModel& model, ModelData& data, Vector7& q, Vector7& dq,
                  const Vector7& tau_net, double dt,
                  const std::function<Vector7(const Vector7& q, const Vector7& dq)>& extra_torque);
/// Kinetic energy 0.5 dq^T B dq, J.
double KineticEnergy(const RobotModel& model, ModelData& data, const Vector7& q, const Vector7& dq);
/// Potential energy of the moving links in the gravity field (zero at z = 0), J.
double PotentialEnergy(const RobotModel& model, ModelData& data, const Vector7& q);

}  // namespace hrisim::control
