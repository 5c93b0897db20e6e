// What the renderer draws, filled by its caller: the robot's link poses, the static items (the
// table, the obstacles; none: the floor), push arrows, the desired tool pose as a ghost, the
// target gizmo and the tool's path. Plain data; world frame z up, SI units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hrisim/control/robot_model.h"

namespace hrisim::render {

enum class ItemShape { kBox, kCylinder, kSphere, kMesh };

/// A static item, upright at `position` (axis-aligned).
struct SceneItem {
  ItemShape shape = ItemShape::kBox;
  /// kBox: the edges; kCylinder: (radius, radius, length), its axis along z; kSphere: the radius
  /// three times; m. kMesh: the file's scale per axis.
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  std::string mesh_file;  ///< kMesh: any file the mesh reader reads (drawn as a 0.1 m cube if not)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< centre (kMesh: the file's origin), m
};

/// What stands still. The renderer builds its meshes once per StaticScene object: give the same
/// one (the same shared_ptr) for as long as it holds.
struct StaticScene {
  /// A box whose top face the grid covers and the shadows fall on (its top at z = 0); without it
  /// the grid lies on the floor, z = 0.
  std::optional<SceneItem> table;
  std::vector<SceneItem> obstacles;  ///< pickable as "other" (link -2), cast shadows
};

/// A push arrow: it lies along `force` (N) and ends at `point` (m).
struct SceneArrow {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};

/// One picture's worth of the world.
struct Scene {
  std::uint64_t sequence = 0;  ///< the caller's number of this scene, handed on with its Frame
  double time = 0.0;           ///< s, the sim time it shows, handed on with its Frame
  std::array<Eigen::Isometry3d, control::kDof> link_poses;      ///< link frames, world
  Eigen::Isometry3d tool_pose = Eigen::Isometry3d::Identity();  ///< tool tip, world
  std::optional<Eigen::Isometry3d> ghost;  ///< the desired tool pose, drawn as a translucent tool
  std::optional<Eigen::Vector3d> gizmo;    ///< centre of the target gizmo, m (none: no gizmo)
  std::vector<SceneArrow> arrows;
  std::vector<Eigen::Vector3d> path;  ///< the tool's path, oldest first, m (a line through them)
  std::shared_ptr<const StaticScene> statics;  ///< nullptr: nothing but the floor
};

}  // namespace hrisim::render
