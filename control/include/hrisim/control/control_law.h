// The interface every joint-torque control law implements (the paper's, the classical baselines,
// a user's own): configured once, then one allocation-free Compute per control period. Reflexes,
// torque limits and saturation stay outside the law, in control::Controller, so that every law
// gets them. World frame, SI units.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hrisim/control/robot_model.h"

namespace hrisim::control {

struct ControllerOptions;
struct ControllerOutput;
struct Reference;

/// What a law sees at one control instant: the measured state, the reference and the controller
/// model's terms at the measured state (UpdateModel: B, C, g, tip pose, twist, J, dJ/dt).
struct LawInput {
  const Vector7& q;            ///< rad
  const Vector7& dq;           ///< rad/s
  const Reference& reference;  ///< desired tool pose and q_d
  const ModelData& model;      ///< the controller model at (q, dq)
  double period = 0.002;       ///< s
  /// p_d - p of the tool tip, m, world (every position row, whatever the task).
  const Eigen::Vector3d& position_error;
  /// The quaternion of R_d R^T (eta >= 0): its vector part, world, turns the tool towards R_d.
  const Eigen::Quaterniond& error_quaternion;
};

/// A joint-torque control law. One instance per run; Compute and Applied run on the control thread
/// and neither allocates nor throws.
class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  /// The law's registry name ("null_space_compliance", "cartesian_impedance", ...).
  virtual std::string_view name() const noexcept = 0;
  /// Starts a run at the measured (q0, dq0) rad, rad/s: zero integrators and observers.
  virtual void Reset(const Vector7& q0, const Vector7& dq0) noexcept = 0;
  /// The law's joint torque (N m, before the effort limits) into out.tau; a law may also fill its
  /// own diagnostics (gamma, task_velocity_error, lambda_error, task_energy, dls_active).
  virtual void Compute(const LawInput& input, ControllerOutput& out) noexcept = 0;
  /// The torque applied after the limits this tick (N m); laws with an observer integrate it.
  virtual void Applied(const Vector7& tau) noexcept { (void)tau; }
  /// True when out.gamma estimates -tau_ext (a momentum observer); false: gamma stays zero.
  virtual bool has_observer() const noexcept { return false; }
  /// The name of a fault that must stop the arm (the reflex the controller trips, for example
  /// "controller_timeout" when a law in another process stops answering); nullptr while healthy.
  /// Read after every Compute.
  virtual const char* fault() const noexcept { return nullptr; }
  /// The fault's measured value and the limit it crossed, for the reflex (the law's units: s of a
  /// wait, ticks of an age).
  virtual double fault_value() const noexcept { return 0.0; }
  virtual double fault_limit() const noexcept { return 0.0; }
};

/// Builds a law for `model` (kept by reference) from the controller's options; throws
/// std::invalid_argument naming a bad gain.
using ControlLawFactory = std::function<std::unique_ptr<ControlLaw>(
    const RobotModel& model, const ControllerOptions& options)>;

/// Laws by name. Holds the built-in laws from construction; callers may add their own (hri adds
/// "external", a law that lives in another process).
class ControlLawRegistry {
 public:
  /// The built-in laws: null_space_compliance (the paper's), cartesian_impedance,
  /// joint_impedance.
  ControlLawRegistry();
  /// Adds or replaces the law `name`.
  void Add(std::string name, ControlLawFactory factory);
  /// The law `name`; throws std::invalid_argument listing the known names.
  std::unique_ptr<ControlLaw> Make(std::string_view name, const RobotModel& model,
                                   const ControllerOptions& options) const;
  /// Known names, in the order they were added.
  std::vector<std::string> names() const;

 private:
  std::vector<std::pair<std::string, ControlLawFactory>> factories_;
};

/// The built-in law names, the paper's first.
inline constexpr const char* kBuiltinControlLaws[] = {"null_space_compliance",
                                                      "cartesian_impedance", "joint_impedance"};

}  // namespace hrisim::control
