// The robot as its URDF describes it, read once and checked: the kinematic tree, the inertias,
// the drives (hrisim's <drive> extension), the limits, and the visual and collision geometry with
// their mesh files found (one rule for mesh paths, package:// included). The model (RobotModel),
// the Bullet world and the renderer are each built from one RobotDescription. Lengths in m, the
// link frames as the URDF places them.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hrisim/control/robot_model.h"

namespace hrisim::control {

enum class GeometryShape { kBox, kCylinder, kSphere, kMesh };

/// The shape of one <visual> or <collision>, placed in its link's frame.
struct GeometryDescription {
  GeometryShape shape = GeometryShape::kBox;
  /// kBox: the edges; kCylinder: (radius, radius, length), its axis along z; kSphere: the radius
  /// three times; m. kMesh: the file's scale per axis.
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  std::string mesh_file;  ///< kMesh: the file as ResolveMeshPath finds it
  std::string mesh_uri;   ///< kMesh: the filename as the URDF writes it
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< link frame to the shape's frame
};

/// One <visual>: its shape and, when it has a material with a colour, that colour.
struct VisualDescription {
  GeometryDescription geometry;
  std::optional<Eigen::Vector4d> rgba;  ///< red, green, blue, alpha in [0, 1]
};

/// A link's <inertial>: mass, kg; the frame of the centre of mass in the link frame; the inertia
/// about the centre of mass in that frame, kg m^2 (symmetric, positive definite when mass > 0).
struct InertialDescription {
  double mass = 0.0;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

/// One <link>.
struct LinkDescription {
  std::string name;
  std::optional<InertialDescription> inertial;
  std::vector<VisualDescription> visuals;
  std::vector<GeometryDescription> collisions;
  int parent_joint = -1;          ///< index in RobotDescription::joints(); -1 for the root
  std::vector<int> child_joints;  ///< indices in RobotDescription::joints(), by joint name
};

enum class JointType { kRevolute, kContinuous, kPrismatic, kFixed, kFloating, kPlanar };

/// A joint's <drive> (hrisim's extension; other URDF readers ignore it).
struct DriveDescription {
  double reflected_inertia = 0.0;  ///< the rotor's inertia reflected to the joint, kg m^2
  double gear_ratio = 0.0;         ///< N: the rotor turns N times per joint turn; 0 when not given
  double coulomb_friction = 0.0;   ///< N m
  double viscous_friction = 0.0;   ///< N m s/rad
};

/// One <joint>.
struct JointDescription {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;  ///< index in RobotDescription::links()
  int child_link = -1;   ///< index in RobotDescription::links()
  /// Parent link frame to the child link frame at joint position zero.
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  /// Unit axis in the child frame (revolute, continuous and prismatic joints).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  std::optional<JointLimits> limits;  ///< rad, rad/s and N m (m, m/s and N for prismatic)
  std::optional<DriveDescription> drive;
};

/// A URDF read once and checked (ModelError naming the element and the field otherwise): numbers
/// finite and within bounds, inertias positive definite, revolute joints with limits and an axis,
/// one tree (no loops, one parent per link), every <drive> well formed.
class RobotDescription {
 public:
  /// Reads a URDF file; mesh paths are found from its folder. Throws ModelError ("URDF file PATH:
  /// ...").
  static RobotDescription FromUrdfFile(const std::string& path);
  /// Parses URDF text; relative mesh paths are taken against `base_dir`. Throws ModelError.
  static RobotDescription FromUrdfString(const std::string& urdf_xml,
                                         const std::filesystem::path& base_dir = {});

  /// The robot's name (<robot name>).
  const std::string& name() const { return name_; }
  /// The URDF file it was read from; "" for text.
  const std::string& source() const { return source_; }
  /// The links in name order.
  const std::vector<LinkDescription>& links() const { return links_; }
  /// The joints in name order.
  const std::vector<JointDescription>& joints() const { return joints_; }
  /// Index of the root link in links().
  int root() const { return root_; }
  /// Index of the link named `name` in links(), -1 when there is none.
  int FindLink(const std::string& name) const;
  /// The link that carries link `link` through fixed joints (itself when its parent joint moves
  /// or it is the root), and the pose of `link` in that carrier's frame.
  int Carrier(int link, Eigen::Isometry3d* carrier_to_link) const;
  /// Moving (not fixed) joints between the root and link `link`.
  int MovingJointsAbove(int link) const;

 private:
  RobotDescription() = default;
  friend class RobotDescriptionReader;
  std::string name_;
  std::string source_;
  std::vector<LinkDescription> links_;
  std::vector<JointDescription> joints_;
  int root_ = -1;
};

/// A URDF mesh filename as a path: a file:// prefix dropped, relative paths against `urdf_dir`;
/// package://PACKAGE/REST is REST in `urdf_dir` or the first of its parent folders that holds it
/// (`urdf_dir`/REST when none does).
std::string ResolveMeshPath(const std::string& filename, const std::filesystem::path& urdf_dir);

}  // namespace hrisim::control
