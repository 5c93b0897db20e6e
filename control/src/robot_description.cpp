// RobotDescription: a URDF read through tinyxml2 (the joint tree's shape, the <drive> elements)
// and urdfdom (everything else), checked field by field.
#include "hrisim/control/robot_description.h"

#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

namespace hrisim::control {
namespace {

// The transform of a URDF `<origin>`: parent frame to child frame, metres; the quaternion is
// normalised.
Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

bool AllFinite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Bounds that keep every product of the model finite (a 7-joint arm is far inside them).
constexpr double kMaxOffset = 100.0;      // m, each component of an <origin xyz>, each length
constexpr double kMaxMass = 1e6;          // kg
constexpr double kMaxInertia = 1e6;       // kg m^2, each component of an <inertia>
constexpr double kMaxMeshScale = 1000.0;  // each component of a <mesh scale>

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

// The <inertial> of `link`; throws on bad numbers.
InertialDescription ReadInertial(const urdf::Link& link) {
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
  InertialDescription out;
  out.mass = in.mass;
  out.origin = ToIsometry(in.origin);
  out.inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (in.mass > 0.0 &&
      out.inertia.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff() <= 0.0) {
    throw ModelError("link " + link.name + ": inertia tensor must be positive definite");
  }
  return out;
}

// Throws unless `value` (m) is finite and in (0, kMaxOffset].
void CheckLength(double value, const std::string& what) {
  if (!std::isfinite(value) || !(value > 0.0) || value > kMaxOffset) {
    std::ostringstream msg;
    msg << what << ": " << value << " m must be finite and in (0, " << kMaxOffset << "] m";
    throw ModelError(msg.str());
  }
}

// The shape of a <visual> or <collision> (`what` names it); throws on bad numbers.
GeometryDescription ReadGeometry(const urdf::Geometry& geometry, const urdf::Pose& origin,
                                 const std::string& what, const std::filesystem::path& base_dir) {
  CheckOrigin(origin, what);
  GeometryDescription out;
  out.origin = ToIsometry(origin);
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(geometry);
      out.shape = GeometryShape::kBox;
      out.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
      for (int k = 0; k < 3; ++k) CheckLength(out.size[k], what + " <box size>");
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
      out.shape = GeometryShape::kCylinder;
      CheckLength(cylinder.radius, what + " <cylinder radius>");
      CheckLength(cylinder.length, what + " <cylinder length>");
      out.size = Eigen::Vector3d(cylinder.radius, cylinder.radius, cylinder.length);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& sphere = static_cast<const urdf::Sphere&>(geometry);
      out.shape = GeometryShape::kSphere;
      CheckLength(sphere.radius, what + " <sphere radius>");
      out.size = Eigen::Vector3d::Constant(sphere.radius);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(geometry);
      out.shape = GeometryShape::kMesh;
      out.size = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      if (!out.size.allFinite() || out.size.cwiseAbs().minCoeff() == 0.0 ||
          out.size.cwiseAbs().maxCoeff() > kMaxMeshScale) {
        std::ostringstream msg;
        msg << what << " <mesh scale>: (" << out.size.x() << ", " << out.size.y() << ", "
            << out.size.z() << ") must be finite and non-zero, each within " << kMaxMeshScale;
        throw ModelError(msg.str());
      }
      if (mesh.filename.empty()) throw ModelError(what + " <mesh filename>: empty");
      out.mesh_uri = mesh.filename;
      out.mesh_file = ResolveMeshPath(mesh.filename, base_dir);
      break;
    }
    default:
      throw ModelError(what + ": unknown geometry");
  }
  return out;
}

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

// The <drive reflected_inertia="..." gear_ratio="..." coulomb_friction="..."
// viscous_friction="..."/> element of each joint, by joint name. Throws ModelError on a malformed
// value.
std::map<std::string, DriveDescription> ReadDrives(const tinyxml2::XMLDocument& doc) {
  std::map<std::string, DriveDescription> drives;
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
    DriveDescription d;
    d.reflected_inertia = DriveAttribute(*drive, name, "reflected_inertia", "kg m^2", 100.0, true);
    d.coulomb_friction = DriveAttribute(*drive, name, "coulomb_friction", "N m", 1000.0, false);
    d.viscous_friction =
        DriveAttribute(*drive, name, "viscous_friction", "N m s/rad", 1000.0, false);
    d.gear_ratio = DriveAttribute(*drive, name, "gear_ratio", "", 10000.0, false, 1.0);
    drives[name] = d;
  }
  return drives;
}

// Refuses joints that make a loop (a link its own ancestor) or give a link two parents, as urdfdom
// reads them: each joint of <robot> links its <parent link> to its <child link>. urdfdom would
// build a loop into shared pointers that are never freed, and a walk from a link to the root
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

// Refuses a link whose <visual> or <collision> elements urdfdom did not all keep: it drops one
// whose numbers or shape it cannot read (and only logs it).
void CheckElementsKept(const tinyxml2::XMLDocument& doc, const urdf::ModelInterface& urdf) {
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) return;
  for (const tinyxml2::XMLElement* link = robot->FirstChildElement("link"); link;
       link = link->NextSiblingElement("link")) {
    const char* name = link->Attribute("name");
    const urdf::LinkConstSharedPtr parsed = name ? urdf.getLink(name) : nullptr;
    if (!parsed) continue;  // urdfdom says so
    for (const char* element : {"visual", "collision"}) {
      std::size_t written = 0;
      for (const tinyxml2::XMLElement* e = link->FirstChildElement(element); e;
           e = e->NextSiblingElement(element)) {
        ++written;
      }
      const std::size_t kept =
          element[0] == 'v' ? parsed->visual_array.size() : parsed->collision_array.size();
      if (kept < written) {
        throw ModelError(std::string("link ") + name + ": a <" + element +
                         "> that cannot be read (a value that is not a number, or no known "
                         "geometry)");
      }
    }
  }
}

JointType ToJointType(const urdf::Joint& joint) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
      return JointType::kRevolute;
    case urdf::Joint::CONTINUOUS:
      return JointType::kContinuous;
    case urdf::Joint::PRISMATIC:
      return JointType::kPrismatic;
    case urdf::Joint::FIXED:
      return JointType::kFixed;
    case urdf::Joint::FLOATING:
      return JointType::kFloating;
    case urdf::Joint::PLANAR:
      return JointType::kPlanar;
    default:
      throw ModelError("joint " + joint.name + ": unknown type");
  }
}

}  // namespace

// Builds a RobotDescription from urdfdom's model and the <drive> elements.
class RobotDescriptionReader {
 public:
  static RobotDescription Read(const std::string& urdf_xml, const std::filesystem::path& base_dir) {
    // tinyxml2 reads the text once; urdfdom (its own XML parser) reads it as tinyxml2 prints it
    // back, so that the joint tree checked here is the one urdfdom builds.
    tinyxml2::XMLDocument doc;
    if (doc.Parse(urdf_xml.c_str(), urdf_xml.size()) != tinyxml2::XML_SUCCESS) {
      throw ModelError(std::string("not a valid URDF (not well-formed XML: ") + doc.ErrorStr() +
                       ")");
    }
    CheckJointTree(doc);
    tinyxml2::XMLPrinter printed;
    doc.Print(&printed);
    const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(printed.CStr());
    if (!urdf) throw ModelError("not a valid URDF (urdfdom could not parse it)");
    const auto root = urdf->getRoot();
    if (!root) throw ModelError("URDF has no root link");
    CheckElementsKept(doc, *urdf);
    std::map<std::string, DriveDescription> drives = ReadDrives(doc);

    RobotDescription out;
    out.name_ = urdf->getName();
    std::map<std::string, int> link_index, joint_index;
    for (const auto& [name, link] : urdf->links_) {
      link_index[name] = static_cast<int>(link_index.size());
    }
    for (const auto& [name, joint] : urdf->joints_) {
      joint_index[name] = static_cast<int>(joint_index.size());
    }
    out.root_ = link_index.at(root->name);
    for (const auto& [name, joint] : urdf->joints_) out.joints_.push_back(ReadJoint(*joint));
    for (JointDescription& joint : out.joints_) {
      const urdf::Joint& source = *urdf->joints_.at(joint.name);
      const auto parent = link_index.find(source.parent_link_name);
      const auto child = link_index.find(source.child_link_name);
      if (parent == link_index.end() || child == link_index.end()) {
        throw ModelError("joint " + joint.name + ": unknown parent or child link");
      }
      joint.parent_link = parent->second;
      joint.child_link = child->second;
      const auto drive = drives.find(joint.name);
      if (drive != drives.end()) {
        joint.drive = drive->second;
        drives.erase(drive);
      }
    }
    if (!drives.empty()) {
      throw ModelError("joint " + drives.begin()->first +
                       ": a <drive> on a joint that is not one "
                       "of the URDF's joints");
    }
    for (const auto& [name, link] : urdf->links_) {
      out.links_.push_back(ReadLink(*urdf, *link, base_dir, joint_index));
    }
    return out;
  }

 private:
  static JointDescription ReadJoint(const urdf::Joint& joint) {
    JointDescription out;
    out.name = joint.name;
    out.type = ToJointType(joint);
    CheckOrigin(joint.parent_to_joint_origin_transform, "joint " + joint.name);
    out.origin = ToIsometry(joint.parent_to_joint_origin_transform);
    if (out.type == JointType::kRevolute || out.type == JointType::kContinuous ||
        out.type == JointType::kPrismatic) {
      const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
      // stableNorm: norm() of (0, 0, 1e200) overflows, and dividing by it would give a zero axis.
      const double axis_norm = axis.allFinite() ? axis.stableNorm() : 0.0;
      if (!(axis_norm >= 1e-9) || !std::isfinite(axis_norm)) {
        throw ModelError("joint " + joint.name + ": axis must be a non-zero finite vector");
      }
      out.axis = axis / axis_norm;
    }
    if (out.type == JointType::kRevolute) {
      if (!joint.limits)
        throw ModelError("joint " + joint.name + ": revolute joint without <limit>");
      const urdf::JointLimits& lim = *joint.limits;
      if (!AllFinite({lim.lower, lim.upper, lim.velocity, lim.effort}) || lim.lower >= lim.upper ||
          lim.velocity <= 0.0 || lim.effort <= 0.0) {
        std::ostringstream msg;
        msg << "joint " << joint.name << ": limits must be finite with lower < upper, velocity > 0"
            << " and effort > 0 (got lower " << lim.lower << ", upper " << lim.upper
            << ", velocity " << lim.velocity << ", effort " << lim.effort << ")";
        throw ModelError(msg.str());
      }
    }
    if (joint.limits) {
      out.limits = JointLimits{joint.limits->lower, joint.limits->upper, joint.limits->velocity,
                               joint.limits->effort};
    }
    return out;
  }

  static LinkDescription ReadLink(const urdf::ModelInterface& urdf, const urdf::Link& link,
                                  const std::filesystem::path& base_dir,
                                  const std::map<std::string, int>& joint_index) {
    LinkDescription out;
    out.name = link.name;
    if (link.inertial) out.inertial = ReadInertial(link);
    std::vector<urdf::VisualSharedPtr> visuals = link.visual_array;
    if (visuals.empty() && link.visual) visuals.push_back(link.visual);
    for (const urdf::VisualSharedPtr& visual : visuals) {
      if (!visual || !visual->geometry) continue;
      VisualDescription v;
      v.geometry = ReadGeometry(*visual->geometry, visual->origin,
                                "link " + link.name + " <visual>", base_dir);
      urdf::MaterialSharedPtr material = visual->material;
      if (!material && !visual->material_name.empty()) {
        material = urdf.getMaterial(visual->material_name);
      }
      if (material) {
        v.rgba = Eigen::Vector4d(material->color.r, material->color.g, material->color.b,
                                 material->color.a);
      }
      out.visuals.push_back(std::move(v));
    }
    std::vector<urdf::CollisionSharedPtr> collisions = link.collision_array;
    if (collisions.empty() && link.collision) collisions.push_back(link.collision);
    for (const urdf::CollisionSharedPtr& collision : collisions) {
      if (!collision || !collision->geometry) continue;
      out.collisions.push_back(ReadGeometry(*collision->geometry, collision->origin,
                                            "link " + link.name + " <collision>", base_dir));
    }
    if (link.parent_joint) out.parent_joint = joint_index.at(link.parent_joint->name);
    for (const auto& joint : link.child_joints) {
      out.child_joints.push_back(joint_index.at(joint->name));
    }
    return out;
  }
};

RobotDescription RobotDescription::FromUrdfFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw ModelError("URDF file " + path + ": cannot be opened");
  std::stringstream text;
  text << file.rdbuf();
  try {
    RobotDescription description =
        FromUrdfString(text.str(), std::filesystem::path(path).parent_path());
    description.source_ = path;
    return description;
  } catch (const ModelError& e) {
    throw ModelError("URDF file " + path + ": " + e.what());
  }
}

RobotDescription RobotDescription::FromUrdfString(const std::string& urdf_xml,
                                                  const std::filesystem::path& base_dir) {
  return RobotDescriptionReader::Read(urdf_xml, base_dir);
}

int RobotDescription::FindLink(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int RobotDescription::Carrier(int link, Eigen::Isometry3d* carrier_to_link) const {
  Eigen::Isometry3d to_carrier = Eigen::Isometry3d::Identity();
  while (links_[link].parent_joint >= 0) {
    const JointDescription& joint = joints_[links_[link].parent_joint];
    if (joint.type != JointType::kFixed) break;
    to_carrier = joint.origin * to_carrier;
    link = joint.parent_link;
  }
  if (carrier_to_link) *carrier_to_link = to_carrier;
  return link;
}

int RobotDescription::MovingJointsAbove(int link) const {
  int moving = 0;
  for (int j = links_[link].parent_joint; j >= 0; j = links_[joints_[j].parent_link].parent_joint) {
    if (joints_[j].type != JointType::kFixed) ++moving;
  }
  return moving;
}

std::string ResolveMeshPath(const std::string& filename, const std::filesystem::path& urdf_dir) {
  namespace fs = std::filesystem;
  std::string name = filename;
  if (name.rfind("file://", 0) == 0) name = name.substr(7);
  if (name.rfind("package://", 0) == 0) {
    std::string rest = name.substr(10);
    const size_t slash = rest.find('/');
    rest = slash == std::string::npos ? rest : rest.substr(slash + 1);
    std::error_code ec;
    for (fs::path dir = urdf_dir; !dir.empty(); dir = dir.parent_path()) {
      if (fs::exists(dir / rest, ec)) return (dir / rest).string();
      if (dir == dir.parent_path()) break;
    }
    return (urdf_dir / rest).string();
  }
  const fs::path p(name);
  return p.is_absolute() ? name : (urdf_dir / p).string();
}

}  // namespace hrisim::control
