// RobotModel: reads a URDF through urdfdom into the constant 7-joint chain model.
#include "hrisim/control/robot_model.h"

#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "hrisim/control/urdf_pose.h"

namespace hrisim::control {
namespace {

bool AllFinite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Bounds that keep every product of the model finite (a 7-joint arm is far inside them).
constexpr double kMaxOffset = 100.0;  // m, each component of an <origin xyz>
constexpr double kMaxMass = 1e6;      // kg
constexpr double kMaxInertia = 1e6;   // kg m^2, each component of an <inertia>

// Throws unless the <origin> of `what` is finite with its offset within kMaxOffset.
void CheckOrigin(const urdf::Pose& pose, const std::string& what) {
  const urdf::Vector3& p = pose.position;
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
  pose.rotation.getQuaternion(x, y, z, w);
  if (!AllFinite({p.x, p.y, p.z, x, y, z, w})) {
    throw ModelError(what + " <origin>: xyz and rpy must be finite");
  }
  if (std::abs(p.x) > kMaxOffset || std::abs(p.y) > kMaxOffset || std::abs(p.z) > kMaxOffset) {
    std::ostringstream msg;
    msg << what << " <origin xyz>: (" << p.x << ", " << p.y << ", " << p.z
        << ") m; each component must lie within " << kMaxOffset << " m";
    throw ModelError(msg.str());
  }
}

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

// The inertial of `link` expressed in the frame `frame_to_link` maps from; throws on bad numbers.
RigidBodyInertia LinkInertia(const urdf::Link& link, const Eigen::Isometry3d& frame_to_link) {
  RigidBodyInertia body;
  if (!link.inertial) return body;
  const urdf::Inertial& in = *link.inertial;
  if (!AllFinite({in.mass, in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz}) || in.mass < 0.0 ||
      in.mass > kMaxMass) {
    std::ostringstream msg;
    msg << "link " << link.name << ": inertial mass " << in.mass << " kg must be finite, in [0, "
        << kMaxMass << "] kg, and its inertia finite";
    throw ModelError(msg.str());
  }
  for (double i : {in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz}) {
    if (std::abs(i) > kMaxInertia) {
      std::ostringstream msg;
      msg << "link " << link.name << ": <inertia> component " << i << " kg m^2 is beyond "
          << kMaxInertia << " kg m^2";
      throw ModelError(msg.str());
    }
  }
  CheckOrigin(in.origin, "link " + link.name + " <inertial>");
  Eigen::Matrix3d inertia;
  inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (in.mass > 0.0 && inertia.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff() <= 0.0) {
    throw ModelError("link " + link.name + ": inertia tensor must be positive definite");
  }
  const Eigen::Isometry3d frame_to_inertial = frame_to_link * ToIsometry(in.origin);
  body.mass = in.mass;
  body.com = frame_to_inertial.translation();
  const Eigen::Matrix3d& r = frame_to_inertial.linear();
  body.inertia_com = r * inertia * r.transpose();
  return body;
}

// Merges `link` and every link hanging from it by fixed joints, except the chain child `skip`.
void FoldFixedSubtree(const urdf::Link& link, const Eigen::Isometry3d& frame_to_link,
                      const urdf::Joint* skip, RigidBodyInertia& sum) {
  AccumulateInertia(sum, LinkInertia(link, frame_to_link));
  for (const auto& joint : link.child_joints) {
    if (joint.get() == skip) continue;
    if (joint->type != urdf::Joint::FIXED) {
      throw ModelError("joint " + joint->name +
                       ": only a serial chain to the tip frame is supported (moving branch found)");
    }
    urdf::LinkConstSharedPtr child;
    for (const auto& candidate : link.child_links) {
      if (candidate->name == joint->child_link_name) child = candidate;
    }
    if (!child) continue;
    CheckOrigin(joint->parent_to_joint_origin_transform, "joint " + joint->name);
    FoldFixedSubtree(*child, frame_to_link * ToIsometry(joint->parent_to_joint_origin_transform),
                     nullptr, sum);
  }
}

// One joint's <drive> element: hrisim's URDF extension, ignored by urdfdom.
struct DriveElement {
  std::string joint;
  double reflected_inertia = 0.0;  // kg m^2
  double coulomb_friction = 0.0;   // N m
  double viscous_friction = 0.0;   // N m s/rad
  double gear_ratio = 0.0;         // 0: not given
};

// Reads attribute `name` of `drive` as a number in [min, max] (0 when absent and optional).
double DriveAttribute(const tinyxml2::XMLElement& drive, const std::string& joint, const char* name,
                      const char* unit, double max, bool required, double min = 0.0) {
  const char* text = drive.Attribute(name);
  const std::string where = "joint " + joint + " <drive " + name + ">: ";
  if (!text) {
    if (required) throw ModelError(where + "missing (" + unit + ", >= 0)");
    return 0.0;
  }
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value) || value < min || value > max) {
    std::ostringstream msg;
    msg << where << "'" << text << "' is not a number in [" << min << ", " << max << "]"
        << (*unit ? " " : "") << unit;
    throw ModelError(msg.str());
  }
  return value;
}

// The <drive reflected_inertia="..." coulomb_friction="..." viscous_friction="..."/> element of
// each joint. Throws ModelError on a malformed value.
std::vector<DriveElement> ReadDrives(const tinyxml2::XMLDocument& doc) {
  std::vector<DriveElement> drives;
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) return drives;
  for (const tinyxml2::XMLElement* joint = robot->FirstChildElement("joint"); joint;
       joint = joint->NextSiblingElement("joint")) {
    const char* name = joint->Attribute("name");
    const tinyxml2::XMLElement* drive = joint->FirstChildElement("drive");
    if (!name || !drive) continue;
    if (drive->NextSiblingElement("drive")) {
      throw ModelError(std::string("joint ") + name + ": more than one <drive> element");
    }
    DriveElement d;
    d.joint = name;
    d.reflected_inertia = DriveAttribute(*drive, name, "reflected_inertia", "kg m^2", 100.0, true);
    d.coulomb_friction = DriveAttribute(*drive, name, "coulomb_friction", "N m", 1000.0, false);
    d.viscous_friction =
        DriveAttribute(*drive, name, "viscous_friction", "N m s/rad", 1000.0, false);
    d.gear_ratio = DriveAttribute(*drive, name, "gear_ratio", "", 10000.0, false, 1.0);
    drives.push_back(d);
  }
  return drives;
}

// Refuses joints that make a loop (a link its own ancestor) or give a link two parents, as urdfdom
// reads them: each joint of <robot> links its <parent link> to its <child link>. urdfdom would
// build a loop into shared pointers that are never freed, and the walk from the tip to the root
// would not end.
void CheckJointTree(const tinyxml2::XMLDocument& doc) {
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) return;                                                    // urdfdom says so
  std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child: parent, joint
  for (const tinyxml2::XMLElement* joint = robot->FirstChildElement("joint"); joint;
       joint = joint->NextSiblingElement("joint")) {
    const tinyxml2::XMLElement* parent = joint->FirstChildElement("parent");
    const tinyxml2::XMLElement* child = joint->FirstChildElement("child");
    const char* parent_link = parent ? parent->Attribute("link") : nullptr;
    const char* child_link = child ? child->Attribute("link") : nullptr;
    if (!parent_link || !child_link) continue;  // urdfdom says so
    const std::string name = joint->Attribute("name") ? joint->Attribute("name") : "";
    const auto [it, added] = parent_of.emplace(child_link, std::make_pair(parent_link, name));
    if (!added) {
      throw ModelError("joint " + name + ": link " + child_link + " already hangs from joint " +
                       it->second.second + " (a link has one parent joint)");
    }
  }
  std::map<std::string, int> state;  // 1: on the walk in progress, 2: leads to a root
  for (const auto& [start, unused] : parent_of) {
    std::vector<std::string> walk;
    std::string link = start;
    while (state[link] == 0) {
      state[link] = 1;
      walk.push_back(link);
      const auto up = parent_of.find(link);
      if (up == parent_of.end()) break;
      link = up->second.first;
      if (state[link] == 1) {
        throw ModelError("joint " + parent_of.at(walk.back()).second + ": link " + link +
                         " is its own ancestor (the joints make a loop)");
      }
    }
    for (const std::string& l : walk) state[l] = 2;
  }
}

}  // namespace

RobotModel RobotModel::FromUrdfFile(const std::string& path, const std::string& tip_frame) {
  std::ifstream file(path);
  if (!file) throw ModelError("URDF file " + path + ": cannot be opened");
  std::stringstream text;
  text << file.rdbuf();
  try {
    return FromUrdfString(text.str(), tip_frame);
  } catch (const ModelError& e) {
    throw ModelError("URDF file " + path + ": " + e.what());
  }
}

RobotModel RobotModel::FromUrdfString(const std::string& urdf_xml, const std::string& tip_frame) {
  // tinyxml2 reads the text once; urdfdom (its own XML parser) reads it as tinyxml2 prints it
  // back, so that the joint tree checked here is the one urdfdom builds.
  tinyxml2::XMLDocument doc;
  if (doc.Parse(urdf_xml.c_str(), urdf_xml.size()) != tinyxml2::XML_SUCCESS) {
    throw ModelError(std::string("not a valid URDF (not well-formed XML: ") + doc.ErrorStr() + ")");
  }
  CheckJointTree(doc);
  tinyxml2::XMLPrinter printed;
  doc.Print(&printed);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(printed.CStr());
  if (!urdf) throw ModelError("not a valid URDF (urdfdom could not parse it)");
  const auto root = urdf->getRoot();
  if (!root) throw ModelError("URDF has no root link");
  const auto tip = urdf->getLink(tip_frame);
  if (!tip) throw ModelError("URDF has no link named '" + tip_frame + "' (the tip frame)");

  // The path of joints from the root down to the tip.
  std::vector<const urdf::Joint*> path;
  for (auto link = tip; link != root;) {
    const auto joint = link->parent_joint;
    if (!joint) throw ModelError("link " + link->name + " is not connected to the root");
    path.insert(path.begin(), joint.get());
    link = urdf->getLink(joint->parent_link_name);
    if (!link) throw ModelError("joint " + joint->name + ": unknown parent link");
  }

  const std::vector<DriveElement> drives = ReadDrives(doc);
  RobotModel model;
  model.base_link_name_ = root->name;
  model.tip_frame_name_ = tip_frame;
  int current = -1;  // moving link that absorbs inertias; -1 = the fixed base
  Eigen::Isometry3d frame_to_link = Eigen::Isometry3d::Identity();
  RigidBodyInertia base_sum;  // the base's own inertia is not used by the dynamics
  auto link = root;
  for (std::size_t k = 0; k <= path.size(); ++k) {
    const urdf::Joint* next = k < path.size() ? path[k] : nullptr;
    RigidBodyInertia& sum = current >= 0 ? model.joints_[current].link_inertia : base_sum;
    FoldFixedSubtree(*link, frame_to_link, next, sum);
    if (!next) break;
    CheckOrigin(next->parent_to_joint_origin_transform, "joint " + next->name);
    const Eigen::Isometry3d origin = ToIsometry(next->parent_to_joint_origin_transform);
    if (next->type == urdf::Joint::FIXED) {
      frame_to_link = frame_to_link * origin;
    } else if (next->type == urdf::Joint::REVOLUTE) {
      if (current + 1 >= kDof) {
        throw ModelError("the chain to " + tip_frame + " has more than 7 revolute joints");
      }
      if (!next->limits)
        throw ModelError("joint " + next->name + ": revolute joint without <limit>");
      const urdf::JointLimits& lim = *next->limits;
      if (!AllFinite({lim.lower, lim.upper, lim.velocity, lim.effort}) || lim.lower >= lim.upper ||
          lim.velocity <= 0.0 || lim.effort <= 0.0) {
        std::ostringstream msg;
        msg << "joint " << next->name << ": limits must be finite with lower < upper, velocity > 0"
            << " and effort > 0 (got lower " << lim.lower << ", upper " << lim.upper
            << ", velocity " << lim.velocity << ", effort " << lim.effort << ")";
        throw ModelError(msg.str());
      }
      const Eigen::Vector3d axis(next->axis.x, next->axis.y, next->axis.z);
      // stableNorm: norm() of (0, 0, 1e200) overflows, and dividing by it would give a zero axis.
      const double axis_norm = axis.allFinite() ? axis.stableNorm() : 0.0;
      if (!(axis_norm >= 1e-9) || !std::isfinite(axis_norm)) {
        throw ModelError("joint " + next->name + ": axis must be a non-zero finite vector");
      }
      ++current;
      Joint& joint = model.joints_[current];
      joint.name = next->name;
      joint.link_name = next->child_link_name;
      joint.parent_to_joint = frame_to_link * origin;
      joint.axis = axis / axis_norm;
      joint.limits = {lim.lower, lim.upper, lim.velocity, lim.effort};
      for (const DriveElement& d : drives) {
        if (d.joint != joint.name) continue;
        joint.drive_inertia = d.reflected_inertia;
        joint.coulomb_friction = d.coulomb_friction;
        joint.viscous_friction = d.viscous_friction;
        joint.gear_ratio = d.gear_ratio;
      }
      frame_to_link = Eigen::Isometry3d::Identity();
    } else {
      throw ModelError("joint " + next->name + ": only revolute and fixed joints are supported");
    }
    link = urdf->getLink(next->child_link_name);
  }
  if (current + 1 != kDof) {
    throw ModelError("the chain to " + tip_frame + " has " + std::to_string(current + 1) +
                     " revolute joints; 7 are required");
  }
  for (const DriveElement& d : drives) {
    bool known = false;
    for (const Joint& j : model.joints_) known = known || j.name == d.joint;
    if (!known) {
      throw ModelError("joint " + d.joint +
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
