// The small symmetric eigen helpers of the control law against a second method: Eigen's
// complete orthogonal decomposition for the pseudo-inverse, the Penrose conditions, and the
// Rayleigh quotient for the extreme eigenpairs.
#include "symmetric_eigen.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <random>

namespace hrisim::control {
namespace {

// A random symmetric positive semi-definite n x n matrix of rank `rank`, eigenvalues in [0.1, 10].
SmallSymmetric RandomPsd(std::mt19937& rng, int n, int rank) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  SmallSymmetric a = SmallSymmetric::Zero(n, n);
  for (int k = 0; k < rank; ++k) {
    SmallVector v(n);
    for (int i = 0; i < n; ++i) v[i] = uniform(rng);
    v.normalize();
    a += (0.1 + 4.95 * (uniform(rng) + 1.0)) * v * v.transpose();
  }
  return a;
}

TEST(SymmetricEigen, PseudoInverseMatchesCompleteOrthogonalDecomposition) {
  std::mt19937 rng(7);
  for (int n = 1; n <= kDof; ++n) {
    for (int rank = 0; rank <= n; ++rank) {
      const SmallSymmetric a = RandomPsd(rng, n, rank);
      const SmallSymmetric pinv = SymmetricPseudoInverse(a);
      const Eigen::MatrixXd reference =
          Eigen::MatrixXd(a).completeOrthogonalDecomposition().pseudoInverse();
      SCOPED_TRACE(testing::Message() << "n " << n << " rank " << rank);
      // Rank-deficient sums of unit outer products have condition numbers up to about 1e3 on
      // their range, so 1e-9 leaves six orders of magnitude over double rounding.
      EXPECT_LT((pinv - reference).norm(), 1e-9 * (1.0 + reference.norm()));
      EXPECT_LT((a * pinv * a - a).norm(), 1e-10 * (1.0 + a.norm()));
      EXPECT_LT((pinv * a * pinv - pinv).norm(), 1e-9 * (1.0 + pinv.norm()));
      EXPECT_LT((a * pinv - (a * pinv).transpose()).norm(), 1e-10);
    }
  }
}

TEST(SymmetricEigen, FullRankPseudoInverseIsTheInverse) {
  std::mt19937 rng(11);
  const SmallSymmetric a = RandomPsd(rng, kDof, kDof) + SmallSymmetric::Identity(kDof, kDof);
  EXPECT_LT((SymmetricPseudoInverse(a) * a - SmallSymmetric::Identity(kDof, kDof)).norm(), 1e-12);
}

TEST(SymmetricEigen, ExtremeEigenpairsBoundTheRayleighQuotient) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int n = 1; n <= kDof; ++n) {
    const SmallSymmetric a = RandomPsd(rng, n, n);
    const SmallVector v = MinEigenvector(a);
    ASSERT_EQ(v.size(), n);
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    const double lambda_min = v.dot(a * v);
    EXPECT_LT((a * v - lambda_min * v).norm(), 1e-10);  // an eigenvector
    const double lambda_max = MaxEigenvalue(a);
    for (int trial = 0; trial < 200; ++trial) {  // every Rayleigh quotient lies between them
      SmallVector x(n);
      for (int i = 0; i < n; ++i) x[i] = uniform(rng);
      const double quotient = x.dot(a * x) / x.squaredNorm();
      EXPECT_GE(quotient, lambda_min - 1e-12);
      EXPECT_LE(quotient, lambda_max + 1e-12);
    }
    // lambda_max is an eigenvalue: a - lambda_max I is singular (a second method: the SVD).
    const Eigen::MatrixXd shifted =
        Eigen::MatrixXd(a) - lambda_max * Eigen::MatrixXd::Identity(n, n);
    EXPECT_LT(Eigen::JacobiSVD<Eigen::MatrixXd>(shifted).singularValues()[n - 1], 1e-10);
  }
}

}  // namespace
}  // namespace hrisim::control
