// The example's control law: joint impedance about the reference, with the robot model built
// from the URDF hrisim publishes: tau = K (q_d - q) + D (dq_d - dq) + C(q, dq) dq + g(q).
#pragma once

#include <string>

#include "controller_client.h"
#include "hrisim/control/robot_model.h"

namespace hrisim::examples {

/// Joint impedance on a model of the robot (N m/rad, N m s/rad, one gain per joint).
class JointImpedance {
 public:
  /// Builds the model from URDF text (tool frame tool_tip); throws control::ModelError.
  JointImpedance(const std::string& urdf, const control::Vector7& stiffness,
                 const control::Vector7& damping)
      : model_(control::RobotModel::FromUrdfString(urdf)), k_(stiffness), d_(damping) {}

  /// The joint torque for one tick, N m, in URDF joint order.
  control::Vector7 Torque(const Tick& t) {
    const control::Vector7 q = Map(t.q), dq = Map(t.dq), q_d = Map(t.q_d), dq_d = Map(t.dq_d);
    control::UpdateModel(model_, data_, q, dq);  // C dq and g at the measured state
    return k_.cwiseProduct(q_d - q) + d_.cwiseProduct(dq_d - dq) + data_.coriolis_torque +
           data_.gravity_torque;
  }
  const control::RobotModel& model() const { return model_; }

 private:
  static control::Vector7 Map(const std::array<double, 7>& a) {
    return Eigen::Map<const control::Vector7>(a.data());
  }
  control::RobotModel model_;
  control::ModelData data_;
  control::Vector7 k_, d_;
};

}  // namespace hrisim::examples
