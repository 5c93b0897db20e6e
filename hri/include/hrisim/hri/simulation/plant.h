// What the controller drives: the model's own dynamics (ideal) or the Bullet world. Joint state in
// rad and rad/s, torques in N m, wrenches in the world frame.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/push.h"

namespace hrisim::hri {

/// A simulated arm stepped at a fixed substep.
class Plant {
 public:
  virtual ~Plant() = default;
  /// Holds `tau` (N m) and applies `wrenches` for one substep of `dt` seconds.
  virtual void Step(const control::Vector7& tau, const std::vector<ActiveWrench>& wrenches,
                    double dt) = 0;
  /// Joint positions, rad.
  virtual const control::Vector7& q() const = 0;
  /// Joint speeds, rad/s.
  virtual const control::Vector7& dq() const = 0;
  /// Ground-truth external torque of the last substep (paper sign: -J^T F), N m.
  virtual const control::Vector7& external_torque() const = 0;
  /// True when the robot touched an obstacle or the table in the last substep.
  virtual bool in_contact() const = 0;
  /// True when the tool touched an obstacle or the table in the last substep.
  virtual bool tool_in_contact() const = 0;
  /// The touching pairs of the last substep, as "link_4/table" or "tool/middle" (sorted, unique).
  /// The list is the plant's own, rebuilt only when the pairs change: a step in the same contacts
  /// allocates nothing for it.
  virtual const std::vector<std::string>& contact_pairs() const;
};

/// Integrates B ddq = tau - tau_ext - C dq - g with RK4; a wrench enters as tau_ext = -J_p^T [F; T]
/// at the configuration of the substep's start. No contacts.
std::unique_ptr<Plant> MakeIdealPlant(const control::RobotModel& model, const control::Vector7& q0);

/// The Bullet world of the scenario (table, obstacles, friction), stepped at `substep` seconds.
/// `model` is the scenario's robot (it gives the drive friction).
std::unique_ptr<Plant> MakeBulletPlant(const Scenario& scenario, const control::RobotModel& model,
                                       double substep);

}  // namespace hrisim::hri
