// The selected task rows of the tip Jacobian and the task gains, shared by the control law and the
// offline task analysis.
#pragma once

#include <vector>

#include "hrisim/control/controller.h"

namespace hrisim::control {

/// The rows `rows` (0-2 position, 3-5 orientation) of a 6 x 7 Jacobian.
TaskJacobian SelectRows(const Matrix6x7& full, const std::vector<int>& rows);

/// Diagonal of K_v for the task rows: kp per position axis (1/s^2), ko per angular row.
TaskVector StiffnessDiagonal(const ControllerGains& gains, const std::vector<int>& rows);

/// Diagonal of D_v for the task rows (1/s): gains.dv when it has one entry per row, else 20 per
/// position row and 10 per angular row.
TaskVector DampingDiagonal(const ControllerGains& gains, const std::vector<int>& rows);

}  // namespace hrisim::control
