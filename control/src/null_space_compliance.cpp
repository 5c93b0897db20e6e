// The paper's law, docs/CONTROLLER.md section 5, with the corrections of its section 2.
#include "null_space_compliance.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "symmetric_eigen.h"
#include "task_rows.h"

namespace hrisim::control {
namespace {

// Solves A X = rhs column by column with a factorisation of A (LLT or LU): for these small
// matrices the vector solves beat Eigen's blocked matrix solve by a wide margin.
template <typename Factorisation, typename Rhs>
auto SolveColumns(const Factorisation& factorisation, const Rhs& rhs) {
  auto x = rhs.eval();
  for (int c = 0; c < x.cols(); ++c) x.col(c) = factorisation.solve(x.col(c));
  return x;
}

// Inverse of a small symmetric positive-definite matrix (n <= 7) by Cholesky with plain loops;
// returns false when the matrix is not positive definite. Eigen's blocked solvers cost several
// times more at these sizes.
template <typename Matrix>
bool InverseSpd(const Matrix& a, Matrix& inverse) {
  const int n = static_cast<int>(a.rows());
  double l[kDof][kDof] = {};
  for (int j = 0; j < n; ++j) {
    double d = a(j, j);
    for (int k = 0; k < j; ++k) d -= l[j][k] * l[j][k];
    if (!(d > 0.0)) return false;
    l[j][j] = std::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      double v = a(i, j);
      for (int k = 0; k < j; ++k) v -= l[i][k] * l[j][k];
      l[i][j] = v / l[j][j];
    }
  }
  double li[kDof][kDof] = {};  // L^-1, lower triangular
  for (int j = 0; j < n; ++j) {
    li[j][j] = 1.0 / l[j][j];
    for (int i = j + 1; i < n; ++i) {
      double v = 0.0;
      for (int k = j; k < i; ++k) v -= l[i][k] * li[k][j];
      li[i][j] = v / l[i][i];
    }
  }
  inverse.resize(n, n);
  for (int i = 0; i < n; ++i) {  // A^-1 = L^-T L^-1
    for (int j = 0; j <= i; ++j) {
      double v = 0.0;
      for (int k = i; k < n; ++k) v += li[k][i] * li[k][j];
      inverse(i, j) = v;
      inverse(j, i) = v;
    }
  }
  return true;
}

}  // namespace

NullSpaceComplianceLaw::NullSpaceComplianceLaw(const RobotModel& model,
                                               const ControllerOptions& options)
    : model_(model),
      options_(ResolveControllerOptions(options)),
      rows_(options_.task.row_indices()) {
  m_ = static_cast<int>(rows_.size());
  r_ = kDof - m_;
  const ControllerGains& g = options.gains;
  if (!(g.kp.minCoeff() > 0.0) || !(g.ko > 0.0) || !(g.ki > 0.0) || !(g.kgamma > 0.0) ||
      !(g.kq >= 0.0) || !(g.dq >= 0.0) || !(g.dlambda > 0.0)) {
    throw std::invalid_argument("controller gains: kp, ko, ki, kgamma, dlambda > 0; kq, dq >= 0");
  }
  if (g.dv.size() != 0 && g.dv.size() != m_) {
    throw std::invalid_argument("controller.Dv: expected one value per task row");
  }
  std::array<bool, kDof> is_free{};
  for (int j : options_.free_joints) is_free[j] = true;
  int k = 0;
  for (int j = 0; j < kDof; ++j) {
    if (!is_free[j]) permutation_[k++] = j;
  }
  for (int j = 0; j < kDof; ++j) {
    if (is_free[j]) permutation_[k++] = j;
  }
  Reset(Vector7::Zero(), Vector7::Zero());
}

void NullSpaceComplianceLaw::Reset(const Vector7& q0, const Vector7& dq0) noexcept {
  ComputeMassMatrix(model_, reset_data_, q0);
  momentum0_ = reset_data_.mass_matrix * dq0;
  integral_i_.setZero();
  integral_e_.setZero();
  beta_prev_.setZero();
  w_prev_.setZero();
  gamma_prev_.setZero();
  tau_prev_.setZero();
  beta_now_.setZero();
  w_now_.setZero();
  gamma_now_.setZero();
  started_ = false;
  min_eigenvector_.resize(0);
}

void NullSpaceComplianceLaw::Applied(const Vector7& tau) noexcept {
  tau_prev_ = tau;
  beta_prev_ = beta_now_;
  w_prev_ = w_now_;
  gamma_prev_ = gamma_now_;
}

void NullSpaceComplianceLaw::Compute(const LawInput& input, ControllerOutput& out) noexcept {
  // Fixed sizes for the paper's task (x, y and orientation: m = 5), so that Eigen unrolls the
  // small products; any other m runs the same code with dynamic sizes.
  switch (m_) {
    case 5:
      ComputeLaw<5>(input, out);
      return;
    default:
      ComputeLaw<Eigen::Dynamic>(input, out);
  }
}

Vector7 NullSpaceComplianceLaw::NullSpaceGuard(const LawInput& in, const Vector7& de_q) const {
  const Vector7& q = in.q;
  const Vector7& dq = in.dq;
  const ModelData& data = in.model;
  const NullSpaceGuardOptions& guard = options_.guard;
  Vector7 torque = Vector7::Zero();
  if (!guard.enabled) return torque;
  const double dt = options_.period;
  // Speed guard: extra damping on e_q-dot from guard.speed_start to guard.speed_full of each
  // joint's speed limit, up to effort / speed limit (the damping that absorbs the joint's full
  // torque at its speed limit), capped at 0.25 B_ii / dt for the discrete loop's stability.
  for (int i = 0; i < kDof; ++i) {
    const JointLimits& joint = model_.joints()[i].limits;
    const double ratio = std::abs(dq[i]) / joint.velocity;
    const double ramp =
        std::clamp((ratio - guard.speed_start) / (guard.speed_full - guard.speed_start), 0.0, 1.0);
    if (ramp <= 0.0) continue;
    const double full = std::min(joint.effort / joint.velocity, 0.25 * data.mass_matrix(i, i) / dt);
    torque[i] += ramp * ramp * full * de_q[i];
  }
  // Limit guard: within guard.limit_zone (rad) of a position limit, a torque away from it that
  // grows as the square of the depth into the zone, up to the joint's effort at the limit.
  for (int i = 0; i < kDof; ++i) {
    const JointLimits& joint = model_.joints()[i].limits;
    const double to_upper = joint.upper - q[i], to_lower = q[i] - joint.lower;
    const double depth = guard.limit_zone - std::min(to_upper, to_lower);
    if (depth <= 0.0) continue;
    const double s = std::min(depth / guard.limit_zone, 1.0);
    torque[i] += (to_upper < to_lower ? -1.0 : 1.0) * joint.effort * s * s;
  }
  // Tool floor: a spring-damper force on the tool tip along +z below guard.floor_height (world
  // z, m). Through Z^T it acts only on what the task leaves free (nothing when z is a task row).
  if (guard.floor_height) {
    const double depth = *guard.floor_height - data.tip_pose_world.translation().z();
    if (depth > 0.0) {
      const double speed = data.tip_twist[2];
      const double force =
          std::max(0.0, guard.floor_stiffness * depth - guard.floor_damping * speed);
      torque += data.tip_jacobian.row(2).transpose() * force;
    }
  }
  return torque;
}

// The terms of one tick of the law, with the task size M fixed at compile time (Eigen::Dynamic:
// any m), filled stage by stage.
template <int M>
struct NullSpaceComplianceLaw::LawTerms {
  static constexpr int R = M == Eigen::Dynamic ? Eigen::Dynamic : kDof - M;
  static constexpr int kMaxM = M == Eigen::Dynamic ? kMaxTaskRows : M;
  static constexpr int kMaxR = R == Eigen::Dynamic ? kDof : R;
  using TaskMat = Eigen::Matrix<double, M, M, 0, kMaxM, kMaxM>;
  using TaskVec = Eigen::Matrix<double, M, 1, 0, kMaxM, 1>;
  using TaskJac = Eigen::Matrix<double, M, kDof, 0, kMaxM, kDof>;
  using TaskJacT = Eigen::Matrix<double, kDof, M, 0, kDof, kMaxM>;
  using NullMat = Eigen::Matrix<double, R, R, 0, kMaxR, kMaxR>;
  using NullVec = Eigen::Matrix<double, R, 1, 0, kMaxR, 1>;
  using Basis = Eigen::Matrix<double, kDof, R, 0, kDof, kMaxR>;         // Z, Z-dot
  using BasisInverse = Eigen::Matrix<double, R, kDof, 0, kMaxR, kDof>;  // Z#, dZ#/dt
  using Coupling = Eigen::Matrix<double, M, R, 0, kMaxM, kMaxR>;

  // Task kinematics: the selected rows of J and dJ/dt (world, or tool frame for the angular rows).
  Eigen::LLT<Matrix7> b_llt;
  bool tool_rows = false;
  TaskJac j, j_dot;
  // Errors.
  Eigen::Quaterniond error_q;
  TaskVec e_t, e_v, dv_d, kv, dv;
  // Observer.
  TaskJacT b_inv_jt;
  Vector7 beta, w, gamma;
  // Task law and its dynamically consistent inverse.
  TaskVec u_v;
  TaskJacT j_sharp;
  // Null space.
  Basis z;
  BasisInverse z_sharp_dot;
  NullVec u_lambda;
};

template <int M>
void NullSpaceComplianceLaw::TaskKinematics(const ModelData& data, LawTerms<M>& t) const {
  t.b_llt.compute(data.mass_matrix);
  t.tool_rows = options_.orientation_rows_in_tool_frame && options_.task.orientation;
  Matrix6x7 j_full = data.tip_jacobian, j_dot_full = data.tip_jacobian_dot;
  const Eigen::Matrix3d& re = data.tip_pose_world.linear();
  const Eigen::Vector3d omega_e = data.tip_twist.tail<3>();
  if (t.tool_rows) {  // J_o^e = R_e^T J_o, dJ_o^e = R_e^T (dJ_o - S(w_e) J_o)
    j_full.bottomRows<3>() = re.transpose() * data.tip_jacobian.bottomRows<3>();
    for (int c = 0; c < kDof; ++c) {
      j_dot_full.col(c).tail<3>() =
          re.transpose() * (data.tip_jacobian_dot.col(c).tail<3>() -
                            omega_e.cross(Eigen::Vector3d(data.tip_jacobian.col(c).tail<3>())));
    }
  }
  t.j.resize(m_, kDof);
  t.j_dot.resize(m_, kDof);
  for (int i = 0; i < m_; ++i) {
    t.j.row(i) = j_full.row(rows_[i]);
    t.j_dot.row(i) = j_dot_full.row(rows_[i]);
  }
}

template <int M>
void NullSpaceComplianceLaw::TaskErrors(const LawInput& in, LawTerms<M>& t,
                                        ControllerOutput& out) const {
  const Vector7& dq = in.dq;
  const Reference& reference = in.reference;
  const ModelData& data = in.model;
  const PoseReference& pose = reference.pose;
  const ControllerGains& gains = options_.gains;
  const Eigen::Matrix3d& re = data.tip_pose_world.linear();
  const Eigen::Vector3d omega_e = data.tip_twist.tail<3>();
  t.error_q = in.error_quaternion;
  const Eigen::Quaterniond& error_q = t.error_q;
  Eigen::Vector3d eps = error_q.vec();
  if (options_.paper_orientation_sign) {
    // The printed paper: vector part of the quaternion of R_d^T R_e, used with +K_o (unstable).
    Eigen::Quaterniond printed(Eigen::Matrix3d(pose.rotation.transpose() * re));
    if (printed.w() < 0.0) printed.coeffs() *= -1.0;
    eps = printed.vec();
  }
  Vector6 pose_error, desired_twist, desired_acceleration;
  pose_error << in.position_error, eps;
  desired_twist << pose.velocity, pose.angular_velocity;
  desired_acceleration << pose.acceleration, pose.angular_acceleration;
  if (t.tool_rows) {  // eps^e = R_e^T eps, w^e = R_e^T w_d, dv_d = R_e^T (dw_d - S(w_e) w_d)
    pose_error.tail<3>() = re.transpose() * eps;
    desired_twist.tail<3>() = re.transpose() * pose.angular_velocity;
    desired_acceleration.tail<3>() =
        re.transpose() * (pose.angular_acceleration - omega_e.cross(pose.angular_velocity));
  }
  typename LawTerms<M>::TaskVec twist_d(m_);
  t.e_t.resize(m_);
  t.dv_d.resize(m_);
  t.kv.resize(m_);
  t.dv.resize(m_);
  const TaskVector dv_all = DampingDiagonal(gains, rows_);
  const TaskVector kv_all = StiffnessDiagonal(gains, rows_);
  for (int i = 0; i < m_; ++i) {
    t.e_t[i] = pose_error[rows_[i]];
    twist_d[i] = desired_twist[rows_[i]];
    t.dv_d[i] = desired_acceleration[rows_[i]];
    t.kv[i] = kv_all[i];
    t.dv[i] = dv_all[i];
  }
  t.e_v = twist_d - t.j * dq;
  out.task_velocity_error = t.e_v;
  double position_energy = 0.0;
  for (int i = 0; i < m_; ++i) {
    if (rows_[i] < 3) position_energy += 0.5 * t.kv[i] * t.e_t[i] * t.e_t[i];
  }
  out.task_energy = 0.5 * t.e_v.squaredNorm() + position_energy +
                    (options_.task.orientation ? 2.0 * gains.ko * (1.0 - error_q.w()) : 0.0);
}

template <int M>
void NullSpaceComplianceLaw::Observer(const LawInput& in, LawTerms<M>& t) {
  const Vector7& dq = in.dq;
  const ModelData& data = in.model;
  const ControllerGains& gains = options_.gains;
  const double dt = options_.period;
  t.b_inv_jt = SolveColumns(t.b_llt, t.j.transpose());
  t.beta = data.coriolis_matrix.transpose() * dq - data.gravity_torque;
  t.w = t.b_inv_jt * t.e_v;
  const Vector7 momentum = data.mass_matrix * dq;
  if (!started_) {
    t.gamma = gains.ki * (momentum - momentum0_);
    started_ = true;
  } else {
    integral_e_ += 0.5 * dt * (w_prev_ + t.w);
    const Vector7 predicted =
        integral_i_ + dt * tau_prev_ + 0.5 * dt * (beta_prev_ + t.beta) + 0.5 * dt * gamma_prev_;
    t.gamma = (gains.ki * (momentum - momentum0_ - predicted) - integral_e_ / gains.kgamma) /
              (1.0 + 0.5 * dt * gains.ki);
    integral_i_ = predicted + 0.5 * dt * t.gamma;
  }
}

template <int M>
void NullSpaceComplianceLaw::TaskInverse(const LawInput& in, LawTerms<M>& t,
                                         ControllerOutput& out) {
  (void)in;
  using TaskMat = typename LawTerms<M>::TaskMat;
  using TaskVec = typename LawTerms<M>::TaskVec;
  // Task-space law (9).
  t.u_v = t.dv_d + t.dv.cwiseProduct(t.e_v) + t.kv.cwiseProduct(t.e_t) -
          t.b_inv_jt.transpose() * t.gamma;

  // Dynamically consistent inverse, damped near singularities (docs/CONTROLLER.md 6.4).
  TaskMat a = t.j * t.b_inv_jt;
  const TaskMat jjt = t.j * t.j.transpose();
  // lambda_min(J J^T) by inverse iteration warm-started from the last tick's eigenvector (the
  // matrix changes little in 2 ms); the full eigen-solver is 4x slower and runs only on a cold
  // start.
  double sigma_min_sq = 0.0;
  TaskMat jjt_inverse;
  if (!InverseSpd(jjt, jjt_inverse)) {
    sigma_min_sq = 0.0;
  } else {
    if (min_eigenvector_.size() != m_) {
      min_eigenvector_ = MinEigenvector(jjt);
    }
    TaskVec v = min_eigenvector_;
    for (int iteration = 0; iteration < 2; ++iteration) {
      v = (jjt_inverse * v).eval();
      v.normalize();
    }
    min_eigenvector_ = v;
    sigma_min_sq = v.dot(jjt * v);
  }
  const double sigma_min = std::sqrt(std::max(0.0, sigma_min_sq));
  out.dls_active = sigma_min < options_.dls_epsilon;
  if (out.dls_active) {
    const double lambda_max = MaxEigenvalue(a);
    const double ratio = sigma_min / options_.dls_epsilon;
    a.diagonal().array() += options_.dls_rho_max_ratio * lambda_max * (1.0 - ratio * ratio);
  }
  TaskMat a_inverse;
  if (!InverseSpd(a, a_inverse)) {
    a_inverse = SymmetricPseudoInverse(a);
  }
  t.j_sharp = t.b_inv_jt * a_inverse;
}

template <int M>
void NullSpaceComplianceLaw::NullSpace(const LawInput& in, LawTerms<M>& t, ControllerOutput& out) {
  const Vector7& q = in.q;
  const Vector7& dq = in.dq;
  const Reference& reference = in.reference;
  const ModelData& data = in.model;
  using TaskMat = typename LawTerms<M>::TaskMat;
  using Coupling = typename LawTerms<M>::Coupling;
  using Basis = typename LawTerms<M>::Basis;
  using BasisInverse = typename LawTerms<M>::BasisInverse;
  using NullMat = typename LawTerms<M>::NullMat;
  using NullVec = typename LawTerms<M>::NullVec;
  const ControllerGains& gains = options_.gains;
  // Null space (13) on the partition basis Z (docs/CONTROLLER.md 6.3), analytic derivatives.
  const Matrix7& b = data.mass_matrix;
  TaskMat ja(m_, m_);
  Coupling jb(m_, r_);
  for (int c = 0; c < m_; ++c) ja.col(c) = t.j.col(permutation_[c]);
  for (int c = 0; c < r_; ++c) jb.col(c) = t.j.col(permutation_[m_ + c]);
  const Eigen::PartialPivLU<TaskMat> ja_lu(ja);
  const Coupling x = SolveColumns(ja_lu, jb);
  Basis& z = t.z;
  z = Basis::Zero(kDof, r_);
  for (int c = 0; c < m_; ++c) z.row(permutation_[c]) = -x.row(c);
  for (int c = 0; c < r_; ++c) z(permutation_[m_ + c], c) = 1.0;
  const Coupling xd = SolveColumns(ja_lu, Coupling(t.j_dot * z));
  Basis z_dot = Basis::Zero(kDof, r_);
  for (int c = 0; c < m_; ++c) z_dot.row(permutation_[c]) = -xd.row(c);

  const Basis bz = b * z;
  const NullMat lambda_matrix = z.transpose() * bz;
  NullMat lambda_inverse;
  if (!InverseSpd(lambda_matrix, lambda_inverse)) {
    lambda_inverse = SymmetricPseudoInverse(lambda_matrix);
  }
  const BasisInverse z_sharp = lambda_inverse * bz.transpose();
  const Matrix7 b_dot = data.coriolis_matrix + data.coriolis_matrix.transpose();
  const NullMat lambda_dot =
      z_dot.transpose() * bz + z.transpose() * b_dot * z + bz.transpose() * z_dot;
  t.z_sharp_dot =
      lambda_inverse * (z_dot.transpose() * b + z.transpose() * b_dot - lambda_dot * z_sharp);
  const BasisInverse& z_sharp_dot = t.z_sharp_dot;
  const NullMat mu = z.transpose() * (data.coriolis_matrix * z + b * z_dot);

  const NullVec lambda = z_sharp * dq;
  const NullVec lambda_d = z_sharp * reference.dq;
  const NullVec dlambda_d = z_sharp_dot * reference.dq + z_sharp * reference.ddq;
  const NullVec e_lambda = lambda_d - lambda;
  const Vector7 e_q = reference.q - q;
  const Vector7 de_q = reference.dq - dq;
  out.lambda_error = e_lambda;
  NullMat mu_d = mu;
  mu_d.diagonal().array() += gains.dlambda;
  t.u_lambda = dlambda_d + lambda_inverse * (mu_d * e_lambda +
                                             z.transpose() * (gains.kq * e_q + gains.dq * de_q +
                                                              NullSpaceGuard(in, de_q)));

  // The null-space quantities stay readable for the tests.
  z_ = z;
  z_sharp_ = z_sharp;
  terms_.z_dot = z_dot;
  terms_.z_sharp_dot = z_sharp_dot;
  terms_.lambda_matrix = lambda_matrix;
  terms_.lambda_dot = lambda_dot;
  terms_.mu = mu;
  terms_.j_sharp = t.j_sharp;
}

template <int M>
void NullSpaceComplianceLaw::ComputeLaw(const LawInput& in, ControllerOutput& out) {
  LawTerms<M> t;
  TaskKinematics(in.model, t);
  TaskErrors(in, t, out);
  Observer(in, t);
  out.gamma = t.gamma;
  TaskInverse(in, t, out);
  NullSpace(in, t, out);
  const ModelData& data = in.model;
  const Vector7 u_q =
      t.j_sharp * (t.u_v - t.j_dot * in.dq) + t.z * (t.u_lambda - t.z_sharp_dot * in.dq);
  out.tau = data.mass_matrix * u_q + data.coriolis_torque + data.gravity_torque;
  beta_now_ = t.beta;
  w_now_ = t.w;
  gamma_now_ = t.gamma;
}

}  // namespace hrisim::control
