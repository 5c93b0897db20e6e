// The visuals of a robot description as the renderer draws them: each one's geometry, the moving
// link that carries it (through fixed joints) and its fixed offset from that link's frame.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "hrisim/control/robot_description.h"

namespace hrisim::render::detail {

/// One <visual> of the robot.
struct RobotVisual {
  control::GeometryShape shape = control::GeometryShape::kBox;
  std::string mesh_file;  ///< resolved path (kMesh)
  /// Mesh scale per axis (kMesh), box edges, cylinder (radius, radius, length), sphere radius x 3;
  /// m.
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  int link = -1;  ///< -1 the base (root), 0..6 the moving links
  Eigen::Isometry3d link_to_visual = Eigen::Isometry3d::Identity();  ///< m, link frame
  Eigen::Vector3f colour = Eigen::Vector3f(0.6f, 0.6f, 0.6f);        ///< RGB in [0, 1]
  bool fixed_child = false;  ///< on a link fixed to its carrier (e.g. the tool on link_7)
};

/// The visuals of `robot` carried by the base or the first seven moving links, link by link in
/// name order; false with `*error` when there are none.
bool RobotVisuals(const control::RobotDescription& robot, std::vector<RobotVisual>& visuals,
                  std::string* error);

}  // namespace hrisim::render::detail
