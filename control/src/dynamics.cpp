// Kinematics and dynamics of the 7-joint chain, all in the world frame.
//
// The mass matrix comes from composite rigid bodies (equal to sum_i m_i Jv_i^T Jv_i + Jw_i^T I_i
// Jw_i), the Coriolis matrix from the link Jacobians (Kane's form):
//   C = sum_i m_i Jv_i^T dJv_i + Jw_i^T (I_i dJw_i + S(w_i) I_i Jw_i)
// with I_i the world-frame inertia of link i about its centre of mass. Since dI_i/dt = S(w_i) I_i -
// I_i S(w_i), C + C^T = dB/dt exactly, and C dq equals the Newton-Euler bias torque.
#include <Eigen/Cholesky>

#include "hrisim/control/robot_model.h"

namespace hrisim::control {

void ForwardKinematics(const RobotModel& model, ModelData& data, const Vector7& q) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kDof; ++i) {
    const Joint& joint = model.joints()[i];
    pose = pose * joint.parent_to_joint;
    pose.linear() = pose.linear() * Eigen::AngleAxisd(q[i], joint.axis).toRotationMatrix();
    data.link_pose_world[i] = pose;
    data.axis_world[i] = pose.linear() * joint.axis;
  }
  data.tip_pose_world = data.link_pose_world[kDof - 1] * model.last_link_to_tip();
}

void ForwardKinematicsVelocity(const RobotModel& model, ModelData& data, const Vector7& q,
                               const Vector7& dq) {
  ForwardKinematics(model, data, q);
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_origin = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d origin = data.link_pose_world[i].translation();
    velocity += omega.cross(origin - previous_origin);
    omega += data.axis_world[i] * dq[i];
    data.origin_velocity[i] = velocity;
    data.link_angular_velocity[i] = omega;
    previous_origin = origin;
  }
  const Eigen::Vector3d tip = data.tip_pose_world.translation();
  data.tip_twist.head<3>() = velocity + omega.cross(tip - previous_origin);
  data.tip_twist.tail<3>() = omega;
}

const Matrix6x7& ComputeTipJacobian(const RobotModel& model, ModelData& data, const Vector7& q) {
  ForwardKinematics(model, data, q);
  const Eigen::Vector3d tip = data.tip_pose_world.translation();
  for (int j = 0; j < kDof; ++j) {
    const Eigen::Vector3d& z = data.axis_world[j];
    data.tip_jacobian.col(j).head<3>() = z.cross(tip - data.link_pose_world[j].translation());
    data.tip_jacobian.col(j).tail<3>() = z;
  }
  return data.tip_jacobian;
}

namespace {

// Fills the tip Jacobian and its time derivative; needs ForwardKinematicsVelocity first.
void TipJacobianAndDerivative(ModelData& data) {
  const Eigen::Vector3d tip = data.tip_pose_world.translation();
  const Eigen::Vector3d tip_velocity = data.tip_twist.head<3>();
  for (int j = 0; j < kDof; ++j) {
    const Eigen::Vector3d& z = data.axis_world[j];
    const Eigen::Vector3d r = tip - data.link_pose_world[j].translation();
    const Eigen::Vector3d dz = data.link_angular_velocity[j].cross(z);
    data.tip_jacobian.col(j).head<3>() = z.cross(r);
    data.tip_jacobian.col(j).tail<3>() = z;
    data.tip_jacobian_dot.col(j).head<3>() =
        dz.cross(r) + z.cross(tip_velocity - data.origin_velocity[j]);
    data.tip_jacobian_dot.col(j).tail<3>() = dz;
  }
}

// B(q) by composite rigid bodies: a unit rate of joint k turns the subtree k..6 about its axis;
// B_jk (j <= k) is that motion's momentum moment about axis j. Needs ForwardKinematics.
void CompositeMassMatrix(const RobotModel& model, ModelData& data) {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();    // sum m c
  Eigen::Matrix3d inertia_origin = Eigen::Matrix3d::Zero();  // about the world origin
  std::array<Eigen::Vector3d, kDof> axis_moment;             // z_j x o_j
  for (int j = 0; j < kDof; ++j) {
    axis_moment[j] = data.axis_world[j].cross(data.link_pose_world[j].translation());
  }
  for (int k = kDof - 1; k >= 0; --k) {
    const RigidBodyInertia& body = model.joints()[k].inertia;
    const Eigen::Matrix3d& rotation = data.link_pose_world[k].linear();
    const Eigen::Vector3d com = data.link_pose_world[k] * body.com;
    mass += body.mass;
    first_moment += body.mass * com;
    inertia_origin.noalias() += rotation * body.inertia_com * rotation.transpose();
    inertia_origin +=
        body.mass * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
    const Eigen::Vector3d& z = data.axis_world[k];
    const Eigen::Vector3d& o = data.link_pose_world[k].translation();
    const Eigen::Vector3d angular = inertia_origin * z - first_moment.cross(z.cross(o));
    const Eigen::Vector3d linear = z.cross(first_moment - mass * o);
    for (int j = 0; j <= k; ++j) {
      const double b = data.axis_world[j].dot(angular) - linear.dot(axis_moment[j]);
      data.mass_matrix(j, k) = b;
      data.mass_matrix(k, j) = b;
    }
  }
}

// C from the link Jacobians (Kane's form); needs ForwardKinematicsVelocity. Link i contributes to
// the leading (i + 1) x (i + 1) block only, so the sums run over that block with 3-vectors:
//   C_jk += m_i Jv_ij . dJv_ik + z_j . (I_i dz_k + w_i x (I_i z_k)),  j, k <= i.
void CoriolisFromJacobians(const RobotModel& model, ModelData& data) {
  data.coriolis_matrix.setZero();
  std::array<Eigen::Vector3d, kDof> dz, jv, djv, rhs;
  for (int j = 0; j < kDof; ++j) dz[j] = data.link_angular_velocity[j].cross(data.axis_world[j]);
  for (int i = 0; i < kDof; ++i) {
    const RigidBodyInertia& body = model.joints()[i].inertia;
    const Eigen::Matrix3d& rotation = data.link_pose_world[i].linear();
    const Eigen::Vector3d com = data.link_pose_world[i] * body.com;
    const Eigen::Matrix3d inertia = rotation * body.inertia_com * rotation.transpose();
    const Eigen::Vector3d& omega = data.link_angular_velocity[i];
    const Eigen::Vector3d com_velocity =
        data.origin_velocity[i] + omega.cross(com - data.link_pose_world[i].translation());
    for (int k = 0; k <= i; ++k) {
      const Eigen::Vector3d& z = data.axis_world[k];
      const Eigen::Vector3d r = com - data.link_pose_world[k].translation();
      jv[k] = z.cross(r);
      djv[k] = body.mass * (dz[k].cross(r) + z.cross(com_velocity - data.origin_velocity[k]));
      rhs[k] = inertia * dz[k] + omega.cross(inertia * z);
    }
    for (int j = 0; j <= i; ++j) {
      const Eigen::Vector3d& zj = data.axis_world[j];
      for (int k = 0; k <= i; ++k) {
        data.coriolis_matrix(j, k) += jv[j].dot(djv[k]) + zj.dot(rhs[k]);
      }
    }
  }
}

// B and (optionally) C; needs ForwardKinematicsVelocity (or FK when !with_coriolis).
void MassAndCoriolis(const RobotModel& model, ModelData& data, bool with_coriolis) {
  CompositeMassMatrix(model, data);
  if (with_coriolis) CoriolisFromJacobians(model, data);
}

}  // namespace

const Matrix6x7& ComputeTipJacobianDot(const RobotModel& model, ModelData& data, const Vector7& q,
                                       const Vector7& dq) {
  ForwardKinematicsVelocity(model, data, q, dq);
  TipJacobianAndDerivative(data);
  return data.tip_jacobian_dot;
}

Matrix6x7 PointJacobian(const RobotModel& model, const ModelData& data, int link_index,
                        const Eigen::Vector3d& point_in_link) {
  (void)model;
  Matrix6x7 jacobian = Matrix6x7::Zero();
  if (link_index < 0) return jacobian;  // the base does not move
  const Eigen::Vector3d point = data.link_pose_world[link_index] * point_in_link;
  for (int j = 0; j <= link_index; ++j) {
    const Eigen::Vector3d& z = data.axis_world[j];
    jacobian.col(j).head<3>() = z.cross(point - data.link_pose_world[j].translation());
    jacobian.col(j).tail<3>() = z;
  }
  return jacobian;
}

const Matrix7& ComputeMassMatrix(const RobotModel& model, ModelData& data, const Vector7& q) {
  ForwardKinematics(model, data, q);
  MassAndCoriolis(model, data, false);
  return data.mass_matrix;
}

const Matrix7& ComputeCoriolisMatrix(const RobotModel& model, ModelData& data, const Vector7& q,
                                     const Vector7& dq) {
  ForwardKinematicsVelocity(model, data, q, dq);
  MassAndCoriolis(model, data, true);
  return data.coriolis_matrix;
}

namespace {

// g(q) = -sum_i m_i Jv_i^T gravity, accumulated backwards as moments of the outboard weights.
void GravityFromFrames(const RobotModel& model, ModelData& data) {
  Eigen::Vector3d weight = Eigen::Vector3d::Zero();        // total weight outboard of joint j
  Eigen::Vector3d weighted_com = Eigen::Vector3d::Zero();  // sum of m * com outboard of joint j
  double mass = 0.0;
  for (int j = kDof - 1; j >= 0; --j) {
    const RigidBodyInertia& body = model.joints()[j].inertia;
    mass += body.mass;
    weighted_com += body.mass * (data.link_pose_world[j] * body.com);
    weight = mass * model.gravity();
    // torque of the outboard weight about axis j; g is the torque the motors must cancel
    const Eigen::Vector3d arm =
        weighted_com / (mass > 0.0 ? mass : 1.0) - data.link_pose_world[j].translation();
    data.gravity_torque[j] = -data.axis_world[j].dot(arm.cross(weight));
  }
}

}  // namespace

const Vector7& ComputeGravity(const RobotModel& model, ModelData& data, const Vector7& q) {
  ForwardKinematics(model, data, q);
  GravityFromFrames(model, data);
  return data.gravity_torque;
}

const Vector7& Rnea(const RobotModel& model, ModelData& data, const Vector7& q, const Vector7& dq,
                    const Vector7& ddq, bool with_gravity) {
  ForwardKinematics(model, data, q);
  std::array<Eigen::Vector3d, kDof> force, moment, com;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  // base acceleration -gravity puts the weight into the inertial forces
  Eigen::Vector3d origin_acceleration =
      with_gravity ? Eigen::Vector3d(-model.gravity()) : Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_origin = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d origin = data.link_pose_world[i].translation();
    const Eigen::Vector3d step = origin - previous_origin;
    origin_acceleration += alpha.cross(step) + omega.cross(omega.cross(step));
    const Eigen::Vector3d& z = data.axis_world[i];
    const Eigen::Vector3d omega_previous = omega;
    omega += z * dq[i];
    alpha += z * ddq[i] + omega_previous.cross(z * dq[i]);
    const RigidBodyInertia& body = model.joints()[i].inertia;
    const Eigen::Matrix3d& rotation = data.link_pose_world[i].linear();
    const Eigen::Vector3d r = rotation * body.com;
    com[i] = origin + r;
    const Eigen::Vector3d com_acceleration =
        origin_acceleration + alpha.cross(r) + omega.cross(omega.cross(r));
    const Eigen::Matrix3d inertia = rotation * body.inertia_com * rotation.transpose();
    force[i] = body.mass * com_acceleration;
    moment[i] = inertia * alpha + omega.cross(inertia * omega);  // about the centre of mass
    previous_origin = origin;
  }
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();  // about the current link origin
  for (int i = kDof - 1; i >= 0; --i) {
    const Eigen::Vector3d origin = data.link_pose_world[i].translation();
    if (i + 1 < kDof) n += (data.link_pose_world[i + 1].translation() - origin).cross(f);
    n += moment[i] + (com[i] - origin).cross(force[i]);
    f += force[i];
    data.rnea_torque[i] = data.axis_world[i].dot(n);
  }
  return data.rnea_torque;
}

const Vector7& ComputeCoriolisTorque(const RobotModel& model, ModelData& data, const Vector7& q,
                                     const Vector7& dq) {
  data.coriolis_torque = Rnea(model, data, q, dq, Vector7::Zero(), false);
  return data.coriolis_torque;
}

void UpdateModel(const RobotModel& model, ModelData& data, const Vector7& q, const Vector7& dq) {
  ForwardKinematicsVelocity(model, data, q, dq);
  TipJacobianAndDerivative(data);
  MassAndCoriolis(model, data, true);
  GravityFromFrames(model, data);
  data.coriolis_torque.noalias() = data.coriolis_matrix * dq;
}

Vector7 ForwardDynamics(const RobotModel& model, ModelData& data, const Vector7& q,
                        const Vector7& dq, const Vector7& tau) {
  // B from the link Jacobians and the bias C dq + g from one Newton-Euler pass.
  const Vector7 bias = Rnea(model, data, q, dq, Vector7::Zero(), true);
  MassAndCoriolis(model, data, false);
  return data.mass_matrix.llt().solve(tau - bias);
}

void IntegrateRk4(const RobotModel& model, ModelData& data, Vector7& q, Vector7& dq,
                  const Vector7& tau_net, double dt) {
  const Vector7 a1 = ForwardDynamics(model, data, q, dq, tau_net);
  const Vector7 v2 = dq + 0.5 * dt * a1;
  const Vector7 a2 = ForwardDynamics(model, data, q + 0.5 * dt * dq, v2, tau_net);
  const Vector7 v3 = dq + 0.5 * dt * a2;
  const Vector7 a3 = ForwardDynamics(model, data, q + 0.5 * dt * v2, v3, tau_net);
  const Vector7 v4 = dq + dt * a3;
  const Vector7 a4 = ForwardDynamics(model, data, q + dt * v3, v4, tau_net);
  q += dt / 6.0 * (dq + 2.0 * v2 + 2.0 * v3 + v4);
  dq += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

double KineticEnergy(const RobotModel& model, ModelData& data, const Vector7& q,
                     const Vector7& dq) {
  ComputeMassMatrix(model, data, q);
  return 0.5 * dq.dot(data.mass_matrix * dq);
}

double PotentialEnergy(const RobotModel& model, ModelData& data, const Vector7& q) {
  ForwardKinematics(model, data, q);
  double energy = 0.0;
  for (int i = 0; i < kDof; ++i) {
    const RigidBodyInertia& body = model.joints()[i].inertia;
    energy -= body.mass * model.gravity().dot(data.link_pose_world[i] * body.com);
  }
  return energy;
}

}  // namespace hrisim::control
