// The online reference generator of teleoperation: pose targets and twist commands, arriving at
// any time, become a desired tool pose with continuous velocity and acceleration (p_d, v_d, a_d,
// Q_d, omega_d, d omega_d / dt) within velocity, acceleration and jerk limits. World frame, SI
// units, angular velocities in the world frame, time in simulation seconds.
//
// Translation and rotation are each one 3-D tracker: a velocity wanted from the remaining error
// (no faster than the braking speed that stops at the target, sqrt(2 a_brake d), nor than the
// linear approach d / tau near it) plus the commanded twist, an acceleration that steers towards
// that velocity, and a jerk-limited change of the acceleration. The state is integrated exactly
// for a piecewise-constant jerk, so the acceleration is continuous and the velocity smooth.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "hrisim/control/limits.h"
#include "hrisim/control/planner.h"

namespace hrisim::control {

/// Where targets may lie: an axis-aligned box (world frame) and a reach sphere about the shoulder
/// for the tool tip, and optionally one for the wrist centre (which the tool's orientation places:
/// it keeps the stretched, singular arm out of reach); a target outside is moved to the nearest
/// point inside all of them.
struct Workspace {
  Eigen::AlignedBox3d box{Eigen::Vector3d(-1.0, -1.0, 0.0), Eigen::Vector3d(1.0, 1.0, 1.5)};  ///< m
  Eigen::Vector3d reach_centre = Eigen::Vector3d(0.0, 0.0, 0.31);                             ///< m
  double reach_radius = 0.95;  ///< m, of the tool tip
  double wrist_radius = 0.0;   ///< m, of the wrist centre from reach_centre (0: no wrist sphere)
  Eigen::Vector3d wrist_in_tool = Eigen::Vector3d::Zero();  ///< the wrist centre, tool frame, m
};

/// What became of a target.
struct TargetResult {
  bool clipped = false;      ///< the position was moved into the workspace
  Eigen::Vector3d position;  ///< m, the target used
  std::string message;       ///< why it was clipped, in words ("" when not)
};

/// The nearest point of `workspace` to the tool tip position p (m, world) for a tool of
/// orientation `rotation` (world); `why` says in words how and why it was moved, "" when p lies
/// inside.
Eigen::Vector3d ClipToWorkspace(const Workspace& workspace, const Eigen::Vector3d& p,
                                const Eigen::Matrix3d& rotation, std::string& why);

class OnlineReference {
 public:
  /// Starts at rest at `start` (its velocity and acceleration are ignored); throws
  /// std::invalid_argument for non-positive or non-finite limits or an empty workspace.
  OnlineReference(const PoseReference& start, const MotionLimits& limits = {},
                  const Workspace& workspace = {});

  /// A pose target (position m, orientation unit quaternion, world); replaces any earlier target
  /// and ends any twist. Non-finite input is refused (nullopt).
  std::optional<TargetResult> SetTarget(const Eigen::Vector3d& position,
                                        const Eigen::Quaterniond& orientation);
  /// A twist command (m/s and rad/s, world) that holds until sim time `until`; then the
  /// reference comes to rest where it is. Speeds beyond the limits are scaled down. False for
  /// non-finite input.
  bool SetTwist(const Eigen::Vector3d& linear, const Eigen::Vector3d& angular, double until);
  /// Stops: the reference comes to rest within the limits, wherever that is.
  void Stop();
  /// Takes over a moving reference (a planned trajectory handed to an operator): its pose,
  /// velocity and acceleration (clamped to the limits) become the current state, with no target
  /// and no twist, so it comes to rest within the limits from there.
  void Continue(const PoseReference& moving);

  /// Advances the reference by `dt` s to sim time `t` (the time of the tick that uses it) and
  /// returns it.
  const PoseReference& Step(double t, double dt);
  /// The reference of the last Step (or the start).
  const PoseReference& reference() const { return reference_; }
  /// True when the reference is at rest (speeds below 1e-6) with no twist acting.
  bool at_rest() const;
  const MotionLimits& limits() const { return limits_; }
  const Workspace& workspace() const { return workspace_; }

 private:
  // One 3-D channel (translation, or rotation as a rotation vector).
  struct Channel {
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
    double max_velocity = 0.0, max_acceleration = 0.0, max_jerk = 0.0;
    // The jerk for one step of dt towards `error` to go (zero when holding) plus `feed` velocity.
    Eigen::Vector3d Jerk(const Eigen::Vector3d& error, const Eigen::Vector3d& feed, double dt,
                         double approach_time) const;
  };

  MotionLimits limits_;
  Workspace workspace_;
  PoseReference reference_;
  Channel linear_, angular_;
  std::optional<Eigen::Vector3d> target_position_;
  std::optional<Eigen::Quaterniond> target_orientation_;
  Eigen::Vector3d twist_linear_ = Eigen::Vector3d::Zero(), twist_angular_ = Eigen::Vector3d::Zero();
  double twist_until_ = -1.0;
  double time_ = 0.0;
};

}  // namespace hrisim::control
