// libFuzzer: URDF text to the robot description and the robot model
// (control::RobotDescription::FromUrdfString, then RobotModel::FromDescription: what `hrisim model
// --urdf`, a scenario's `robot.urdf`, the Bullet world and the renderer all read). Only a
// ModelError may come out (what `hrisim model` and the scenario loader catch: exit 2 naming the
// fault). An accepted description must be finite: every link and joint frame, every inertia, and
// every visual and collision shape with a positive size (mesh: a non-zero scale and a file name).
// An accepted model must be physical and finite: unit joint axes, finite limits with lower < upper
// and positive speed and torque limits, finite frames, masses and inertias, and at three
// configurations within the limits finite kinematics and dynamics with a symmetric mass matrix.
#include <console_bridge/console.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hrisim/control/robot_description.h"
#include "hrisim/control/robot_model.h"

namespace {

using hrisim::control::GeometryDescription;
using hrisim::control::GeometryShape;
using hrisim::control::kDof;
using hrisim::control::ModelData;
using hrisim::control::RobotModel;
using hrisim::control::Vector7;

void Require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_urdf: accepted model violates: %s\n", what);
    std::abort();
  }
}

bool Finite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

void CheckGeometry(const GeometryDescription& g) {
  Require(Finite(g.origin) && g.origin.linear().isUnitary(1e-9), "shape frame finite, a rotation");
  Require(g.size.allFinite(), "shape size finite");
  if (g.shape == GeometryShape::kMesh) {
    Require(g.size.cwiseAbs().minCoeff() > 0.0 && !g.mesh_file.empty(), "mesh scale and file");
  } else {
    Require(g.size.minCoeff() > 0.0, "shape size positive");
  }
}

void CheckDescription(const hrisim::control::RobotDescription& robot) {
  const int links = static_cast<int>(robot.links().size());
  const int joints = static_cast<int>(robot.joints().size());
  Require(robot.root() >= 0 && robot.root() < links, "a root link");
  for (const hrisim::control::LinkDescription& link : robot.links()) {
    Require(link.parent_joint >= -1 && link.parent_joint < joints, "parent joint index");
    for (const int j : link.child_joints) Require(j >= 0 && j < joints, "child joint index");
    if (link.inertial) {
      Require(std::isfinite(link.inertial->mass) && link.inertial->mass >= 0.0, "link mass");
      Require(Finite(link.inertial->origin) && link.inertial->inertia.allFinite(), "inertia");
    }
    for (const auto& visual : link.visuals) CheckGeometry(visual.geometry);
    for (const GeometryDescription& collision : link.collisions) CheckGeometry(collision);
  }
  for (const hrisim::control::JointDescription& joint : robot.joints()) {
    Require(joint.parent_link >= 0 && joint.parent_link < links && joint.child_link >= 0 &&
                joint.child_link < links,
            "joint link indices");
    Require(Finite(joint.origin) && joint.axis.allFinite(), "joint frame and axis finite");
  }
  // Every link's walk to the root ends (the tree has no loop).
  for (int link = 0; link < links; ++link) {
    Require(robot.MovingJointsAbove(link) <= joints, "a walk to the root ends");
  }
}

void CheckModel(const RobotModel& model) {
  for (const hrisim::control::Joint& j : model.joints()) {
    Require(!j.name.empty() && !j.link_name.empty(), "joint and link names");
    Require(Finite(j.parent_to_joint), "joint frame finite");
    Require(j.parent_to_joint.linear().isUnitary(1e-9), "joint frame a rotation");
    Require(j.axis.allFinite() && std::abs(j.axis.norm() - 1.0) < 1e-9, "unit joint axis");
    const hrisim::control::JointLimits& l = j.limits;
    Require(std::isfinite(l.lower) && std::isfinite(l.upper) && l.lower < l.upper,
            "finite position limits, lower < upper");
    Require(std::isfinite(l.velocity) && l.velocity > 0.0, "speed limit > 0");
    Require(std::isfinite(l.effort) && l.effort > 0.0, "torque limit > 0");
    for (const hrisim::control::RigidBodyInertia* b : {&j.link_inertia, &j.inertia}) {
      Require(std::isfinite(b->mass) && b->mass >= 0.0, "mass finite, >= 0");
      Require(b->com.allFinite() && b->inertia_com.allFinite(), "centre of mass, inertia finite");
    }
    Require(std::isfinite(j.drive_inertia) && j.drive_inertia >= 0.0, "drive inertia");
    Require(std::isfinite(j.coulomb_friction) && std::isfinite(j.viscous_friction), "friction");
  }
  Require(Finite(model.last_link_to_tip()), "tip frame finite");
  Require(std::isfinite(model.moving_mass()), "moving mass finite");
  // Three configurations: the lower limits, the middle, the upper limits.
  ModelData data;
  const Vector7 lower = model.lower_limits(), upper = model.upper_limits();
  for (double s : {0.0, 0.5, 1.0}) {
    const Vector7 q = lower + s * (upper - lower);
    if (!q.allFinite()) continue;  // lower + (upper - lower) overflows only for limits ~1e308
    hrisim::control::ForwardKinematics(model, data, q);
    Require(Finite(data.tip_pose_world), "tip pose finite");
    Require(hrisim::control::ComputeTipJacobian(model, data, q).allFinite(), "Jacobian finite");
    const hrisim::control::Matrix7& b = hrisim::control::ComputeMassMatrix(model, data, q);
    Require(b.allFinite(), "mass matrix finite");
    Require((b - b.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + b.cwiseAbs().maxCoeff()),
            "mass matrix symmetric");
    Require(hrisim::control::ComputeGravity(model, data, q).allFinite(), "gravity finite");
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // urdfdom's messages
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto robot = hrisim::control::RobotDescription::FromUrdfString(text);
    CheckDescription(robot);
    CheckModel(RobotModel::FromDescription(robot));
  } catch (const hrisim::control::ModelError& e) {
    Require(e.what()[0] != '\0', "a ModelError says what is wrong");
  }
  return 0;
}
