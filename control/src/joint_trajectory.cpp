#include "hrisim/control/joint_trajectory.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "clik_damping.h"
#include "tip_jacobian.h"

namespace hrisim::control {

TaskVector TaskError(const RobotModel& model, ModelData& data, const TaskSelection& task,
                     const Vector7& q, const PoseReference& reference) {
  ForwardKinematics(model, data, q);
  Eigen::Quaterniond e(
      Eigen::Matrix3d(reference.rotation * data.tip_pose_world.linear().transpose()));
  if (e.w() < 0.0) e.coeffs() *= -1.0;
  Vector6 full;
  full << reference.position - data.tip_pose_world.translation(), e.vec();
  // The rows of task.row_indices(), in its order, without building the list (an online CLIK
  // step runs in a live session's tick, which allocates nothing).
  TaskVector out(task.rows());
  int k = 0;
  for (int i = 0; i < 3; ++i) {
    if (task.position[i]) out[k++] = full[i];
  }
  if (task.orientation) {
    for (int i = 3; i < 6; ++i) out[k++] = full[i];
  }
  return out;
}

namespace {

using detail::TaskMatrix;

// CLIK right-hand side: dq = J^+ (v_d + K_c e_t), with a damped pseudo-inverse near singularities.
Vector7 ClikVelocity(const RobotModel& model, ModelData& data, const TaskSelection& task,
                     const std::vector<int>& rows, const Vector7& q, const PoseReference& ref,
                     const ClikOptions& options, double* residual) {
  const TaskVector e_t = TaskError(model, data, task, q, ref);  // the frames of q in data
  if (residual != nullptr) *residual = e_t.cwiseAbs().maxCoeff();
  const Matrix6x7& full = detail::TipJacobianFromFrames(data);
  TaskJacobian j(static_cast<int>(rows.size()), kDof);
  Vector6 twist;
  twist << ref.velocity, ref.angular_velocity;
  TaskVector v_d(static_cast<int>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    j.row(static_cast<int>(i)) = full.row(rows[i]);
    v_d[static_cast<int>(i)] = twist[rows[i]];
  }
  TaskMatrix jjt = j * j.transpose();
  Eigen::LLT<TaskMatrix> llt;
  detail::FactorDamped(jjt, options.singular_epsilon, llt);
  Vector7 dq = j.transpose() * llt.solve(v_d + options.gain * e_t);
  // Null-space joint-limit avoidance, active only near the limits.
  Vector7 away = Vector7::Zero();
  for (int i = 0; i < kDof; ++i) {
    const JointLimits& lim = model.joints()[i].limits;
    const double middle = 0.5 * (lim.upper + lim.lower), half = 0.5 * (lim.upper - lim.lower);
    const double excess = std::abs(q[i] - middle) - options.limit_zone * half;
    if (excess > 0.0) away[i] = -options.limit_gain * std::copysign(excess, q[i] - middle);
  }
  if (away.squaredNorm() > 0.0) dq += away - j.transpose() * llt.solve(j * away);
  return dq;
}

std::string FormatNumber(double value, int precision = 3) {
  std::ostringstream out;
  out << std::setprecision(precision) << value;
  return out.str();
}

std::string FormatPoint(const Eigen::Vector3d& p) {
  return "(" + FormatNumber(p.x()) + ", " + FormatNumber(p.y()) + ", " + FormatNumber(p.z()) +
         ") m";
}

// The farthest tool target of the trajectory sampled every `step` s over [0, duration], when it
// lies beyond the arm's reach from the shoulder (joint 2; the reach is shoulder to tip with the arm
// stretched at q = 0), in plain words; "" when every target is within reach.
std::string BeyondReach(const RobotModel& model, const PoseTrajectory& trajectory, double duration,
                        double step) {
  const ArmReach arm = ComputeArmReach(model);
  const Eigen::Vector3d& shoulder = arm.shoulder;
  const double reach = arm.radius;
  double farthest = 0.0, when = 0.0;
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  const int steps = static_cast<int>(std::ceil(duration / step - 1e-9));
  for (int k = 0; k <= steps; ++k) {
    const double t = std::min(k * step, duration);
    const Eigen::Vector3d p = trajectory.Evaluate(t).position;
    const double distance = (p - shoulder).norm();
    if (distance > farthest) {
      farthest = distance;
      when = t;
      where = p;
    }
  }
  if (farthest <= reach) return "";
  return "the tool target " + FormatPoint(where) + " at t = " + FormatNumber(when) + " s is " +
         FormatNumber(farthest) + " m from the shoulder (joint 2); the arm reaches " +
         FormatNumber(reach) + " m";
}

}  // namespace

double detail::FactorDamped(TaskMatrix& jjt, double eps, Eigen::LLT<TaskMatrix>& llt) {
  llt.compute(jjt);
  // J J^T = L L^T, so lambda_min = sigma_min(L)^2 >= 1 / ||L^-1||_F^2, from the factor: above
  // eps^2 (with a margin far beyond rounding) the eigenvalues are not needed; else they decide.
  if (llt.info() == Eigen::Success) {
    const TaskMatrix inverse_factor =
        llt.matrixL().solve(TaskMatrix::Identity(jjt.rows(), jjt.cols()));
    const double bound = 1.0 / inverse_factor.squaredNorm();
    if (std::isfinite(bound) && bound > (1.0 + 1e-6) * eps * eps) return 0.0;
  }
  const double lambda_min =
      Eigen::SelfAdjointEigenSolver<TaskMatrix>(jjt, Eigen::EigenvaluesOnly).eigenvalues()[0];
  if (!(lambda_min < eps * eps)) return 0.0;
  const double shift = eps * eps - lambda_min;
  jjt.diagonal().array() += shift;
  llt.compute(jjt);
  return shift;
}

JointTrajectory JointTrajectory::Generate(const RobotModel& model, const TaskSelection& task,
                                          const PoseTrajectory& trajectory, const Vector7& q0,
                                          double duration, const ClikOptions& options) {
  if (!(duration > 0.0) || !(options.step > 0.0)) {
    throw PlannerError("IK: duration and step must be > 0");
  }
  if (const std::string far = BeyondReach(model, trajectory, duration, options.step);
      !far.empty()) {
    throw PlannerError("trajectory out of reach: " + far);
  }
  const std::vector<int> rows = task.row_indices();
  ModelData data;
  JointTrajectory table;
  table.step_ = options.step;
  const int steps = static_cast<int>(std::ceil(duration / options.step - 1e-9));
  table.q_.reserve(steps + 1);
  table.dq_.reserve(steps + 1);
  const Vector7 lower = model.lower_limits(), upper = model.upper_limits();
  Vector7 q = q0;
  const double h = options.step;
  for (int k = 0; k <= steps; ++k) {
    const double t = k * h;
    double residual = 0.0;
    const Vector7 k1 =
        ClikVelocity(model, data, task, rows, q, trajectory.Evaluate(t), options, &residual);
    table.max_residual_ = std::max(table.max_residual_, residual);
    if (residual > options.max_residual || !q.allFinite()) {
      throw PlannerError("trajectory out of reach at t = " + FormatNumber(t) +
                         " s: the inverse kinematics cannot hold the tool on " +
                         FormatPoint(trajectory.Evaluate(t).position) + ": a task error of " +
                         FormatNumber(residual) + " remains (limit " +
                         FormatNumber(options.max_residual) + ", m or rad)");
    }
    for (int i = 0; i < kDof; ++i) {
      if (q[i] < lower[i] || q[i] > upper[i]) {
        std::ostringstream msg;
        msg << "trajectory out of reach at t = " << t << " s: q_d of " << model.joints()[i].name
            << " = " << q[i] << " rad leaves its limits [" << lower[i] << ", " << upper[i] << "]";
        throw PlannerError(msg.str());
      }
    }
    table.q_.push_back(q);
    table.dq_.push_back(k1);
    if (k == steps) break;
    const PoseReference mid = trajectory.Evaluate(t + 0.5 * h);
    const Vector7 k2 =
        ClikVelocity(model, data, task, rows, q + 0.5 * h * k1, mid, options, nullptr);
    const Vector7 k3 =
        ClikVelocity(model, data, task, rows, q + 0.5 * h * k2, mid, options, nullptr);
    const Vector7 k4 = ClikVelocity(model, data, task, rows, q + h * k3, trajectory.Evaluate(t + h),
                                    options, nullptr);
    q += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  // ddq_d by central differences of dq_d (one-sided at the ends).
  const std::size_t n = table.dq_.size();
  table.ddq_.assign(n, Vector7::Zero());
  for (std::size_t k = 0; k < n; ++k) {
    if (n < 2) break;
    const std::size_t lo = k == 0 ? 0 : k - 1;
    const std::size_t hi = k + 1 < n ? k + 1 : n - 1;
    table.ddq_[k] = (table.dq_[hi] - table.dq_[lo]) / (h * static_cast<double>(hi - lo));
  }
  return table;
}

void JointTrajectory::Evaluate(double t, Vector7& q, Vector7& dq, Vector7& ddq) const {
  const std::size_t n = q_.size();
  if (t <= 0.0 || n < 2) {
    q = q_.front();
    dq = dq_.front();
    ddq = ddq_.front();
    return;
  }
  const double position = t / step_;
  if (position >= static_cast<double>(n - 1)) {
    q = q_.back();
    dq = dq_.back();
    ddq = ddq_.back();
    return;
  }
  const std::size_t k = static_cast<std::size_t>(position);
  const double s = position - static_cast<double>(k);
  const double h = step_;
  // cubic Hermite on (q, dq) over [t_k, t_k+1]
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;
  q = h00 * q_[k] + h10 * h * dq_[k] + h01 * q_[k + 1] + h11 * h * dq_[k + 1];
  dq = (d00 * q_[k] + d01 * q_[k + 1]) / h + d10 * dq_[k] + d11 * dq_[k + 1];
  ddq = (1.0 - s) * ddq_[k] + s * ddq_[k + 1];
}

std::vector<Vector7> JointTrajectory::Sample(double spacing) const {
  std::vector<Vector7> samples;
  const std::size_t stride = std::max<std::size_t>(1, static_cast<std::size_t>(spacing / step_));
  for (std::size_t k = 0; k < q_.size(); k += stride) samples.push_back(q_[k]);
  if (!q_.empty()) samples.push_back(q_.back());
  return samples;
}

ArmReach ComputeArmReach(const RobotModel& model) {
  ModelData data;
  ForwardKinematics(model, data, Vector7::Zero());
  ArmReach arm;
  arm.shoulder = data.link_pose_world[1].translation();
  arm.radius = (data.tip_pose_world.translation() - arm.shoulder).norm();
  const Eigen::Vector3d wrist = data.link_pose_world[5].translation();
  arm.wrist_radius = (wrist - arm.shoulder).norm();
  arm.wrist_in_tool =
      data.tip_pose_world.linear().transpose() * (wrist - data.tip_pose_world.translation());
  return arm;
}

OnlineClik::OnlineClik(const RobotModel& model, const Vector7& q0, const ClikOptions& options)
    : model_(model), options_(options), q_(q0) {
  full_pose_.position = {true, true, true};
  full_pose_.orientation = true;
  rows_ = full_pose_.row_indices();
}

void OnlineClik::Step(const PoseReference& reference, double dt) {
  if (!(dt > 0.0)) return;
  // Explicit Euler on the CLIK law: the gain K_c = 50 1/s against a 2 ms step is well inside its
  // stability bound (K_c dt = 0.1 < 2), and the error it leaves is corrected the next tick.
  const Vector7 dq =
      ClikVelocity(model_, data_, full_pose_, rows_, q_, reference, options_, &residual_);
  q_ += dt * dq;
  ddq_ = (dq - dq_) / dt;
  dq_ = dq;
}

}  // namespace hrisim::control
