#include "hrisim/control/online_reference.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace hrisim::control {
namespace {

bool Positive(double x) { return std::isfinite(x) && x > 0.0; }

// The rotation vector (axis times angle, rad) of a unit quaternion, shortest way round.
Eigen::Vector3d Log(Eigen::Quaterniond q) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;
  return 2.0 * std::atan2(s, q.w()) * v / s;
}

// The unit quaternion of a rotation vector.
Eigen::Quaterniond Exp(const Eigen::Vector3d& rotation) {
  const double angle = rotation.norm();
  if (angle < 1e-12)
    return Eigen::Quaterniond(1.0, 0.5 * rotation.x(), 0.5 * rotation.y(), 0.5 * rotation.z())
        .normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle));
}

Eigen::Vector3d ClampNorm(const Eigen::Vector3d& v, double limit) {
  const double n = v.norm();
  return n > limit ? Eigen::Vector3d(v * (limit / n)) : v;
}

std::string Format(const Eigen::Vector3d& p) {
  std::ostringstream out;
  out.precision(3);
  out << "(" << p.x() << ", " << p.y() << ", " << p.z() << ") m";
  return out.str();
}

}  // namespace

OnlineReference::OnlineReference(const PoseReference& start, const MotionLimits& limits,
                                 const Workspace& workspace)
    : limits_(limits), workspace_(workspace) {
  for (const double x : {limits.linear_velocity, limits.linear_acceleration, limits.linear_jerk,
                         limits.angular_velocity, limits.angular_acceleration, limits.angular_jerk,
                         limits.approach_time}) {
    if (!Positive(x)) throw std::invalid_argument("motion limits must be positive and finite");
  }
  if (workspace.box.isEmpty() || !Positive(workspace.reach_radius) ||
      !workspace.reach_centre.allFinite()) {
    throw std::invalid_argument("the workspace box is empty or the reach radius is not positive");
  }
  reference_.position = start.position;
  reference_.rotation = start.rotation;
  linear_.max_velocity = limits.linear_velocity;
  linear_.max_acceleration = limits.linear_acceleration;
  linear_.max_jerk = limits.linear_jerk;
  angular_.max_velocity = limits.angular_velocity;
  angular_.max_acceleration = limits.angular_acceleration;
  angular_.max_jerk = limits.angular_jerk;
}

Eigen::Vector3d ClipToWorkspace(const Workspace& w, const Eigen::Vector3d& p,
                                const Eigen::Matrix3d& rotation, std::string& why) {
  const Eigen::Vector3d to_wrist = rotation * w.wrist_in_tool;
  Eigen::Vector3d q = p;
  for (int pass = 0; pass < 4; ++pass) {  // the box and the spheres, until all hold
    q = q.cwiseMax(w.box.min()).cwiseMin(w.box.max());
    const Eigen::Vector3d r = q - w.reach_centre;
    if (r.norm() > w.reach_radius) q = w.reach_centre + r * (w.reach_radius / r.norm());
    if (w.wrist_radius > 0.0) {
      const Eigen::Vector3d rw = q + to_wrist - w.reach_centre;
      if (rw.norm() > w.wrist_radius) {
        q = w.reach_centre + rw * (w.wrist_radius / rw.norm()) - to_wrist;
      }
    }
  }
  why.clear();
  if ((q - p).norm() < 1e-9) return p;
  const double from_shoulder = (p - w.reach_centre).norm();
  const double wrist_from_shoulder = (p + to_wrist - w.reach_centre).norm();
  std::ostringstream out;
  out.precision(3);
  if (from_shoulder > w.reach_radius) {
    out << "the target " << Format(p) << " is " << from_shoulder
        << " m from the shoulder; the arm reaches " << w.reach_radius << " m";
  } else if (w.wrist_radius > 0.0 && wrist_from_shoulder > w.wrist_radius + 1e-9) {
    out << "at the target " << Format(p) << " the wrist would be " << wrist_from_shoulder
        << " m from the shoulder; it stays within " << w.wrist_radius
        << " m, clear of the stretched arm";
  } else {
    out << "the target " << Format(p) << " is outside the workspace box " << Format(w.box.min())
        << " to " << Format(w.box.max());
  }
  out << ": moved to " << Format(q);
  why = out.str();
  return q;
}

std::optional<TargetResult> OnlineReference::SetTarget(const Eigen::Vector3d& position,
                                                       const Eigen::Quaterniond& orientation) {
  if (!position.allFinite() || !orientation.coeffs().allFinite() ||
      std::abs(orientation.norm() - 1.0) > 1e-3) {
    return std::nullopt;
  }
  TargetResult result;
  result.position = ClipToWorkspace(workspace_, position,
                                    orientation.normalized().toRotationMatrix(), result.message);
  result.clipped = !result.message.empty();
  target_position_ = result.position;
  target_orientation_ = orientation.normalized();
  twist_until_ = -1.0;
  return result;
}

bool OnlineReference::SetTwist(const Eigen::Vector3d& linear, const Eigen::Vector3d& angular,
                               double until) {
  if (!linear.allFinite() || !angular.allFinite() || !std::isfinite(until)) return false;
  twist_linear_ = ClampNorm(linear, limits_.linear_velocity);
  twist_angular_ = ClampNorm(angular, limits_.angular_velocity);
  twist_until_ = until;
  target_position_.reset();
  target_orientation_.reset();
  return true;
}

void OnlineReference::Stop() {
  target_position_.reset();
  target_orientation_.reset();
  twist_until_ = -1.0;
}

void OnlineReference::Continue(const PoseReference& moving) {
  if (!moving.position.allFinite() || !moving.rotation.allFinite()) return;
  const auto finite = [](const Eigen::Vector3d& v) {
    return v.allFinite() ? v : Eigen::Vector3d::Zero();
  };
  Stop();
  reference_.position = moving.position;
  reference_.rotation = Eigen::Quaterniond(moving.rotation).normalized().toRotationMatrix();
  linear_.velocity = ClampNorm(finite(moving.velocity), limits_.linear_velocity);
  linear_.acceleration = ClampNorm(finite(moving.acceleration), limits_.linear_acceleration);
  angular_.velocity = ClampNorm(finite(moving.angular_velocity), limits_.angular_velocity);
  angular_.acceleration =
      ClampNorm(finite(moving.angular_acceleration), limits_.angular_acceleration);
  reference_.velocity = linear_.velocity;
  reference_.acceleration = linear_.acceleration;
  reference_.angular_velocity = angular_.velocity;
  reference_.angular_acceleration = angular_.acceleration;
}

bool OnlineReference::at_rest() const {
  return twist_until_ < time_ && linear_.velocity.norm() < 1e-6 &&
         angular_.velocity.norm() < 1e-6 && linear_.acceleration.norm() < 1e-5 &&
         angular_.acceleration.norm() < 1e-5 &&
         (!target_position_ || (*target_position_ - reference_.position).norm() < 1e-6);
}

Eigen::Vector3d OnlineReference::Channel::Jerk(const Eigen::Vector3d& error,
                                               const Eigen::Vector3d& feed, double dt,
                                               double approach_time) const {
  // The velocity wanted: the feed, plus the approach along the error, no faster than braking
  // at half the acceleration limit stops it at the target (the other half covers the jerk limit
  // and the loops' lag).
  Eigen::Vector3d wanted = feed;
  const double d = error.norm();
  if (d > 1e-12) {
    const double speed =
        std::min({max_velocity, d / approach_time, std::sqrt(max_acceleration * d)});
    wanted += speed * error / d;
  }
  wanted = ClampNorm(wanted, max_velocity);
  // Nested first-order loops, each at least four times faster than the one around it (no
  // overshoot): the acceleration steers the velocity (25 ms), the jerk the acceleration.
  const double velocity_gain = std::max(4.0 / approach_time, 40.0);
  const double acceleration_gain = 4.0 * velocity_gain;
  const Eigen::Vector3d accel = ClampNorm(velocity_gain * (wanted - velocity), max_acceleration);
  const double rate = std::min(acceleration_gain, 1.0 / dt);
  return ClampNorm(rate * (accel - acceleration), max_jerk);
}

const PoseReference& OnlineReference::Step(double t, double dt) {
  time_ = t;
  if (!(dt > 0.0) || !std::isfinite(dt)) return reference_;
  const bool twisting = t <= twist_until_;
  Eigen::Vector3d feed_linear = twisting ? twist_linear_ : Eigen::Vector3d::Zero();
  const Eigen::Vector3d feed_angular = twisting ? twist_angular_ : Eigen::Vector3d::Zero();
  if (twisting) {
    // Near the workspace's edge the part of the twist that leaves it is held to the speed that
    // brakes in the room left, as an approach to a target would be.
    const auto allowed = [this](double room) {
      room = std::max(0.0, room);
      return std::min(std::sqrt(limits_.linear_acceleration * room), room / limits_.approach_time);
    };
    const Eigen::Vector3d p = reference_.position;
    for (int i = 0; i < 3; ++i) {
      const double room =
          feed_linear[i] > 0.0 ? workspace_.box.max()[i] - p[i] : p[i] - workspace_.box.min()[i];
      feed_linear[i] =
          std::copysign(std::min(std::abs(feed_linear[i]), allowed(room)), feed_linear[i]);
    }
    // The same for the tip's reach sphere and the wrist's (the wrist moves with the tip at a
    // fixed offset while the twist turns slowly against it).
    const Eigen::Vector3d to_wrist = reference_.rotation * workspace_.wrist_in_tool;
    const std::pair<Eigen::Vector3d, double> spheres[2] = {
        {p - workspace_.reach_centre, workspace_.reach_radius},
        {p + to_wrist - workspace_.reach_centre, workspace_.wrist_radius}};
    for (const auto& [radial, radius] : spheres) {
      if (radius <= 0.0 || radial.norm() < 1e-9) continue;
      const Eigen::Vector3d out = radial.normalized();
      const double outward = feed_linear.dot(out);
      const double limit = allowed(radius - radial.norm());
      if (outward > limit) feed_linear -= (outward - limit) * out;
    }
  }
  const Eigen::Vector3d linear_error =
      target_position_ ? Eigen::Vector3d(*target_position_ - reference_.position)
                       : Eigen::Vector3d::Zero();
  const Eigen::Quaterniond now(reference_.rotation);
  const Eigen::Vector3d angular_error =
      target_orientation_ ? Log(*target_orientation_ * now.conjugate()) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d jl = linear_.Jerk(linear_error, feed_linear, dt, limits_.approach_time);
  const Eigen::Vector3d ja = angular_.Jerk(angular_error, feed_angular, dt, limits_.approach_time);
  // Exact for a constant jerk over the step.
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  reference_.position += linear_.velocity * dt + linear_.acceleration * (dt2 / 2) + jl * (dt3 / 6);
  linear_.velocity += linear_.acceleration * dt + jl * (dt2 / 2);
  linear_.acceleration += jl * dt;
  const Eigen::Vector3d turn =
      angular_.velocity * dt + angular_.acceleration * (dt2 / 2) + ja * (dt3 / 6);
  reference_.rotation = (Exp(turn) * now).normalized().toRotationMatrix();
  angular_.velocity += angular_.acceleration * dt + ja * (dt2 / 2);
  angular_.acceleration += ja * dt;
  reference_.velocity = linear_.velocity;
  reference_.acceleration = linear_.acceleration;
  reference_.angular_velocity = angular_.velocity;
  reference_.angular_acceleration = angular_.acceleration;
  return reference_;
}

}  // namespace hrisim::control
