#include "picking.h"

namespace hrisim::render::detail {

PickResult ClassifyPick(unsigned id, const Eigen::Vector3d& point_world,
                        const std::array<Eigen::Isometry3d, control::kDof>& link_poses) {
  PickResult result;
  if (id == kIdBackground || id == kIdOverlay) return result;
  result.hit = true;
  result.point_world = point_world;
  result.point_link = point_world;
  if (id >= kIdGizmo0 && id < kIdGizmo0 + kGizmoHandles) {
    result.link_index = -2;
    result.gizmo = static_cast<int>(id - kIdGizmo0);
  } else if (id == kIdBase) {
    result.link_index = -1;
  } else if (id >= kIdLink0 && id < kIdLink0 + control::kDof) {
    result.link_index = static_cast<int>(id - kIdLink0);
    result.point_link = link_poses[static_cast<size_t>(result.link_index)].inverse() * point_world;
  } else {
    result.link_index = -2;  // table or obstacle
  }
  return result;
}

}  // namespace hrisim::render::detail
