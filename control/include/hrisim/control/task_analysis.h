// Offline analysis of a task along a joint path: which joints to leave free (the partition basis
// Z) and which observer gain K_gamma keeps the task/observer loop fast enough.
#pragma once

#include <vector>

#include "hrisim/control/controller.h"
#include "hrisim/control/robot_model.h"

namespace hrisim::control {

/// Picks r = 7 - m free joints maximising the smallest sigma_min(J_a) over the sampled path q_d(t).
std::vector<int> ChooseFreeJoints(const RobotModel& model, const TaskSelection& task,
                                  const std::vector<Vector7>& path);

/// Slowest decay rate (1/s) of the linearised task/observer loop (docs/CONTROLLER.md 6.5) at q.
double SlowestTaskRate(const RobotModel& model, const TaskSelection& task,
                       const ControllerGains& gains, const Vector7& q);

/// Smallest K_gamma from 1e2, 1e3, ..., 1e9 whose slowest rate (1/s) at every q of `path` is >=
/// min_rate; the default 4.5 is 90 % of the orientation loop's own D_o / 2 = 5 1/s.
double ChooseKgamma(const RobotModel& model, const TaskSelection& task, ControllerGains gains,
                    const std::vector<Vector7>& path, double min_rate = 4.5);

/// Gains of the two baselines with the closed-loop bandwidth of the paper's `gains` at q0 (the
/// fair tuning of docs/CONTROLLERS.md): per world axis K = Kp Lambda_ii and D = Dv Lambda_ii
/// (Lambda = (J B^-1 J^T)^-1 of the whole tool pose; angular: Ko and the mean angular Dv times the
/// mean angular Lambda_ii); K_n = K_q, D_n = D_q + D_lambda; per joint K = mean(Kp) B_jj and
/// D = mean position Dv B_jj. Rows outside the task take the default Dv (20, 10).
struct MatchedImpedanceGains {
  CartesianImpedanceGains cartesian;
  JointImpedanceGains joint;
};
MatchedImpedanceGains MatchImpedanceGains(const RobotModel& model, const TaskSelection& task,
                                          const ControllerGains& gains, const Vector7& q0);

}  // namespace hrisim::control
