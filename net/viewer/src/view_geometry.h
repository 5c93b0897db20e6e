// The viewer's camera and drag geometry: the camera limits (sent to the page with the state), the
// clamp of a camera the page asks for, and where a drag's pointer is in the world. World frame z
// up, SI units, angles in rad.
#pragma once

#include <Eigen/Core>

#include "hrisim/net/viewer_server.h"

namespace hrisim::net::detail {

inline constexpr double kCameraMaxElevation = 1.5;  ///< rad above and below the xy plane
inline constexpr double kCameraMinDistance = 0.3;   ///< m from the target
inline constexpr double kCameraMaxDistance = 8.0;   ///< m from the target
// The picture sizes a page may ask for: render/camera.h (kMinPictureWidth ... kMaxPictureHeight).
using render::kMaxPictureHeight;
using render::kMaxPictureWidth;
using render::kMinPictureHeight;
using render::kMinPictureWidth;
inline constexpr double kCameraTargetReach = 2.0;  ///< m: the target stays within |x|, |y| <= 2
inline constexpr double kCameraTargetMinZ = -0.5;  ///< m
inline constexpr double kCameraTargetMaxZ = 2.0;   ///< m

/// `pose` with the azimuth wrapped to [-pi, pi] and the elevation, distance and target clamped to
/// the limits above; the values must be finite.
CameraPose ClampCamera(CameraPose pose);

/// Where the pointer of a drag is in the world, m: the point grabbed at `grabbed_world` under
/// image coordinates (u0, v0) (in [0, 1] from the top-left corner) moved in the image plane of
/// `camera` to (u, v). `fov_y` is the vertical field of view (rad), `aspect` width / height.
Eigen::Vector3d DragTarget(const CameraPose& camera, double fov_y, double aspect,
                           const Eigen::Vector3d& grabbed_world, double u0, double v0, double u,
                           double v);

}  // namespace hrisim::net::detail
