// The damped factor of CLIK's J J^T (internal to control/): the pseudo-inverse is damped only
// where sigma_min of J is below eps, decided from the Cholesky factor alone wherever a bound
// proves it is not (the eigen-solver runs only near a singularity).
#pragma once

#include <Eigen/Cholesky>

#include "hrisim/control/controller.h"

namespace hrisim::control::detail {

using TaskMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTaskRows, kMaxTaskRows>;

/// Factors `jjt` (J J^T, symmetric positive semi-definite) into `llt`, first adding
/// eps^2 - lambda_min to its diagonal when lambda_min < eps^2; returns what was added (0 when
/// nothing). The same result as deciding on the eigenvalues every time.
double FactorDamped(TaskMatrix& jjt, double eps, Eigen::LLT<TaskMatrix>& llt);

}  // namespace hrisim::control::detail
