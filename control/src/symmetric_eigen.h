// Eigen-decompositions of small symmetric matrices (n <= 7) behind plain functions: one compiled
// instance for every task size, out of the templated control law.
#pragma once

#include <Eigen/Core>

#include "hrisim/control/robot_model.h"

namespace hrisim::control {

/// A symmetric matrix of any size up to 7 x 7, stored without heap allocation.
using SmallSymmetric = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kDof, kDof>;
/// A vector of any size up to 7, stored without heap allocation.
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kDof, 1>;

/// Unit eigenvector of the smallest eigenvalue of the symmetric matrix a.
SmallVector MinEigenvector(const SmallSymmetric& a);

/// Largest eigenvalue of the symmetric matrix a.
double MaxEigenvalue(const SmallSymmetric& a);

/// Moore-Penrose pseudo-inverse of the symmetric matrix a: eigenvalues below n * eps * |lambda|max
/// count as zero.
SmallSymmetric SymmetricPseudoInverse(const SmallSymmetric& a);

}  // namespace hrisim::control
