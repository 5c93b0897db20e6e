// The controller: a control law (the paper's, docs/CONTROLLER.md section 5, or a baseline, or a
// caller's own) under the supervision every law gets (reflexes, the stop, torque limits), with the
// options, gains and outputs of the laws. World frame, SI units, one Update() per control period.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "hrisim/control/control_law.h"
#include "hrisim/control/limits.h"
#include "hrisim/control/planner.h"
#include "hrisim/control/robot_model.h"

namespace hrisim::control {

inline constexpr int kMaxTaskRows = 6;
using TaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTaskRows, 1>;
using TaskJacobian = Eigen::Matrix<double, Eigen::Dynamic, kDof, 0, kMaxTaskRows, kDof>;

/// Constrained rows of the world-frame twist [v; w]: any position rows, all or none of the angular.
struct TaskSelection {
  std::array<bool, 3> position{true, true, false};  ///< x, y, z
  bool orientation = true;
  /// Number of task rows m.
  int rows() const;
  /// Indices 0..5 of the selected twist rows, in order.
  std::vector<int> row_indices() const;
};

/// Gains of the paper's law; diagonal matrices are given by their diagonals.
struct ControllerGains {
  Eigen::Vector3d kp = Eigen::Vector3d::Constant(150.0);  ///< position stiffness per axis x, y, z
  double ko = 150.0;                                      ///< k_epsilon, scalar
  TaskVector dv;        ///< task damping, one per task row (empty: 20 per position, 10 per angular)
  double ki = 10.0;     ///< observer gain K_I (1/s)
  double kgamma = 1e4;  ///< K_gamma
  double kq = 5.0;      ///< null-space joint stiffness K_q
  double dq = 1.0;      ///< null-space joint damping D_q
  double dlambda = 5.0;  ///< null-space velocity damping D_lambda
};

/// Safety shaping in the null space (added to K_q e_q + D_q de_q in eq. (13), so it never moves
/// the task): damping that keeps pushed joints below their speed limits, a push away from the
/// position limits, and a floor that keeps the tool tip above a height when z is free.
struct NullSpaceGuardOptions {
  bool enabled = true;
  double speed_start = 0.5;  ///< fraction of a joint's speed limit where the extra damping starts
  double speed_full = 0.9;   ///< fraction where it is full
  double limit_zone = 0.15;  ///< rad before a position limit where the push away starts
  std::optional<double> floor_height;  ///< world z of the tool floor, m; none: no floor
  double floor_stiffness = 3000.0;     ///< N/m
  double floor_damping = 300.0;        ///< N s/m
};

/// A reflex that tripped: which, its value and the limit it crossed (SI units, rad for angles).
struct Reflex {
  std::string name;  ///< joint_position, joint_velocity, task_position_error,
                     ///< task_orientation_error, torque_saturation, non_finite,
                     ///< controller_timeout (ControlLaw::fault)
  int joint = -1;    ///< 0-based joint of the position, velocity and saturation reflexes, else -1
  double value = 0.0;
  double limit = 0.0;
  long tick = 0;   ///< controller updates since Reset when it tripped
  double t = 0.0;  ///< session time, s (stamped by the session)
};

/// One line for people, SI units (rad for angles): "torque_saturation at sim time 10.166 s,
/// joint 3: value 0.052, limit 0.05".
std::string DescribeReflex(const Reflex& reflex);

/// The names a Reflex can carry, in the order the controller checks them.
inline constexpr const char* kReflexNames[] = {
    "non_finite",          "joint_position",         "joint_velocity",   "controller_timeout",
    "task_position_error", "task_orientation_error", "torque_saturation"};

/// Gains of the Cartesian impedance baseline (docs/CONTROLLERS.md): a spring-damper on the task
/// rows of the tool pose, J^T (K e + D e_v), a joint spring-damper about q_d projected into the
/// dynamically consistent null space, and C dq + g.
struct CartesianImpedanceGains {
  Eigen::Vector3d stiffness = Eigen::Vector3d::Constant(1500.0);  ///< K, N/m per world axis
  double rotational_stiffness = 60.0;                             ///< K_r, N m/rad
  Eigen::Vector3d damping = Eigen::Vector3d::Constant(90.0);      ///< D, N s/m per world axis
  double rotational_damping = 3.0;                                ///< D_r, N m s/rad
  double null_stiffness = 5.0;                                    ///< K_n, N m/rad
  double null_damping = 4.5;                                      ///< D_n, N m s/rad
};

/// Gains of the joint impedance baseline: tau = K (q_d - q) + D (dq_d - dq) + C dq + g.
struct JointImpedanceGains {
  Vector7 stiffness = (Vector7() << 400, 400, 150, 150, 20, 20, 5).finished();  ///< N m/rad
  Vector7 damping = (Vector7() << 50, 50, 20, 20, 3, 3, 1).finished();          ///< N m s/rad
};

/// A law that runs in another process (hri's "external"): how long to wait for its answers.
struct ExternalLawOptions {
  double timeout = 1.0;  ///< wall s a lockstep run waits for the answer to one state
  int max_age = 2;       ///< ticks a real-time run uses an answer for before it stops the arm
  std::string urdf;      ///< the robot's URDF file, published to the controller
};

/// Everything fixed before a run.
struct ControllerOptions {
  /// The law's registry name (control_law.h): null_space_compliance (the paper's),
  /// cartesian_impedance, joint_impedance, or one a caller added.
  std::string law = "null_space_compliance";
  TaskSelection task;
  ControllerGains gains;  ///< the paper's law
  CartesianImpedanceGains cartesian;
  JointImpedanceGains joint;
  ExternalLawOptions external;
  double period = 0.002;         ///< s
  std::vector<int> free_joints;  ///< r = 7 - m joint indices (0-based) spanning Z; empty = last r
  bool paper_orientation_sign = false;  ///< the printed (unstable) error, for regression tests only
  bool orientation_rows_in_tool_frame =
      false;                        ///< Sigma_e rows (docs/CONTROLLER.md 3.2) instead of world
  double dls_epsilon = 0.05;        ///< sigma_min of J below which damping starts
  double dls_rho_max_ratio = 1e-3;  ///< rho_max^2 / lambda_max(J B^-1 J^T)
  ReflexLimits reflexes;
  NullSpaceGuardOptions guard;
};

/// The desired motion at one control instant: task pose from the planner, joints from the IK table.
struct Reference {
  PoseReference pose;
  Vector7 q = Vector7::Zero();    ///< q_d, rad
  Vector7 dq = Vector7::Zero();   ///< rad/s
  Vector7 ddq = Vector7::Zero();  ///< rad/s^2
  double t = 0.0;                 ///< session time of this reference, s
};

/// What one Update() computed (all world frame). The errors are the controller's, the same for
/// every law; gamma, the task and null-space terms are the law's (zero when it has none).
struct ControllerOutput {
  Vector7 tau = Vector7::Zero();    ///< commanded joint torque after saturation, N m
  Vector7 gamma = Vector7::Zero();  ///< observer output, tends to -tau_ext, N m
  Eigen::Vector3d position_error = Eigen::Vector3d::Zero();  ///< p_d - p_e, m
  double orientation_error = 0.0;                            ///< geodesic angle of R_d R_e^T, rad
  Eigen::Vector4d error_quaternion = Eigen::Vector4d(1, 0, 0, 0);     ///< (eta, eps) of R_d R_e^T
  Vector7 joint_error = Vector7::Zero();                              ///< q_d - q, rad
  TaskVector task_velocity_error;                                     ///< e_v
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kDof, 1> lambda_error;  ///< e_lambda
  double task_energy = 0.0;  ///< V without the observer term (0.5 e_v'e_v + 0.5 p'Kp p + 2k(1-eta))
  bool saturated = false;    ///< some torque hit its effort limit this tick
  bool dls_active = false;   ///< damped least squares was used this tick
  bool safe_mode = false;  ///< a reflex has stopped the arm (damping, then holding, gravity comp.)
};

/// Z-dot, dZ#/dt, Lambda, its derivative, mu_lambda and J# of the paper's law's last tick.
struct NullSpaceTerms {
  Eigen::Matrix<double, kDof, Eigen::Dynamic, 0, kDof, kDof> z_dot;
  Eigen::Matrix<double, Eigen::Dynamic, kDof, 0, kDof, kDof> z_sharp_dot;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kDof, kDof> lambda_matrix, lambda_dot,
      mu;
  Eigen::Matrix<double, kDof, Eigen::Dynamic, 0, kDof, kMaxTaskRows> j_sharp;
};

/// A control law under supervision: non-finite inputs, the joint and task reflexes, the stop,
/// torque saturation and the effort limits, the same for every law. One instance per run.
class Controller {
 public:
  using NullSpaceTerms = control::NullSpaceTerms;
  /// The built-in law options.law names, on `model` (kept by reference: it must outlive the
  /// controller). Throws std::invalid_argument.
  Controller(const RobotModel& model, const ControllerOptions& options);
  /// A law the caller built (for example from its own ControlLawRegistry).
  Controller(const RobotModel& model, const ControllerOptions& options,
             std::unique_ptr<ControlLaw> law);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// The reflex that stopped the arm since the last Reset, if any.
  const std::optional<Reflex>& reflex() const { return reflex_; }
  /// Starts a run at the measured (q0, dq0): the law's Reset; clears a reflex.
  void Reset(const Vector7& q0, const Vector7& dq0);
  /// One control tick from the measured state and the reference; returns the torque to hold.
  /// Allocation-free.
  const ControllerOutput& Update(const Vector7& q, const Vector7& dq, const Reference& reference);

  /// The options, with free_joints resolved (r = 7 - m indices).
  const ControllerOptions& options() const { return options_; }
  const ControllerOutput& output() const { return output_; }
  /// The law that runs.
  const ControlLaw& law() const { return *law_; }
  /// The model workspace of the last Update (J, B, C, g at the measured state).
  const ModelData& model_data() const { return data_; }
  /// The null-space basis Z (7 x r) and Z^# (r x 7) of the paper's law's last Update; throw
  /// std::logic_error under another law.
  const Eigen::Matrix<double, kDof, Eigen::Dynamic, 0, kDof, kDof>& null_space_basis() const;
  const Eigen::Matrix<double, Eigen::Dynamic, kDof, 0, kDof, kDof>& null_space_inverse() const;
  /// mu_lambda and the analytic Z-dot, dZ#/dt and dLambda/dt of the last Update (for tests).
  const NullSpaceTerms& null_space_terms() const;

 private:
  // The task reflexes and the torque limits applied to the law's `tau`.
  const ControllerOutput& Saturate(const Vector7& q, const Vector7& dq, Vector7 tau);
  // Latches `reflex` (the first one wins) and returns the stop torque.
  const ControllerOutput& Trip(Reflex reflex, const Vector7& q, const Vector7& dq);
  // The stop law: joint damping under gravity compensation, then a hold at the stopped posture.
  const ControllerOutput& Stop(const Vector7& q, const Vector7& dq);
  // The first reflex that the measured state trips before the law runs, if any.
  std::optional<Reflex> CheckJointReflexes(const Vector7& q, const Vector7& dq) const;
  // The pose and joint errors every law reports (needs the model update).
  void Errors(const Vector7& q, const Reference& reference);

  const RobotModel& model_;
  ControllerOptions options_;
  std::vector<int> rows_;
  std::unique_ptr<ControlLaw> law_;
  ModelData data_;
  ControllerOutput output_;
  Eigen::Quaterniond error_quaternion_ = Eigen::Quaterniond::Identity();  // of the last Update
  std::optional<Reflex> reflex_;
  bool holding_ = false;  // the stop has ended its braking phase
  long ticks_ = 0;
  Vector7 saturated_time_ = Vector7::Zero();  ///< s each joint's torque has stayed at its limit
  Vector7 hold_q_ = Vector7::Zero();
};

/// The options with free_joints checked and resolved (empty: the last r joints); throws
/// std::invalid_argument naming the field.
ControllerOptions ResolveControllerOptions(const ControllerOptions& options);

/// Quaternion (eta >= 0) of R_d R_e^T by the matrix route; its vector part, in the world frame,
/// turns the tool frame towards the desired one (docs/CONTROLLER.md 3.1).
Eigen::Quaterniond OrientationErrorQuaternion(const Eigen::Matrix3d& rd, const Eigen::Matrix3d& re);

/// Geodesic angle (rad) of the rotation R_a R_b^T, 2 atan2(|eps|, |eta|).
double GeodesicAngle(const Eigen::Matrix3d& ra, const Eigen::Matrix3d& rb);

}  // namespace hrisim::control
