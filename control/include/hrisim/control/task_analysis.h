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

}  // namespace hrisim::control
