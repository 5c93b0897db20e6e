// Offline closed-loop inverse kinematics (docs/CONTROLLER.md 7.3): a table of q_d, dq_d, ddq_d
// consistent with the task trajectory, interpolated with cubic Hermite polynomials at run time.
#pragma once

#include <vector>

#include "hrisim/control/controller.h"
#include "hrisim/control/planner.h"
#include "hrisim/control/robot_model.h"

namespace hrisim::control {

/// Settings of the offline CLIK integration.
struct ClikOptions {
  double step = 1e-3;          ///< RK4 step and table spacing, s
  double gain = 50.0;          ///< K_c, 1/s
  double max_residual = 1e-4;  ///< task residual (m or rad) above which the path is out of reach
  double singular_epsilon = 0.02;  ///< sigma_min of J below which the pseudo-inverse is damped
  /// Joint-limit avoidance in the null space: joints beyond this fraction of their half-range from
  /// the middle are pushed back (zero inside, so q_d comes to rest once the path has ended).
  double limit_zone = 0.75;
  double limit_gain = 10.0;  ///< 1/s
};

/// q_d(t), dq_d(t), ddq_d(t) sampled along a pose trajectory.
class JointTrajectory {
 public:
  /// Integrates CLIK from q0 over [0, duration]; throws PlannerError when the path is out of reach
  /// (task residual above options.max_residual) or leaves the joint limits, naming the time.
  static JointTrajectory Generate(const RobotModel& model, const TaskSelection& task,
                                  const PoseTrajectory& trajectory, const Vector7& q0,
                                  double duration, const ClikOptions& options = {});
  /// Interpolated q_d (rad), dq_d (rad/s) and ddq_d (rad/s^2) at time t (held outside the table).
  void Evaluate(double t, Vector7& q, Vector7& dq, Vector7& ddq) const;
  /// Largest task residual |task(q_d(t)) - desired| over the table (m and rad mixed, max norm).
  double max_residual() const { return max_residual_; }
  /// Samples of q_d every `spacing` seconds (for choosing the free joints, K_gamma).
  std::vector<Vector7> Sample(double spacing) const;
  double duration() const { return step_ * static_cast<double>(q_.size() - 1); }

 private:
  double step_ = 1e-3;
  double max_residual_ = 0.0;
  std::vector<Vector7> q_, dq_, ddq_;
};

/// Where the arm reaches: the shoulder (joint 2's frame origin, m, world) and the distance from it
/// to the tool tip with the arm stretched at q = 0 (m).
struct ArmReach {
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();  ///< joint 2's origin, world, m
  double radius = 0.0;        ///< of the tool tip from the shoulder, the arm stretched, m
  double wrist_radius = 0.0;  ///< of the wrist centre (joint 6's origin) likewise, m
  Eigen::Vector3d wrist_in_tool = Eigen::Vector3d::Zero();  ///< the wrist centre, tool frame, m
};
/// The shoulder, the reach and the wrist of `model`.
ArmReach ComputeArmReach(const RobotModel& model);

/// Online closed-loop inverse kinematics: q_d follows a pose reference that arrives one tick at a
/// time (teleoperation), one explicit step per tick of the same law as the offline table (full
/// 6-D pose, damped near singularities, joint-limit avoidance in the null space). Holds a
/// reference to `model`, which must outlive it.
class OnlineClik {
 public:
  /// Starts at rest at q0 (rad).
  OnlineClik(const RobotModel& model, const Vector7& q0, const ClikOptions& options = {});
  /// Advances q_d by `dt` s towards `reference` (world frame); dq_d is the CLIK velocity at the
  /// new reference and ddq_d its change over the step.
  void Step(const PoseReference& reference, double dt);
  /// Takes over a moving joint reference (q_d in rad, dq_d in rad/s): the next step's ddq_d is
  /// the change from dq, not from rest.
  void Continue(const Vector7& q, const Vector7& dq) {
    q_ = q;
    dq_ = dq;
    ddq_.setZero();
  }
  const Vector7& q() const { return q_; }      ///< q_d, rad
  const Vector7& dq() const { return dq_; }    ///< dq_d, rad/s
  const Vector7& ddq() const { return ddq_; }  ///< ddq_d, rad/s^2
  /// Task residual of the last step (m and rad, max norm): how far q_d is from the reference.
  double residual() const { return residual_; }

 private:
  const RobotModel& model_;
  ModelData data_;
  ClikOptions options_;
  TaskSelection full_pose_;
  std::vector<int> rows_;
  Vector7 q_, dq_ = Vector7::Zero(), ddq_ = Vector7::Zero();
  double residual_ = 0.0;
};

/// Task error e_t = [S_p (p_d - p); eps of R_d R^T] of configuration q against a pose reference.
TaskVector TaskError(const RobotModel& model, ModelData& data, const TaskSelection& task,
                     const Vector7& q, const PoseReference& reference);

}  // namespace hrisim::control
