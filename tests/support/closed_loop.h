// A closed loop of the controller and the model's own dynamics (the ideal plant) for controller
// tests: torque held over each control period, RK4 substeps, an external torque from the test.
#pragma once

#include <functional>
#include <vector>

#include "hrisim/control/controller.h"
#include "hrisim/control/joint_trajectory.h"
#include "hrisim/control/planner.h"
#include "hrisim/control/robot_model.h"

namespace hrisim::testing {

/// tau_ext (paper sign: B ddq + C dq + g = tau - tau_ext) at time t and configuration q.
using ExternalTorque =
    std::function<control::Vector7(double t, const control::Vector7& q, control::ModelData& data)>;

/// The recorded history of one closed-loop run, one entry per control tick.
struct LoopHistory {
  std::vector<double> t;
  std::vector<control::ControllerOutput> out;
  std::vector<control::Vector7> q, dq, tau_ext;
  /// Index of the first tick at or after time t.
  std::size_t Index(double time) const {
    std::size_t i = 0;
    while (i < t.size() && t[i] < time - 1e-12) ++i;
    return i;
  }
};

/// Runs the controller against the ideal plant from (q_start, 0) for `duration` seconds.
inline LoopHistory RunClosedLoop(const control::RobotModel& plant_model,
                                 control::Controller& controller,
                                 const control::PoseTrajectory& trajectory,
                                 const control::JointTrajectory& joints,
                                 const control::Vector7& q_start, double duration,
                                 const ExternalTorque& tau_ext = nullptr, int substeps = 2) {
  using control::Vector7;
  LoopHistory history;
  control::ModelData plant_data, ext_data;
  Vector7 q = q_start, dq = Vector7::Zero();
  controller.Reset(q, dq);
  const double dt = controller.options().period;
  const int ticks = static_cast<int>(duration / dt + 0.5);
  control::Reference reference;
  for (int k = 0; k <= ticks; ++k) {
    const double t = k * dt;
    reference.pose = trajectory.Evaluate(t);
    joints.Evaluate(t, reference.q, reference.dq, reference.ddq);
    const control::ControllerOutput& out = controller.Update(q, dq, reference);
    const Vector7 tau = out.tau;
    history.t.push_back(t);
    history.out.push_back(out);
    history.q.push_back(q);
    history.dq.push_back(dq);
    history.tau_ext.push_back(tau_ext ? tau_ext(t, q, ext_data) : Vector7::Zero());
    if (k == ticks) break;
    const double h = dt / substeps;
    for (int s = 0; s < substeps; ++s) {
      const Vector7 external = tau_ext ? tau_ext(t + s * h, q, ext_data) : Vector7::Zero();
      control::IntegrateRk4(plant_model, plant_data, q, dq, tau - external, h);
    }
  }
  return history;
}

}  // namespace hrisim::testing
