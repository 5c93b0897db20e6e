// The static scene that the Bullet world collides with and the renderer draws: the table and the
// obstacle shapes. World frame z up, metres. Eigen only.
#pragma once

#include <Eigen/Core>
#include <string>

namespace hrisim::physics {

enum class ObstacleShape { kBox, kCylinder, kSphere, kMesh };

/// A static obstacle; all lengths in m, position in the world frame.
struct ObstacleDesc {
  std::string name;  ///< reported as Contact::other
  ObstacleShape shape = ObstacleShape::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: full extents
  double radius = 0.0;                             ///< cylinder (axis along z) and sphere
  double length = 0.0;                             ///< cylinder: full length along z
  std::string mesh_file;  ///< mesh: any file hrisim_mesh reads (a path); used as a convex hull
  double scale = 1.0;     ///< mesh: uniform scale of the file's coordinates
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< centre (mesh: the file's origin)
};

/// Full extents of the table, a box whose top face is the plane z = 0 (the arm's base stands on
/// it), m.
inline Eigen::Vector3d TableSize() { return {1.6, 1.6, 0.1}; }
/// Centre of the table box in the world frame, m.
inline Eigen::Vector3d TableCentre() { return {0.4, 0.0, -0.5 * TableSize().z()}; }

}  // namespace hrisim::physics
