// The Bullet world: the URDF arm as a fixed-base btMultiBody (tool merged into link 7), a table,
// static obstacles, contacts, optional joint friction, and the ground-truth external joint torque.
// World frame z up, base at the origin on the table top, SI units. Bullet stays behind a pimpl.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hrisim/control/robot_model.h"
#include "hrisim/physics/scene.h"

namespace hrisim::control {
class RobotDescription;
}

namespace hrisim::physics {

/// Wrenches a step and contact points a step report that a world holds room for from its start
/// (more grow the lists, which allocates).
inline constexpr std::size_t kReservedWrenches = 256;
inline constexpr std::size_t kReservedContacts = 256;

/// What the world is built from.
struct WorldOptions {
  /// The robot: its links, inertias, drives, limits and collision geometry (read from urdf_path
  /// when not given).
  std::shared_ptr<const control::RobotDescription> robot;
  std::string urdf_path;  ///< the robot's URDF when `robot` is not given
  /// Factor on the URDF's drive inertias (0: bare links); the model() carries the same.
  double drive_inertia_scale = 1.0;
  /// The drives as geared rotors on the parent links (each a rotor link held to its joint by a
  /// gear constraint) or folded into their own links; the model() carries the same form.
  control::DriveModel drive_model = control::DriveModel::kGeared;
  control::Vector7 initial_q = control::Vector7::Zero();   ///< rad
  control::Vector7 initial_dq = control::Vector7::Zero();  ///< rad/s
  double step_dt = 0.001;                                  ///< s
  /// A static box whose top face is the plane z = 0, from x = -0.4 to 1.2 and y = -0.8 to 0.8.
  bool table = true;
  bool joint_friction = false;
  /// Coulomb and viscous friction per joint: Fs and Fv of docs/robot_model.md's friction law.
  control::Vector7 coulomb_friction = control::Vector7::Zero();  ///< N m (Fs)
  control::Vector7 viscous_friction = control::Vector7::Zero();  ///< N m s/rad (Fv)
  std::vector<ObstacleDesc> obstacles;
  bool contacts = true;  ///< false: nothing collides (no table, no obstacles, no self-collision)
  /// Hard stops at the URDF position limits (one-sided joint-limit constraints).
  bool joint_limits = true;
};

/// One contact point on the robot in the last step.
struct Contact {
  int link_index = 0;    ///< 0..6 = link_1..link_7 (the tool counts as 6)
  bool on_tool = false;  ///< the point lies on the tool's collider
  /// Obstacle name, "table", or the other link's name (self-collision); it views a name the world
  /// keeps, valid while the world lives.
  std::string_view other;
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();   ///< on the robot's surface, m
  Eigen::Vector3d normal_world = Eigen::Vector3d::Zero();  ///< unit, pointing into the robot
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();   ///< force on the robot, N
};

class BulletWorld {
 public:
  /// Builds the world; throws std::runtime_error naming the problem (bad URDF, missing mesh...).
  explicit BulletWorld(const WorldOptions& options);
  ~BulletWorld();
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  /// Joint torques (N m) applied in every following step until changed.
  void SetJointTorques(const control::Vector7& tau);
  /// A wrench for the next Step() only: force (N) and torque (N m) in world axes, applied at
  /// point_in_link (m, in the URDF frame of link link_index 0..6). Wrenches add up.
  void AddWrench(int link_index, const Eigen::Vector3d& point_in_link,
                 const Eigen::Vector3d& force_world, const Eigen::Vector3d& torque_world);
  /// Advances the world by step_dt (s).
  void Step();

  /// Simulated time, s.
  double time() const;
  /// Joint positions, rad.
  const control::Vector7& q() const;
  /// Joint speeds, rad/s.
  const control::Vector7& dq() const;
  /// World pose of the URDF frame of link link_index (0..6), from Bullet's state.
  Eigen::Isometry3d LinkPose(int link_index) const;
  /// Contacts on the robot found and resolved in the last Step().
  const std::vector<Contact>& contacts() const;
  /// True when the tool touched an obstacle or the table in the last Step().
  bool tool_in_contact() const;
  /// Ground-truth external joint torque of the last Step(), N m, with the paper's sign
  /// (B ddq + C dq + g = tau - tau_ext): the sum of -J_p^T [F; T] over the wrenches and contact
  /// forces on the robot, J_p at the joint positions at the start of that step. No joint friction.
  const control::Vector7& external_torque() const;
  /// The controller-side model built from the same description.
  const control::RobotModel& model() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrisim::physics
