#include "hrisim/control/planner.h"

#include <cmath>
#include <sstream>

namespace hrisim::control {

TrapezoidalTiming::TrapezoidalTiming(double length, double acceleration, double duration)
    : length_(length), acceleration_(acceleration), duration_(duration), blend_time_(0.0) {
  if (!std::isfinite(length) || length < 0.0) {
    throw PlannerError("path length must be finite and >= 0");
  }
  if (!std::isfinite(acceleration) || acceleration <= 0.0) {
    throw PlannerError("acceleration must be finite and > 0");
  }
  if (!std::isfinite(duration) || duration <= 0.0) {
    throw PlannerError("duration must be finite and > 0");
  }
  const double needed = 4.0 * length / (duration * duration);
  if (acceleration < needed * (1.0 - 1e-12)) {
    std::ostringstream msg;
    msg << "infeasible timing: a length of " << length << " in " << duration
        << " s needs an acceleration of at least 4 L / t_f^2 = " << needed << " (got "
        << acceleration
        << "), or a duration of at least 2 sqrt(L / a) = " << 2.0 * std::sqrt(length / acceleration)
        << " s";
    throw PlannerError(msg.str());
  }
  const double discriminant =
      std::max(0.0, (duration * duration * acceleration - 4.0 * length) / acceleration);
  blend_time_ = 0.5 * duration - 0.5 * std::sqrt(discriminant);
}

TrapezoidalTiming TrapezoidalTiming::Fastest(double length, double acceleration) {
  if (!std::isfinite(acceleration) || acceleration <= 0.0) {
    throw PlannerError("acceleration must be finite and > 0");
  }
  const double duration = length > 0.0 ? 2.0 * std::sqrt(length / acceleration) : 1e-3;
  return TrapezoidalTiming(length, acceleration, duration);
}

void TrapezoidalTiming::Evaluate(double t, double& s, double& ds, double& dds) const {
  const double a = acceleration_, tc = blend_time_, tf = duration_;
  if (length_ == 0.0 || t <= 0.0) {
    s = ds = dds = 0.0;
  } else if (t >= tf) {
    s = length_;
    ds = dds = 0.0;
  } else if (t < tc) {
    s = 0.5 * a * t * t;
    ds = a * t;
    dds = a;
  } else if (t <= tf - tc) {
    s = a * tc * (t - 0.5 * tc);
    ds = a * tc;
    dds = 0.0;
  } else {
    const double rest = tf - t;
    s = length_ - 0.5 * a * rest * rest;
    ds = a * rest;
    dds = -a;
  }
}

PoseTrajectory::PoseTrajectory(const Eigen::Vector3d& initial_position,
                               const Eigen::Quaterniond& initial_rotation)
    : initial_position_(initial_position), initial_rotation_(initial_rotation.normalized()) {}

void PoseTrajectory::SetPositionMotion(const Eigen::Vector3d& target, double start,
                                       double acceleration, double duration_or_zero) {
  if (!target.allFinite() || !std::isfinite(start) || start < 0.0) {
    throw PlannerError("position target and start must be finite, start >= 0");
  }
  const Eigen::Vector3d delta = target - initial_position_;
  const double length = delta.norm();
  direction_ = length > 0.0 ? Eigen::Vector3d(delta / length) : Eigen::Vector3d::Zero();
  position_timing_ = duration_or_zero > 0.0
                         ? TrapezoidalTiming(length, acceleration, duration_or_zero)
                         : TrapezoidalTiming::Fastest(length, acceleration);
  position_start_ = start;
}

void PoseTrajectory::SetOrientationMotion(const Eigen::Quaterniond& target, double start,
                                          double acceleration, double duration_or_zero) {
  if (!target.coeffs().allFinite() || std::abs(target.norm() - 1.0) > 1e-3 ||
      !std::isfinite(start) || start < 0.0) {
    throw PlannerError("orientation target must be a unit quaternion, start >= 0");
  }
  Eigen::Quaterniond relative = initial_rotation_.conjugate() * target.normalized();
  if (relative.w() < 0.0) relative.coeffs() *= -1.0;  // the shortest way
  const double sin_half = relative.vec().norm();
  rotation_angle_ = 2.0 * std::atan2(sin_half, relative.w());
  axis_initial_ =
      sin_half > 1e-15 ? Eigen::Vector3d(relative.vec() / sin_half) : Eigen::Vector3d::UnitZ();
  axis_world_ = initial_rotation_ * axis_initial_;
  orientation_timing_ = duration_or_zero > 0.0
                            ? TrapezoidalTiming(rotation_angle_, acceleration, duration_or_zero)
                            : TrapezoidalTiming::Fastest(rotation_angle_, acceleration);
  orientation_start_ = start;
}

PoseReference PoseTrajectory::Evaluate(double t) const {
  PoseReference ref;
  double s, ds, dds;
  position_timing_.Evaluate(t - position_start_, s, ds, dds);
  ref.position = initial_position_ + s * direction_;
  ref.velocity = ds * direction_;
  ref.acceleration = dds * direction_;
  orientation_timing_.Evaluate(t - orientation_start_, s, ds, dds);
  ref.rotation =
      initial_rotation_.toRotationMatrix() * Eigen::AngleAxisd(s, axis_initial_).toRotationMatrix();
  ref.angular_velocity = ds * axis_world_;
  ref.angular_acceleration = dds * axis_world_;
  return ref;
}

double PoseTrajectory::end_time() const {
  return std::max(position_start_ + position_timing_.duration(),
                  orientation_start_ + orientation_timing_.duration());
}

}  // namespace hrisim::control
