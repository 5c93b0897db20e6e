// CLIK's damping decision from the Cholesky factor's bound against the eigenvalues (a second
// method): over random Jacobians of 1 to 6 rows, well conditioned, with sigma_min a hair above
// and below eps, and rank-deficient, the shift is exactly the one the eigenvalues give, and the
// factor solves (J J^T + shift I) x = b.
#include "clik_damping.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

namespace hrisim::control::detail {
namespace {

// The shift as CLIK decided it before the bound: from the eigenvalues every time.
double ShiftFromEigenvalues(const TaskMatrix& jjt, double eps) {
  const double lambda_min =
      Eigen::SelfAdjointEigenSolver<TaskMatrix>(jjt, Eigen::EigenvaluesOnly).eigenvalues()[0];
  return lambda_min < eps * eps ? eps * eps - lambda_min : 0.0;
}

// A rows x 7 Jacobian with singular values `sigma` (rows of them) and random singular vectors.
TaskJacobian WithSingularValues(const Eigen::VectorXd& sigma, std::mt19937& rng) {
  const int rows = static_cast<int>(sigma.size());
  std::normal_distribution<double> normal;
  const auto random_orthogonal = [&](int n) {
    Eigen::MatrixXd a(n, n);
    for (int i = 0; i < a.size(); ++i) a.data()[i] = normal(rng);
    return Eigen::MatrixXd(Eigen::HouseholderQR<Eigen::MatrixXd>(a).householderQ());
  };
  const Eigen::MatrixXd u = random_orthogonal(rows), v = random_orthogonal(kDof);
  return TaskJacobian(u * sigma.asDiagonal() * v.leftCols(rows).transpose());
}

TEST(ClikDamping, TheBoundDecidesAsTheEigenvaluesDo) {
  constexpr double kEps = 0.02;  // ClikOptions::singular_epsilon
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(0.05, 1.5);
  int damped = 0, regular = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int rows = 1 + trial % kMaxTaskRows;
    Eigen::VectorXd sigma(rows);
    for (int i = 0; i < rows; ++i) sigma[i] = uniform(rng);
    switch (trial % 5) {
      case 1:
        sigma[rows - 1] = kEps * (1.0 + 1e-4);
        break;  // just above eps
      case 2:
        sigma[rows - 1] = kEps * (1.0 - 1e-4);
        break;  // just below
      case 3:
        sigma[rows - 1] = 0.0;
        break;  // rank-deficient
      case 4:
        sigma[rows - 1] = 1.5 * kEps;
        break;  // near, within the bound's slack
      default:
        break;  // well conditioned
    }
    const TaskJacobian j = WithSingularValues(sigma, rng);
    TaskMatrix jjt = j * j.transpose();
    const TaskMatrix original = jjt;
    const double expected = ShiftFromEigenvalues(original, kEps);
    Eigen::LLT<TaskMatrix> llt;
    const double shift = FactorDamped(jjt, kEps, llt);
    ASSERT_EQ(shift, expected) << "rows " << rows << ", sigma_min " << sigma[rows - 1];
    (shift > 0.0 ? damped : regular) += 1;
    // The factor is of the shifted matrix: it solves it to rounding.
    TaskMatrix shifted = original;
    shifted.diagonal().array() += shift;
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(rows, 1.0, 2.0);
    const Eigen::VectorXd x = llt.solve(b);
    EXPECT_LT((shifted * x - b).norm(), 1e-9 * b.norm() * (1.0 + shifted.norm() * x.norm()));
  }
  // Both branches were taken many times.
  EXPECT_GT(damped, 1000);
  EXPECT_GT(regular, 1000);
}

}  // namespace
}  // namespace hrisim::control::detail
