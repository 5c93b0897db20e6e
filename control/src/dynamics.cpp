// Kinematics and dynamics of the 7-joint chain, all in the world frame.
//
// The mass matrix comes from composite rigid bodies (equal to sum_i m_i Jv_i^T Jv_i + Jw_i^T I_i
// Jw_i), the Coriolis matrix from the link Jacobians (Kane's form):
//   C = sum_i m_i Jv_i^T dJv_i + Jw_i^T (I_i dJw_i + S(w_i) I_i Jw_i)
// with I_i the world-frame inertia of link i about its centre of mass. Since dI_i/dt = S(w_i) I_i -
// I_i S(w_i), C + C^T = dB/dt exactly, and C dq equals the Newton-Euler bias torque.
#include <Eigen/Cholesky>
#include <cmath>

#include "hrisim/control/robot_model.h"
#include "tip_jacobian.h"

namespace hrisim::control {

namespace {

// Rotation matrix times a rotation of `angle` (rad) about `axis` (unit, in the rotated frame). Axes
// along a coordinate direction (every LWR4 joint) rotate two columns; others use Rodrigues.
void RotateAboutAxis(Eigen::Matrix3d& rotation, const Eigen::Vector3d& axis, double angle) {
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3;
    const int b = (k + 2) % 3;
    if (axis[a] != 0.0 || axis[b] != 0.0 || std::abs(axis[k]) != 1.0) continue;
    const double s = std::sin(angle) * axis[k];
    const double c = std::cos(angle);
    const Eigen::Vector3d column_a = rotation.col(a);
    rotation.col(a) = c * column_a + s * rotation.col(b);
    rotation.col(b) = c * rotation.col(b) - s * column_a;
    return;
  }
  rotation = rotation * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

}  // namespace

void ForwardKinematics(const RobotModel& model, ModelData& data, const Vector7& q) {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDof; ++i) {
    const Joint& joint = model.joints()[i];
    origin += rotation * joint.parent_to_joint.translation();
    if (joint.parent_to_joint.linear() != Eigen::Matrix3d::Identity()) {
      rotation = rotation * joint.parent_to_joint.linear();  // none in the LWR4 URDF
    }
    RotateAboutAxis(rotation, joint.axis, q[i]);
    Eigen::Isometry3d& pose = data.link_pose_world[i];
    pose.linear() = rotation;
    pose.translation() = origin;
    data.axis_world[i] = rotation * joint.axis;
  }
  const Eigen::Isometry3d& tip = model.last_link_to_tip();
  data.tip_pose_world.linear() = rotation * tip.linear();
  data.tip_pose_world.translation() = origin + rotation * tip.translation();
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

const Matrix6x7& detail::TipJacobianFromFrames(ModelData& data) {
  const Eigen::Vector3d tip = data.tip_pose_world.translation();
  for (int j = 0; j < kDof; ++j) {
    const Eigen::Vector3d& z = data.axis_world[j];
    data.tip_jacobian.col(j).head<3>() = z.cross(tip - data.link_pose_world[j].translation());
    data.tip_jacobian.col(j).tail<3>() = z;
  }
  return data.tip_jacobian;
}

const Matrix6x7& ComputeTipJacobian(const RobotModel& model, ModelData& data, const Vector7& q) {
  ForwardKinematics(model, data, q);
  return detail::TipJacobianFromFrames(data);
}

Vector6 TipWrenchFromJointTorque(const RobotModel& model, ModelData& data, const Vector7& q,
                                 const Vector7& tau_ext) {
  const Matrix6x7& j = ComputeTipJacobian(model, data, q);
  // w = (J J^T + lambda^2 I)^-1 J tau: exact away from singularities (lambda^2 = 1e-6 m^2 against
  // J J^T eigenvalues of 1e-2 and more in the workspace), bounded near them.
  constexpr double kDamping = 1e-6;
  const Eigen::Matrix<double, 6, 6> jjt =
      j * j.transpose() + kDamping * Eigen::Matrix<double, 6, 6>::Identity();
  return jjt.ldlt().solve(j * tau_ext);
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

// The geared rotors' part of B. Rotor i sits on link i-1 and turns at z_i . w_(i-1) + N_i dq_i, so
// with c_j = z_i . z_j (j < i) its angular rate about its axis is u . dq, u = (c_0..c_(i-1), N_i):
// it adds I_r u u^T = I_a on (i, i), (I_a / N) c_j on (i, j) and (I_a / N^2) c_j c_k on (j, k).
void AddRotorMass(const RobotModel& model, ModelData& data) {
  for (int i = 0; i < kDof; ++i) {
    const GearedRotor& rotor = model.joints()[i].rotor;
    data.mass_matrix(i, i) += rotor.armature;
    if (rotor.coupling == 0.0) continue;
    const Eigen::Vector3d& z = data.axis_world[i];
    std::array<double, kDof> c{};
    for (int j = 0; j < i; ++j) c[j] = z.dot(data.axis_world[j]);
    for (int j = 0; j < i; ++j) {
      data.mass_matrix(i, j) += rotor.coupling * c[j];
      data.mass_matrix(j, i) += rotor.coupling * c[j];
      for (int k = 0; k < i; ++k) data.mass_matrix(j, k) += rotor.axial_inertia * c[j] * c[k];
    }
  }
}

// The geared rotors' part of C, from the rotor as a body of inertia I_r z z^T with angular
// Jacobian J_r (columns z_j for j < i, N z_i): C_r = J_r^T I_r z z^T dJ_r + J_r^T (w_r x) I_r z z^T
// J_r = I_r (u w^T + v u^T), w_j = z_i . (w_j x z_j) and v_j = z_j . (w_(i-1) x z_i) for j < i
// (both 0 at j = i). Needs ForwardKinematicsVelocity.
void AddRotorCoriolis(const RobotModel& model, ModelData& data) {
  for (int i = 1; i < kDof; ++i) {
    const GearedRotor& rotor = model.joints()[i].rotor;
    if (rotor.coupling == 0.0) continue;
    const Eigen::Vector3d& z = data.axis_world[i];
    const Eigen::Vector3d spin = data.link_angular_velocity[i - 1].cross(z);  // dz_i/dt
    std::array<double, kDof> c{}, w{}, v{};
    for (int j = 0; j < i; ++j) {
      const Eigen::Vector3d& zj = data.axis_world[j];
      c[j] = z.dot(zj);
      w[j] = z.dot(data.link_angular_velocity[j].cross(zj));
      v[j] = zj.dot(spin);
    }
    for (int j = 0; j < i; ++j) {
      data.coriolis_matrix(i, j) += rotor.coupling * w[j];
      data.coriolis_matrix(j, i) += rotor.coupling * v[j];
      for (int k = 0; k < i; ++k) {
        data.coriolis_matrix(j, k) += rotor.axial_inertia * (c[j] * w[k] + v[j] * c[k]);
      }
    }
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
  AddRotorMass(model, data);
}

// C from the link Jacobians (Kane's form); needs ForwardKinematicsVelocity. Link i contributes
//   m_i Jv_ij . dJv_ik + z_j . (I_i dz_k + w_i x (I_i z_k)),  j, k <= i,
// and Jv_ij . X = z_j . (c_i x X) - (z_j x o_j) . X, so with the suffix sums over i >= l of
// P_ik = m_i c_i x dJv_ik + I_i dz_k + w_i x (I_i z_k) and Q_ik = m_i dJv_ik,
//   C_jk = z_j . P_k(max(j, k)) - (z_j x o_j) . Q_k(max(j, k)).
void CoriolisFromJacobians(const RobotModel& model, ModelData& data) {
  std::array<Eigen::Vector3d, kDof> dz, com, com_velocity, axis_moment;
  std::array<Eigen::Matrix3d, kDof> inertia;
  for (int i = 0; i < kDof; ++i) {
    const RigidBodyInertia& body = model.joints()[i].inertia;
    const Eigen::Matrix3d& rotation = data.link_pose_world[i].linear();
    const Eigen::Vector3d& origin = data.link_pose_world[i].translation();
    dz[i] = data.link_angular_velocity[i].cross(data.axis_world[i]);
    axis_moment[i] = data.axis_world[i].cross(origin);
    com[i] = origin + rotation * body.com;
    com_velocity[i] =
        data.origin_velocity[i] + data.link_angular_velocity[i].cross(com[i] - origin);
    inertia[i].noalias() = rotation * body.inertia_com * rotation.transpose();
  }
  for (int k = 0; k < kDof; ++k) {
    const Eigen::Vector3d& z = data.axis_world[k];
    const Eigen::Vector3d& o = data.link_pose_world[k].translation();
    Eigen::Vector3d p_sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d q_sum = Eigen::Vector3d::Zero();
    for (int i = kDof - 1; i >= k; --i) {
      const double mass = model.joints()[i].inertia.mass;
      const Eigen::Vector3d djv =
          mass * (dz[k].cross(com[i] - o) + z.cross(com_velocity[i] - data.origin_velocity[k]));
      p_sum += com[i].cross(djv) + inertia[i] * dz[k] +
               data.link_angular_velocity[i].cross(inertia[i] * z);
      q_sum += djv;
      if (i > k) {
        data.coriolis_matrix(i, k) = data.axis_world[i].dot(p_sum) - axis_moment[i].dot(q_sum);
      }
    }
    for (int j = 0; j <= k; ++j) {
      data.coriolis_matrix(j, k) = data.axis_world[j].dot(p_sum) - axis_moment[j].dot(q_sum);
    }
  }
  AddRotorCoriolis(model, data);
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
  std::array<double, kDof> rotor_torque;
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
    // The geared rotor of joint i on link i-1 (pure couple, massless): its angular momentum is
    // z (I_r z . w_(i-1) + (I_a / N) dq_i), and its drive takes the torque N z . n_rotor.
    const GearedRotor& rotor = model.joints()[i].rotor;
    rotor_torque[i] = rotor.coupling * z.dot(alpha) + rotor.armature * ddq[i];
    if (i > 0 && rotor.coupling != 0.0) {
      moment[i - 1] +=
          z * (rotor.axial_inertia * z.dot(alpha) + rotor.coupling * ddq[i]) +
          (rotor.axial_inertia * z.dot(omega) + rotor.coupling * dq[i]) * omega.cross(z);
    }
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
    data.rnea_torque[i] = data.axis_world[i].dot(n) + rotor_torque[i];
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

namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;

// Spatial vectors in world coordinates about the world origin: motion [w; v_O], force [n_O; f].
Vector6 MotionCross(const Vector6& v, const Vector6& u) {
  Vector6 r;
  r.head<3>() = v.head<3>().cross(u.head<3>());
  r.tail<3>() = v.head<3>().cross(u.tail<3>()) + v.tail<3>().cross(u.head<3>());
  return r;
}

Vector6 ForceCross(const Vector6& v, const Vector6& f) {
  Vector6 r;
  r.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  r.tail<3>() = v.head<3>().cross(f.tail<3>());
  return r;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& x) {
  Eigen::Matrix3d s;
  s << 0.0, -x.z(), x.y(), x.z(), 0.0, -x.x(), -x.y(), x.x(), 0.0;
  return s;
}

}  // namespace

Vector7 ForwardDynamics(const RobotModel& model, ModelData& data, const Vector7& q,
                        const Vector7& dq, const Vector7& tau) {
  // Featherstone's articulated-body algorithm with every spatial quantity in world coordinates
  // about the world origin, so that no coordinate transform is needed between links.
  ForwardKinematics(model, data, q);
  std::array<Vector6, kDof> axis, bias_acceleration, inertia_axis;  // S_i, c_i, U_i
  std::array<Matrix6, kDof> articulated_inertia;
  std::array<Vector6, kDof> articulated_bias;   // p^A_i
  std::array<double, kDof> pivot, joint_force;  // D_i, u_i
  Vector6 velocity = Vector6::Zero();
  Eigen::Vector3d parent_angular_velocity = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d& z = data.axis_world[i];
    const Eigen::Vector3d& o = data.link_pose_world[i].translation();
    axis[i] << z, o.cross(z);
    const Vector6 joint_velocity = axis[i] * dq[i];
    velocity += joint_velocity;
    bias_acceleration[i] = MotionCross(velocity, joint_velocity);
    const RigidBodyInertia& body = model.joints()[i].inertia;
    const Eigen::Matrix3d& rotation = data.link_pose_world[i].linear();
    const Eigen::Vector3d com = o + rotation * body.com;
    const Eigen::Matrix3d com_cross = Skew(com);
    Matrix6& inertia = articulated_inertia[i];
    inertia.topLeftCorner<3, 3>().noalias() = rotation * body.inertia_com * rotation.transpose();
    inertia.topLeftCorner<3, 3>().noalias() -= body.mass * com_cross * com_cross;
    inertia.topRightCorner<3, 3>() = body.mass * com_cross;
    inertia.bottomLeftCorner<3, 3>() = -body.mass * com_cross;
    inertia.bottomRightCorner<3, 3>() = body.mass * Eigen::Matrix3d::Identity();
    // I v from the blocks: [I_bar w + m c x v_O; m (v_O - c x w)]
    const Eigen::Vector3d w = velocity.head<3>();
    const Eigen::Vector3d v_origin = velocity.tail<3>();
    Vector6 momentum;
    momentum.head<3>().noalias() = inertia.topLeftCorner<3, 3>() * w;
    momentum.head<3>() += body.mass * com.cross(v_origin);
    momentum.tail<3>() = body.mass * (v_origin - com.cross(w));
    articulated_bias[i] = ForceCross(velocity, momentum);
    // The geared rotor of joint i rides on link i-1 as a pure rotational inertia I_r z z^T with
    // the bias couple (I_r z . w_(i-1) + (I_a / N) dq_i) w_(i-1) x z; its gear adds (I_a / N) z
    // per unit ddq_i to the force on link i-1 and I_a to the pivot.
    const GearedRotor& rotor = model.joints()[i].rotor;
    if (i > 0 && rotor.coupling != 0.0) {
      articulated_inertia[i - 1].topLeftCorner<3, 3>().noalias() +=
          rotor.axial_inertia * z * z.transpose();
      const Eigen::Vector3d parent_omega = parent_angular_velocity;
      articulated_bias[i - 1].head<3>() +=
          (rotor.axial_inertia * z.dot(parent_omega) + rotor.coupling * dq[i]) *
          parent_omega.cross(z);
    }
    parent_angular_velocity = velocity.head<3>();
  }
  for (int i = kDof - 1; i >= 0; --i) {
    const GearedRotor& rotor = model.joints()[i].rotor;
    inertia_axis[i].noalias() = articulated_inertia[i] * axis[i];
    pivot[i] = axis[i].dot(inertia_axis[i]) + rotor.armature;
    inertia_axis[i].head<3>() += rotor.coupling * data.axis_world[i];
    joint_force[i] = tau[i] - axis[i].dot(articulated_bias[i]);
    if (i == 0) break;
    // I^a = I^A - U U^T / D passes to the parent, with p^a = p^A + I^a c + U u / D
    const Vector6 scaled_axis = inertia_axis[i] / pivot[i];
    articulated_bias[i - 1] +=
        articulated_bias[i] + articulated_inertia[i] * bias_acceleration[i] +
        scaled_axis * (joint_force[i] - inertia_axis[i].dot(bias_acceleration[i]));
    articulated_inertia[i - 1] += articulated_inertia[i];
    articulated_inertia[i - 1].noalias() -= scaled_axis * inertia_axis[i].transpose();
  }
  Vector7 ddq;
  Vector6 acceleration;
  acceleration << Eigen::Vector3d::Zero(), -model.gravity();  // the base accelerates against g
  for (int i = 0; i < kDof; ++i) {
    acceleration += bias_acceleration[i];
    ddq[i] = (joint_force[i] - inertia_axis[i].dot(acceleration)) / pivot[i];
    acceleration += axis[i] * ddq[i];
  }
  return ddq;
}

namespace {

// One RK4 step of (q, dq) by dt with the accelerations of `acceleration(q, dq)`.
template <typename Acceleration>
void Rk4Step(Vector7& q, Vector7& dq, double dt, const Acceleration& acceleration) {
  const Vector7 a1 = acceleration(q, dq);
  const Vector7 v2 = dq + 0.5 * dt * a1;
  const Vector7 a2 = acceleration(q + 0.5 * dt * dq, v2);
  const Vector7 v3 = dq + 0.5 * dt * a2;
  const Vector7 a3 = acceleration(q + 0.5 * dt * v2, v3);
  const Vector7 v4 = dq + dt * a3;
  const Vector7 a4 = acceleration(q + dt * v3, v4);
  q += dt / 6.0 * (dq + 2.0 * v2 + 2.0 * v3 + v4);
  dq += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

}  // namespace

void IntegrateRk4(const RobotModel& model, ModelData& data, Vector7& q, Vector7& dq,
                  const Vector7& tau_net, double dt) {
  Rk4Step(q, dq, dt, [&](const Vector7& qs, const Vector7& dqs) {
    return ForwardDynamics(model, data, qs, dqs, tau_net);
  });
}

void IntegrateRk4(const RobotModel& model, ModelData& data, Vector7& q, Vector7& dq,
                  const Vector7& tau_net, double dt,
                  const std::function<Vector7(const Vector7& q, const Vector7& dq)>& extra_torque) {
  Rk4Step(q, dq, dt, [&](const Vector7& qs, const Vector7& dqs) {
    return ForwardDynamics(model, data, qs, dqs, tau_net + extra_torque(qs, dqs));
  });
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
