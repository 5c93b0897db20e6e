// Offline trajectory generation (docs/CONTROLLER.md section 7): trapezoidal timing, a straight
// line for the tool position and an axis-angle path for its orientation. World frame, SI units,
// time in simulation seconds.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

#include "hrisim/control/error.h"

namespace hrisim::control {

/// Thrown for an infeasible or invalid motion request; the message says which input and why.
class PlannerError : public hrisim::Error {
 public:
  using hrisim::Error::Error;
};

/// Path parameter s(t) in [0, L] with trapezoidal speed: +a, cruise, -a.
class TrapezoidalTiming {
 public:
  /// length L >= 0, acceleration a > 0, duration t_f > 0 (needs a >= 4 L / t_f^2); throws
  /// PlannerError.
  TrapezoidalTiming(double length, double acceleration, double duration);
  /// The shortest timing (no cruise phase): t_f = 2 sqrt(L / a).
  static TrapezoidalTiming Fastest(double length, double acceleration);

  /// s, ds/dt and d2s/dt2 at time t (s) since the start; constant outside [0, t_f].
  void Evaluate(double t, double& s, double& ds, double& dds) const;
  double length() const { return length_; }
  double duration() const { return duration_; }
  double acceleration() const { return acceleration_; }
  /// Length of the acceleration phase t_c, s.
  double blend_time() const { return blend_time_; }

 private:
  double length_, acceleration_, duration_, blend_time_;
};

/// Desired tool pose, twist and acceleration at one instant (world frame).
struct PoseReference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< m/s^2
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();      ///< rad/s
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();  ///< rad/s^2
};

/// A straight-line position motion and an axis-angle orientation motion, each with its own timing.
class PoseTrajectory {
 public:
  /// Holds `initial` (position, m, and orientation) forever until motions are set.
  PoseTrajectory(const Eigen::Vector3d& initial_position,
                 const Eigen::Quaterniond& initial_rotation);
  /// Line from the initial position to `target` (m) starting at `start` (s).
  void SetPositionMotion(const Eigen::Vector3d& target, double start, double acceleration,
                         double duration_or_zero);
  /// Axis-angle motion from the initial orientation to `target` starting at `start` (s).
  void SetOrientationMotion(const Eigen::Quaterniond& target, double start, double acceleration,
                            double duration_or_zero);
  /// The reference at time t (s).
  PoseReference Evaluate(double t) const;
  /// Time at which both motions have ended, s.
  double end_time() const;
  /// Total rotation angle of the orientation motion, rad.
  double rotation_angle() const { return rotation_angle_; }
  /// Rotation axis of the orientation motion in the world frame (unit).
  const Eigen::Vector3d& rotation_axis_world() const { return axis_world_; }

 private:
  Eigen::Vector3d initial_position_;
  Eigen::Quaterniond initial_rotation_;
  Eigen::Vector3d direction_ = Eigen::Vector3d::Zero();
  TrapezoidalTiming position_timing_{0.0, 1.0, 1.0};
  double position_start_ = 0.0;
  Eigen::Vector3d axis_initial_ = Eigen::Vector3d::UnitZ();  // in the initial frame
  Eigen::Vector3d axis_world_ = Eigen::Vector3d::UnitZ();
  double rotation_angle_ = 0.0;
  TrapezoidalTiming orientation_timing_{0.0, 1.0, 1.0};
  double orientation_start_ = 0.0;
};

}  // namespace hrisim::control
