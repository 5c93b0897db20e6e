// The limits of the control module in one place: the reflexes that stop the arm and the motion
// limits of the online reference. The other modules' limits: hri/limits.h (pushes, teleoperation,
// queues), the viewer's ViewerOptions, view/camera.h, render/video.h; docs/REFERENCE.md lists them
// all (tests/app/limits_table_test.cpp checks the table against these values).
#pragma once

#include <numbers>

namespace hrisim::control {

/// Limits of the generated motion; the defaults are gentle enough for a person beside the arm.
struct MotionLimits {
  double linear_velocity = 0.25;      ///< m/s
  double linear_acceleration = 1.0;   ///< m/s^2
  double linear_jerk = 40.0;          ///< m/s^3 (0.1 m/s brakes to rest in 0.1 s)
  double angular_velocity = 1.0;      ///< rad/s
  double angular_acceleration = 4.0;  ///< rad/s^2
  double angular_jerk = 160.0;        ///< rad/s^3
  double approach_time = 0.25;        ///< s: the time constant of the last part of an approach
};

/// When a reflex trips (libfranka's and KUKA's reflexes: the arm stops and waits for a reset).
struct ReflexLimits {
  bool enabled = true;
  /// rad: trips when a joint comes this close to a URDF position limit (the hard stops sit there).
  double position_margin = 0.0;
  double velocity_ratio = 1.0;        ///< trips above this fraction of a joint's URDF speed limit
  double task_position_error = 0.10;  ///< m, over the constrained position rows
  /// rad, geodesic (when there are orientation rows)
  double task_orientation_error = 30.0 * std::numbers::pi / 180;
  double saturation_time = 0.05;  ///< s of uninterrupted torque saturation
  /// The stop: per joint, damping 2 w B_ii with gravity compensation until every joint is below
  /// stopped_speed, then a hold of stiffness w^2 B_ii at the stopped posture (w in rad/s).
  double stop_bandwidth = 2.0 * std::numbers::pi * 3.0;
  double stopped_speed = 0.02;  ///< rad/s
};

}  // namespace hrisim::control
