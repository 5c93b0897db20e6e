// RobotModel: the constant 7-joint chain model, built from a RobotDescription.
#include "hrisim/control/robot_model.h"

#include <cmath>
#include <string>
#include <vector>

#include "hrisim/control/robot_description.h"

namespace hrisim::control {
namespace {

// Adds `body` (already expressed in the accumulating frame) to `sum` (parallel-axis theorem).
void AccumulateInertia(RigidBodyInertia& sum, const RigidBodyInertia& body) {
  const double total = sum.mass + body.mass;
  if (total <= 0.0) return;
  const Eigen::Vector3d com = (sum.mass * sum.com + body.mass * body.com) / total;
  auto shifted = [&com](const RigidBodyInertia& b) {
    const Eigen::Vector3d d = b.com - com;
    return Eigen::Matrix3d(b.inertia_com + b.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() -
                                                     d * d.transpose()));
  };
  sum.inertia_com = shifted(sum) + shifted(body);
  sum.com = com;
  sum.mass = total;
}

// The inertial of `link` expressed in the frame `frame_to_link` maps from.
RigidBodyInertia LinkInertia(const LinkDescription& link, const Eigen::Isometry3d& frame_to_link) {
  RigidBodyInertia body;
  if (!link.inertial) return body;
  const Eigen::Isometry3d frame_to_inertial = frame_to_link * link.inertial->origin;
  body.mass = link.inertial->mass;
  body.com = frame_to_inertial.translation();
  const Eigen::Matrix3d& r = frame_to_inertial.linear();
  body.inertia_com = r * link.inertial->inertia * r.transpose();
  return body;
}

// Merges `link` and every link hanging from it by fixed joints, except through the chain's joint
// `skip` (-1: none).
void FoldFixedSubtree(const RobotDescription& robot, int link,
                      const Eigen::Isometry3d& frame_to_link, int skip, RigidBodyInertia& sum) {
  const LinkDescription& l = robot.links()[link];
  AccumulateInertia(sum, LinkInertia(l, frame_to_link));
  for (const int j : l.child_joints) {
    if (j == skip) continue;
    const JointDescription& joint = robot.joints()[j];
    if (joint.type != JointType::kFixed) {
      throw ModelError("joint " + joint.name +
                       ": only a serial chain to the tip frame is supported (moving branch found)");
    }
    FoldFixedSubtree(robot, joint.child_link, frame_to_link * joint.origin, -1, sum);
  }
}

}  // namespace

RobotModel RobotModel::FromUrdfFile(const std::string& path, const std::string& tip_frame) {
  return FromDescription(RobotDescription::FromUrdfFile(path), tip_frame);
}

RobotModel RobotModel::FromUrdfString(const std::string& urdf_xml, const std::string& tip_frame) {
  return FromDescription(RobotDescription::FromUrdfString(urdf_xml), tip_frame);
}

RobotModel RobotModel::FromDescription(const RobotDescription& robot,
                                       const std::string& tip_frame) {
  if (robot.source().empty()) return BuildFromDescription(robot, tip_frame);
  try {
    return BuildFromDescription(robot, tip_frame);
  } catch (const ModelError& e) {
    throw ModelError("URDF file " + robot.source() + ": " + e.what());
  }
}

RobotModel RobotModel::BuildFromDescription(const RobotDescription& robot,
                                            const std::string& tip_frame) {
  const int root = robot.root();
  const int tip = robot.FindLink(tip_frame);
  if (tip < 0) throw ModelError("URDF has no link named '" + tip_frame + "' (the tip frame)");

  // The path of joints from the root down to the tip.
  std::vector<int> path;
  for (int link = tip; link != root;) {
    const int joint = robot.links()[link].parent_joint;
    if (joint < 0) {
      throw ModelError("link " + robot.links()[link].name + " is not connected to the root");
    }
    path.insert(path.begin(), joint);
    link = robot.joints()[joint].parent_link;
  }

  RobotModel model;
  model.base_link_name_ = robot.links()[root].name;
  model.tip_frame_name_ = tip_frame;
  int current = -1;  // moving link that absorbs inertias; -1 = the fixed base
  Eigen::Isometry3d frame_to_link = Eigen::Isometry3d::Identity();
  RigidBodyInertia base_sum;  // the base's own inertia is not used by the dynamics
  int link = root;
  for (std::size_t k = 0; k <= path.size(); ++k) {
    const int next_index = k < path.size() ? path[k] : -1;
    RigidBodyInertia& sum = current >= 0 ? model.joints_[current].link_inertia : base_sum;
    FoldFixedSubtree(robot, link, frame_to_link, next_index, sum);
    if (next_index < 0) break;
    const JointDescription& next = robot.joints()[next_index];
    if (next.type == JointType::kFixed) {
      frame_to_link = frame_to_link * next.origin;
    } else if (next.type == JointType::kRevolute) {
      if (current + 1 >= kDof) {
        throw ModelError("the chain to " + tip_frame + " has more than 7 revolute joints");
      }
      ++current;
      Joint& joint = model.joints_[current];
      joint.name = next.name;
      joint.link_name = robot.links()[next.child_link].name;
      joint.parent_to_joint = frame_to_link * next.origin;
      joint.axis = next.axis;
      joint.limits = *next.limits;
      if (next.drive) {
        joint.drive_inertia = next.drive->reflected_inertia;
        joint.coulomb_friction = next.drive->coulomb_friction;
        joint.viscous_friction = next.drive->viscous_friction;
        joint.gear_ratio = next.drive->gear_ratio;
      }
      frame_to_link = Eigen::Isometry3d::Identity();
    } else {
      throw ModelError("joint " + next.name + ": only revolute and fixed joints are supported");
    }
    link = next.child_link;
  }
  if (current + 1 != kDof) {
    throw ModelError("the chain to " + tip_frame + " has " + std::to_string(current + 1) +
                     " revolute joints; 7 are required");
  }
  for (const JointDescription& j : robot.joints()) {
    if (!j.drive) continue;
    bool known = false;
    for (const Joint& chain : model.joints_) known = known || chain.name == j.name;
    if (!known) {
      throw ModelError("joint " + j.name +
                       ": a <drive> on a joint that is not one of the chain's 7");
    }
  }
  model.last_link_to_tip_ = frame_to_link;
  model.UpdateJointInertias();
  return model;
}

int RobotModel::LinkIndex(const std::string& link_name) const {
  if (link_name == base_link_name_) return -1;
  for (int i = 0; i < kDof; ++i) {
    if (joints_[i].link_name == link_name) return i;
  }
  throw ModelError("unknown link '" + link_name + "'");
}

double RobotModel::moving_mass() const {
  double mass = 0.0;
  for (const Joint& j : joints_) mass += j.inertia.mass;
  return mass;
}

Vector7 RobotModel::lower_limits() const {
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = joints_[i].limits.lower;
  return v;
}

Vector7 RobotModel::upper_limits() const {
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = joints_[i].limits.upper;
  return v;
}

Vector7 RobotModel::velocity_limits() const {
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = joints_[i].limits.velocity;
  return v;
}

Vector7 RobotModel::effort_limits() const {
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = joints_[i].limits.effort;
  return v;
}

Vector7 RobotModel::drive_inertias() const {
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = joints_[i].drive_inertia;
  return v;
}

Vector7 RobotModel::gear_ratios() const {
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = joints_[i].gear_ratio;
  return v;
}

const char* DriveModelName(DriveModel drive_model) {
  return drive_model == DriveModel::kGeared ? "geared" : "folded";
}

Vector7 RobotModel::coulomb_frictions() const {
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = joints_[i].coulomb_friction;
  return v;
}

Vector7 RobotModel::viscous_frictions() const {
  Vector7 v;
  for (int i = 0; i < kDof; ++i) v[i] = joints_[i].viscous_friction;
  return v;
}

void RobotModel::UpdateJointInertias() {
  for (Joint& j : joints_) {
    j.inertia = j.link_inertia;
    j.rotor = GearedRotor{};
    if (drive_model_ == DriveModel::kFolded) {
      // A rotor on the joint axis adds inertia but no mass, so no parallel-axis term: its kinetic
      // energy is 0.5 I_a (w . axis)^2 with w the link's angular velocity.
      j.inertia.inertia_com += j.drive_inertia * j.axis * j.axis.transpose();
    } else {
      // A massless rotor on the parent link turning at w_parent . z + N dq: its kinetic energy is
      // 0.5 I_a dq^2 + (I_a / N) dq (z . w_parent) + 0.5 (I_a / N^2) (z . w_parent)^2.
      j.rotor.armature = j.drive_inertia;
      if (j.gear_ratio > 0.0) {
        j.rotor.coupling = j.drive_inertia / j.gear_ratio;
        j.rotor.axial_inertia = j.rotor.coupling / j.gear_ratio;
      }
    }
  }
}

RobotModel RobotModel::WithDriveModel(DriveModel drive_model) const {
  RobotModel changed = *this;
  changed.drive_model_ = drive_model;
  changed.UpdateJointInertias();
  return changed;
}

RobotModel RobotModel::WithMassError(double relative_error) const {
  if (!std::isfinite(relative_error) || relative_error <= -1.0) {
    throw ModelError("model_mass_error must be finite and > -1");
  }
  RobotModel scaled = *this;
  for (Joint& j : scaled.joints_) {
    j.link_inertia.mass *= 1.0 + relative_error;
    j.link_inertia.inertia_com *= 1.0 + relative_error;
    j.drive_inertia *= 1.0 + relative_error;
  }
  scaled.UpdateJointInertias();
  return scaled;
}

RobotModel RobotModel::WithDriveInertiaScale(double scale) const {
  if (!std::isfinite(scale) || scale < 0.0) {
    throw ModelError("drive_inertia_scale must be finite and >= 0");
  }
  RobotModel scaled = *this;
  for (Joint& j : scaled.joints_) j.drive_inertia *= scale;
  scaled.UpdateJointInertias();
  return scaled;
}

}  // namespace hrisim::control
