// A scenario that trips the joint_velocity reflex, for the tests of where a reflex shows.
#pragma once

#include "hrisim/hri/scenarios/scenario.h"

namespace hrisim::testing {

/// `s` with a 0.3 m move along y in 0.3 s from 0.2 s: from the LWR4 pose (0, -0.9, 0, 1.3, 0,
/// -0.95, 0) it asks joint 1 for more than its 1.92 rad/s, 0.26 s into the run.
inline hri::Scenario WithJointSpeedOverrun(hri::Scenario s) {
  hri::PositionMotion motion;
  motion.delta = Eigen::Vector3d(0.0, 0.3, 0.0);
  motion.start = 0.2;
  motion.acceleration = 20.0;
  motion.duration = 0.3;
  s.trajectory.position = motion;
  s.trajectory.orientation.reset();
  return s;
}

}  // namespace hrisim::testing
