#include "task_rows.h"

namespace hrisim::control {

TaskJacobian SelectRows(const Matrix6x7& full, const std::vector<int>& rows) {
  TaskJacobian out(static_cast<int>(rows.size()), kDof);
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<int>(i)) = full.row(rows[i]);
  return out;
}

TaskVector StiffnessDiagonal(const ControllerGains& gains, const std::vector<int>& rows) {
  TaskVector k(static_cast<int>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    k[static_cast<int>(i)] = rows[i] < 3 ? gains.kp[rows[i]] : gains.ko;
  }
  return k;
}

TaskVector DampingDiagonal(const ControllerGains& gains, const std::vector<int>& rows) {
  if (gains.dv.size() == static_cast<int>(rows.size())) return gains.dv;
  TaskVector d(static_cast<int>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) d[static_cast<int>(i)] = rows[i] < 3 ? 20.0 : 10.0;
  return d;
}

}  // namespace hrisim::control
