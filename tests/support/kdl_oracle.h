// orocos KDL built from the same URDF: an independent implementation to check hrisim's model
// against. Test-only; KDL headers stay out of this header.
#pragma once

#include <memory>
#include <string>

#include "hrisim/control/robot_model.h"

namespace hrisim::testing {

/// KDL's solvers for the chain base_link -> tip of one URDF file.
class KdlOracle {
 public:
  /// Builds the chain from `urdf_path` (kdl_parser); throws std::runtime_error on failure.
  KdlOracle(const std::string& urdf_path, const std::string& base, const std::string& tip);
  ~KdlOracle();
  KdlOracle(const KdlOracle&) = delete;
  KdlOracle& operator=(const KdlOracle&) = delete;

  /// Number of joints in the KDL chain.
  int joint_count() const;
  /// Tip position (m) and rotation, world frame.
  void ForwardKinematics(const control::Vector7& q, Eigen::Vector3d& position,
                         Eigen::Matrix3d& rotation);
  /// Tip geometric Jacobian, linear rows first, world axes (reference point at the tip).
  control::Matrix6x7 Jacobian(const control::Vector7& q);
  /// Tip Jacobian time derivative (hybrid representation).
  control::Matrix6x7 JacobianDot(const control::Vector7& q, const control::Vector7& dq);
  /// Mass matrix, kg m^2.
  control::Matrix7 MassMatrix(const control::Vector7& q);
  /// C(q, dq) dq, N m.
  control::Vector7 CoriolisTorque(const control::Vector7& q, const control::Vector7& dq);
  /// g(q), N m.
  control::Vector7 Gravity(const control::Vector7& q);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrisim::testing
