#include "symmetric_eigen.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace hrisim::control {

SmallVector MinEigenvector(const SmallSymmetric& a) {
  const Eigen::SelfAdjointEigenSolver<SmallSymmetric> solver(a);
  return solver.eigenvectors().col(0);  // eigenvalues in increasing order
}

double MaxEigenvalue(const SmallSymmetric& a) {
  const Eigen::SelfAdjointEigenSolver<SmallSymmetric> solver(a, Eigen::EigenvaluesOnly);
  return solver.eigenvalues()[a.rows() - 1];
}

SmallSymmetric SymmetricPseudoInverse(const SmallSymmetric& a) {
  const int n = static_cast<int>(a.rows());
  const Eigen::SelfAdjointEigenSolver<SmallSymmetric> solver(a);
  const SmallVector& values = solver.eigenvalues();
  const double largest = n > 0 ? values.cwiseAbs().maxCoeff() : 0.0;
  const double tolerance = n * std::numeric_limits<double>::epsilon() * largest;
  SmallVector inverse_values(n);
  for (int i = 0; i < n; ++i) {
    inverse_values[i] = std::abs(values[i]) > tolerance ? 1.0 / values[i] : 0.0;
  }
  const SmallSymmetric& v = solver.eigenvectors();
  return v * inverse_values.asDiagonal() * v.transpose();
}

}  // namespace hrisim::control
