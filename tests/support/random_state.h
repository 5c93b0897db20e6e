// Reproducible random joint states inside a model's limits, for property tests.
#pragma once

#include <random>

#include "hrisim/control/robot_model.h"

namespace hrisim::testing {

/// Draws joint positions and velocities uniformly inside the limits (fixed seed: reproducible).
class RandomState {
 public:
  explicit RandomState(const control::RobotModel& model, unsigned seed = 20261215)
      : model_(model), engine_(seed) {}

  /// q uniform in [lower, upper] of each joint, rad.
  control::Vector7 Position() {
    control::Vector7 q;
    for (int i = 0; i < control::kDof; ++i) {
      const auto& lim = model_.joints()[i].limits;
      q[i] = std::uniform_real_distribution<double>(lim.lower, lim.upper)(engine_);
    }
    return q;
  }

  /// dq uniform in +-fraction of each joint's speed limit, rad/s.
  control::Vector7 Velocity(double fraction = 1.0) {
    control::Vector7 dq;
    for (int i = 0; i < control::kDof; ++i) {
      const double v = fraction * model_.joints()[i].limits.velocity;
      dq[i] = std::uniform_real_distribution<double>(-v, v)(engine_);
    }
    return dq;
  }

  /// Any vector with entries uniform in [-scale, scale].
  control::Vector7 Uniform(double scale) {
    control::Vector7 v;
    for (int i = 0; i < control::kDof; ++i) {
      v[i] = std::uniform_real_distribution<double>(-scale, scale)(engine_);
    }
    return v;
  }

 private:
  const control::RobotModel& model_;
  std::mt19937_64 engine_;
};

}  // namespace hrisim::testing
