// The viewer's camera and drag geometry: the camera limits (view/camera.h; sent to the page with
// the state), the clamp of a camera the page asks for, and where a drag's pointer is in the
// world. World frame z up, SI units, angles in rad.
#pragma once

#include <Eigen/Core>

#include "hrisim/net/viewer_server.h"

namespace hrisim::net::detail {

// The camera limits, their clamp and the picture sizes a page may ask for: view/camera.h.
using view::ClampCamera;
using view::kCameraMaxDistance;
using view::kCameraMaxElevation;
using view::kCameraMinDistance;
using view::kCameraTargetMaxZ;
using view::kCameraTargetMinZ;
using view::kCameraTargetReach;
using view::kMaxPictureHeight;
using view::kMaxPictureWidth;
using view::kMinPictureHeight;
using view::kMinPictureWidth;

/// Where the pointer of a drag is in the world, m: the point grabbed at `grabbed_world` under
/// image coordinates (u0, v0) (in [0, 1] from the top-left corner) moved in the image plane of
/// `camera` to (u, v). `fov_y` is the vertical field of view (rad), `aspect` width / height.
Eigen::Vector3d DragTarget(const CameraPose& camera, double fov_y, double aspect,
                           const Eigen::Vector3d& grabbed_world, double u0, double v0, double u,
                           double v);

}  // namespace hrisim::net::detail
