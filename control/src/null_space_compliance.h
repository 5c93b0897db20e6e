// The paper's law (docs/CONTROLLER.md section 5, with the corrections of its section 2):
// task-space inverse dynamics with the corrected unit-quaternion orientation error, a momentum
// observer of the external joint torques, and null-space compliance on a partition basis Z.
#pragma once

#include <array>
#include <vector>

#include "hrisim/control/controller.h"

namespace hrisim::control {

/// The paper's law, registered as "null_space_compliance".
class NullSpaceComplianceLaw final : public ControlLaw {
 public:
  /// Checks the gains and the free joints of `options` (resolved); keeps `model` by reference.
  NullSpaceComplianceLaw(const RobotModel& model, const ControllerOptions& options);

  std::string_view name() const noexcept override { return "null_space_compliance"; }
  void Reset(const Vector7& q0, const Vector7& dq0) noexcept override;
  void Compute(const LawInput& input, ControllerOutput& out) noexcept override;
  void Applied(const Vector7& tau) noexcept override;
  bool has_observer() const noexcept override { return true; }

  /// Z (7 x r) and Z^# (r x 7) of the last Compute.
  const Eigen::Matrix<double, kDof, Eigen::Dynamic, 0, kDof, kDof>& null_space_basis() const {
    return z_;
  }
  const Eigen::Matrix<double, Eigen::Dynamic, kDof, 0, kDof, kDof>& null_space_inverse() const {
    return z_sharp_;
  }
  const NullSpaceTerms& null_space_terms() const { return terms_; }

 private:
  // The law with the task size M fixed at compile time (Eigen::Dynamic: any m), in the stages of
  // docs/CONTROLLER.md 6.1, which fill the tick's LawTerms in order.
  template <int M>
  struct LawTerms;
  template <int M>
  void ComputeLaw(const LawInput& in, ControllerOutput& out);
  // The selected rows of J and dJ/dt (world, or tool frame for the angular rows).
  template <int M>
  void TaskKinematics(const ModelData& data, LawTerms<M>& t) const;
  // Pose and velocity errors on the task rows, and the task energy.
  template <int M>
  void TaskErrors(const LawInput& in, LawTerms<M>& t, ControllerOutput& out) const;
  // The momentum observer's gamma (trapezoidal rule).
  template <int M>
  void Observer(const LawInput& in, LawTerms<M>& t);
  // The task-space law (9) and the dynamically consistent inverse, damped near singularities.
  template <int M>
  void TaskInverse(const LawInput& in, LawTerms<M>& t, ControllerOutput& out);
  // The null-space law (13) on the partition basis.
  template <int M>
  void NullSpace(const LawInput& in, LawTerms<M>& t, ControllerOutput& out);
  // The guard torque of NullSpaceGuardOptions at the measured state.
  Vector7 NullSpaceGuard(const LawInput& in, const Vector7& de_q) const;

  const RobotModel& model_;
  ControllerOptions options_;
  std::vector<int> rows_;
  int m_ = 0, r_ = 0;
  std::array<int, kDof> permutation_{};  // non-free joints first, then the free ones
  Eigen::Matrix<double, kDof, Eigen::Dynamic, 0, kDof, kDof> z_;
  Eigen::Matrix<double, Eigen::Dynamic, kDof, 0, kDof, kDof> z_sharp_;
  NullSpaceTerms terms_;
  ModelData reset_data_;  // B(q0) at Reset
  // observer state (docs/CONTROLLER.md 6.2, trapezoidal)
  bool started_ = false;
  Vector7 momentum0_, integral_i_, integral_e_, beta_prev_, w_prev_, gamma_prev_, tau_prev_;
  Vector7 beta_now_, w_now_, gamma_now_;  // this tick's, kept by Applied
  TaskVector min_eigenvector_;            // of J J^T, warm start of the inverse iteration
};

}  // namespace hrisim::control
