#include "impedance_laws.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hrisim::control {
namespace {

bool NonNegativeFinite(double value) { return std::isfinite(value) && value >= 0.0; }

template <typename Vector>
bool NonNegativeFinite(const Vector& values) {
  return values.allFinite() && values.minCoeff() >= 0.0;
}

// The smallest eigenvalue of the task inertia's inverse kept by the damped inverse, as a
// fraction of the largest: near a singularity Lambda stays bounded instead of growing without
// limit (the damped least squares of docs/CONTROLLER.md 6.4 in its eigenvalue form).
constexpr double kTaskInertiaFloor = 1e-3;

}  // namespace

CartesianImpedanceLaw::CartesianImpedanceLaw(const RobotModel& model,
                                             const ControllerOptions& options)
    : options_(options), rows_(options.task.row_indices()) {
  (void)model;
  const CartesianImpedanceGains& g = options.cartesian;
  if (!NonNegativeFinite(g.stiffness) || !NonNegativeFinite(g.rotational_stiffness) ||
      !NonNegativeFinite(g.damping) || !NonNegativeFinite(g.rotational_damping) ||
      !NonNegativeFinite(g.null_stiffness) || !NonNegativeFinite(g.null_damping)) {
    throw std::invalid_argument("cartesian_impedance gains: K, Kr, D, Dr, Kn, Dn must be >= 0");
  }
  const int m = static_cast<int>(rows_.size());
  stiffness_.resize(m);
  damping_.resize(m);
  for (int i = 0; i < m; ++i) {
    const int row = rows_[i];
    stiffness_[i] = row < 3 ? g.stiffness[row] : g.rotational_stiffness;
    damping_[i] = row < 3 ? g.damping[row] : g.rotational_damping;
  }
}

void CartesianImpedanceLaw::Reset(const Vector7&, const Vector7&) noexcept {}

void CartesianImpedanceLaw::Compute(const LawInput& in, ControllerOutput& out) noexcept {
  const ModelData& data = in.model;
  const PoseReference& pose = in.reference.pose;
  const int m = static_cast<int>(rows_.size());
  Vector6 pose_error, desired_twist;
  pose_error << in.position_error, in.error_quaternion.vec();
  desired_twist << pose.velocity, pose.angular_velocity;
  TaskJacobian j(m, kDof);
  TaskVector e(m), e_v(m);
  for (int i = 0; i < m; ++i) {
    j.row(i) = data.tip_jacobian.row(rows_[i]);
    e[i] = pose_error[rows_[i]];
    e_v[i] = desired_twist[rows_[i]];
  }
  e_v -= j * in.dq;
  out.task_velocity_error = e_v;
  const TaskVector force = stiffness_.cwiseProduct(e) + damping_.cwiseProduct(e_v);

  // Dynamically consistent null-space projector N^T = I - J^T Lambda J B^-1.
  const Eigen::LLT<Matrix7> b_llt(data.mass_matrix);
  const Eigen::Matrix<double, kDof, Eigen::Dynamic, 0, kDof, kMaxTaskRows> b_inv_jt =
      b_llt.solve(j.transpose());
  using TaskMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTaskRows, kMaxTaskRows>;
  const TaskMatrix a = j * b_inv_jt;
  const Eigen::SelfAdjointEigenSolver<TaskMatrix> eigen(a);
  const TaskVector values = eigen.eigenvalues();
  const double floor = kTaskInertiaFloor * std::max(values.maxCoeff(), 0.0);
  out.dls_active = values.minCoeff() < floor;
  const TaskVector inverse_values = values.cwiseMax(floor).cwiseInverse();
  const TaskMatrix lambda =
      eigen.eigenvectors() * inverse_values.asDiagonal() * eigen.eigenvectors().transpose();
  const Vector7 joint_spring = options_.cartesian.null_stiffness * (in.reference.q - in.q) +
                               options_.cartesian.null_damping * (in.reference.dq - in.dq);
  // N^T x = x - J^T Lambda (J B^-1) x, with J B^-1 = (B^-1 J^T)^T.
  const Vector7 null_torque =
      joint_spring - j.transpose() * (lambda * (b_inv_jt.transpose() * joint_spring));
  out.tau = j.transpose() * force + null_torque + data.coriolis_torque + data.gravity_torque;
  double position_energy = 0.0, orientation_energy = 0.0;
  for (int i = 0; i < m; ++i) {
    (rows_[i] < 3 ? position_energy : orientation_energy) += 0.5 * stiffness_[i] * e[i] * e[i];
  }
  out.task_energy = position_energy + orientation_energy;
}

JointImpedanceLaw::JointImpedanceLaw(const RobotModel& model, const ControllerOptions& options)
    : gains_(options.joint) {
  (void)model;
  if (!NonNegativeFinite(gains_.stiffness) || !NonNegativeFinite(gains_.damping)) {
    throw std::invalid_argument("joint_impedance gains: K and D must be >= 0");
  }
}

void JointImpedanceLaw::Reset(const Vector7&, const Vector7&) noexcept {}

void JointImpedanceLaw::Compute(const LawInput& in, ControllerOutput& out) noexcept {
  const ModelData& data = in.model;
  out.tau = gains_.stiffness.cwiseProduct(in.reference.q - in.q) +
            gains_.damping.cwiseProduct(in.reference.dq - in.dq) + data.coriolis_torque +
            data.gravity_torque;
  out.task_energy =
      0.5 * (gains_.stiffness.cwiseProduct(in.reference.q - in.q)).dot(in.reference.q - in.q);
}

}  // namespace hrisim::control
