// The classical baselines (docs/CONTROLLERS.md): Cartesian impedance with a null-space joint
// stiffness (Ott, Cartesian Impedance Control of Redundant and Flexible-Joint Robots, 2008, ch. 3;
// the law of franka_ros's cartesian_impedance_example_controller) and joint impedance (a joint PD
// about q_d with gravity and Coriolis compensation).
#pragma once

#include <vector>

#include "hrisim/control/controller.h"

namespace hrisim::control {

/// tau = J^T (K e + D e_v) + (I - J^T J^T#) (K_n (q_d - q) + D_n (dq_d - dq)) + C dq + g on the
/// task rows, e = x_d - x (position; the quaternion error's vector part for the orientation),
/// e_v = v_d - J dq, J^T# = Lambda J B^-1 the dynamically consistent inverse.
class CartesianImpedanceLaw final : public ControlLaw {
 public:
  /// Checks the gains (finite, >= 0); keeps `model` by reference.
  CartesianImpedanceLaw(const RobotModel& model, const ControllerOptions& options);
  std::string_view name() const noexcept override { return "cartesian_impedance"; }
  void Reset(const Vector7& q0, const Vector7& dq0) noexcept override;
  void Compute(const LawInput& input, ControllerOutput& out) noexcept override;

 private:
  ControllerOptions options_;
  std::vector<int> rows_;
  TaskVector stiffness_, damping_;  // per task row
};

/// tau = K (q_d - q) + D (dq_d - dq) + C dq + g.
class JointImpedanceLaw final : public ControlLaw {
 public:
  /// Checks the gains (finite, >= 0).
  JointImpedanceLaw(const RobotModel& model, const ControllerOptions& options);
  std::string_view name() const noexcept override { return "joint_impedance"; }
  void Reset(const Vector7& q0, const Vector7& dq0) noexcept override;
  void Compute(const LawInput& input, ControllerOutput& out) noexcept override;

 private:
  JointImpedanceGains gains_;
};

}  // namespace hrisim::control
