// Offline task analysis: free-joint choice and the K_gamma search (docs/CONTROLLER.md 6.3, 6.5).
#include "hrisim/control/task_analysis.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <bit>
#include <limits>

#include "task_rows.h"

namespace hrisim::control {
namespace {

using TaskMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTaskRows, kMaxTaskRows>;

}  // namespace

std::vector<int> ChooseFreeJoints(const RobotModel& model, const TaskSelection& task,
                                  const std::vector<Vector7>& path) {
  const std::vector<int> rows = task.row_indices();
  const int m = static_cast<int>(rows.size());
  const int r = kDof - m;
  ModelData data;
  std::vector<TaskJacobian> jacobians;
  for (const Vector7& q : path)
    jacobians.push_back(SelectRows(ComputeTipJacobian(model, data, q), rows));
  double best = -1.0;
  std::vector<int> best_free;
  for (unsigned mask = 0; mask < (1u << kDof); ++mask) {
    if (std::popcount(mask) != r) continue;
    double worst = std::numeric_limits<double>::infinity();
    for (const TaskJacobian& j : jacobians) {
      TaskMatrix ja(m, m);
      int c = 0;
      for (int col = 0; col < kDof; ++col) {
        if (!(mask & (1u << col))) ja.col(c++) = j.col(col);
      }
      const double sigma = Eigen::JacobiSVD<TaskMatrix>(ja).singularValues()[m - 1];
      worst = std::min(worst, sigma);
      if (worst <= best) break;  // this choice cannot beat the best one any more
    }
    if (worst > best) {
      best = worst;
      best_free.clear();
      for (int col = 0; col < kDof; ++col) {
        if (mask & (1u << col)) best_free.push_back(col);
      }
    }
  }
  return best_free;
}

double SlowestTaskRate(const RobotModel& model, const TaskSelection& task,
                       const ControllerGains& gains, const Vector7& q) {
  const std::vector<int> rows = task.row_indices();
  const int m = static_cast<int>(rows.size());
  ModelData data;
  const TaskJacobian j = SelectRows(ComputeTipJacobian(model, data, q), rows);
  ComputeMassMatrix(model, data, q);
  const Eigen::LLT<Matrix7> llt(data.mass_matrix);
  const Eigen::MatrixXd b_inv_jt = llt.solve(Eigen::MatrixXd(j.transpose()));
  const TaskVector kv = StiffnessDiagonal(gains, rows);
  const TaskVector dv = DampingDiagonal(gains, rows);
  const int n = 2 * m + kDof;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < m; ++i) {
    a(i, m + i) = rows[i] < 3 ? 1.0 : 0.5;  // H
    a(m + i, i) = -kv[i];
    a(m + i, m + i) = -dv[i];
  }
  a.block(m, 2 * m, m, kDof) = b_inv_jt.transpose();
  a.block(2 * m, m, kDof, m) = -b_inv_jt / gains.kgamma;
  a.block(2 * m, 2 * m, kDof, kDof) = -gains.ki * Eigen::MatrixXd::Identity(kDof, kDof);
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
  double slowest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) slowest = std::min(slowest, -eig[i].real());
  return slowest;
}

double ChooseKgamma(const RobotModel& model, const TaskSelection& task, ControllerGains gains,
                    const std::vector<Vector7>& path, double min_rate) {
  for (double k = 1e2; k <= 1e9 * 1.0001; k *= 10.0) {
    gains.kgamma = k;
    bool ok = true;
    for (const Vector7& q : path) {
      if (SlowestTaskRate(model, task, gains, q) < min_rate) {
        ok = false;
        break;
      }
    }
    if (ok) return k;
  }
  return 1e9;
}

MatchedImpedanceGains MatchImpedanceGains(const RobotModel& model, const TaskSelection& task,
                                          const ControllerGains& gains, const Vector7& q0) {
  ModelData data;
  ComputeTipJacobian(model, data, q0);
  ComputeMassMatrix(model, data, q0);
  const Matrix6x7 j = data.tip_jacobian;
  const Eigen::Matrix<double, 6, 6> a = j * data.mass_matrix.llt().solve(j.transpose());
  const Vector6 lambda = a.inverse().diagonal();
  // Dv of every twist row: the gains' own on the task rows, the defaults elsewhere.
  Vector6 dv;
  dv << 20.0, 20.0, 20.0, 10.0, 10.0, 10.0;
  const std::vector<int> rows = task.row_indices();
  const TaskVector task_dv = DampingDiagonal(gains, rows);
  for (std::size_t i = 0; i < rows.size(); ++i) dv[rows[i]] = task_dv[static_cast<int>(i)];
  MatchedImpedanceGains out;
  for (int i = 0; i < 3; ++i) {
    out.cartesian.stiffness[i] = gains.kp[i] * lambda[i];
    out.cartesian.damping[i] = dv[i] * lambda[i];
  }
  const double angular_lambda = lambda.tail<3>().mean();
  out.cartesian.rotational_stiffness = gains.ko * angular_lambda;
  out.cartesian.rotational_damping = dv.tail<3>().mean() * angular_lambda;
  out.cartesian.null_stiffness = gains.kq;
  out.cartesian.null_damping = gains.dq + gains.dlambda;
  const Vector7 b = data.mass_matrix.diagonal();
  out.joint.stiffness = gains.kp.mean() * b;
  out.joint.damping = dv.head<3>().mean() * b;
  return out;
}

}  // namespace hrisim::control
