// Picking: the object IDs the renderer writes into its ID attachment, and what a pixel's ID and
// surface point mean (PickResult). World frame, m.
#pragma once

#include <Eigen/Geometry>
#include <array>

#include "hrisim/control/robot_model.h"
#include "hrisim/render/renderer.h"

namespace hrisim::render::detail {

inline constexpr unsigned kIdBackground = 0;
inline constexpr unsigned kIdOverlay = 1;  ///< arrows, the path and the ghost: not pickable
inline constexpr unsigned kIdBase = 2;
inline constexpr unsigned kIdLink0 = 3;      ///< link index i has kIdLink0 + i
inline constexpr unsigned kIdTable = 10;     ///< the table; obstacle k has kIdTable + 1 + k
inline constexpr unsigned kIdGizmo0 = 1000;  ///< gizmo handle h (0..5) has kIdGizmo0 + h
inline constexpr int kGizmoHandles = 6;

/// What the object `id` seen at `point_world` (m) is: no hit for the background and overlays,
/// the link index and the point in that link's frame (poses of the drawn snapshot) for a link,
/// -1 and the world point for the base, -2 for the table and obstacles, and the handle (link -2)
/// for the gizmo.
PickResult ClassifyPick(unsigned id, const Eigen::Vector3d& point_world,
                        const std::array<Eigen::Isometry3d, control::kDof>& link_poses);

}  // namespace hrisim::render::detail
