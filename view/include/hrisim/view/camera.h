// The orbit camera of the pictures: its default view, the limits of the views a page may ask for,
// and the picture sizes. The one definition that the renderer draws with and the viewer starts
// from, clamps to and sends to the page. Header only (Eigen). World frame z up, m, rad.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace hrisim::view {

/// The sizes a picture may have, pixels: the renderer clamps to them, the viewer and the command
/// line refuse others.
inline constexpr int kMinPictureWidth = 160, kMaxPictureWidth = 1920;
inline constexpr int kMinPictureHeight = 120, kMaxPictureHeight = 1080;

/// The views a page may ask for (ClampCamera).
inline constexpr double kCameraMaxElevation = 1.5;  ///< rad above and below the xy plane
inline constexpr double kCameraMinDistance = 0.3;   ///< m from the target
inline constexpr double kCameraMaxDistance = 8.0;   ///< m from the target
inline constexpr double kCameraTargetReach = 2.0;   ///< m: the target stays within |x|, |y| <= 2
inline constexpr double kCameraTargetMinZ = -0.5;   ///< m
inline constexpr double kCameraTargetMaxZ = 2.0;    ///< m

/// An orbit camera around `target`, world z up: eye = target + distance * (cos el cos az,
/// cos el sin az, sin el); azimuth from +x towards +y, elevation above the x-y plane.
struct Camera {
  Eigen::Vector3d target{0.4, 0.0, 0.3};  ///< m, world
  double azimuth = -1.0;                  ///< rad (default: front-left, the arm seen side-on)
  double elevation = 0.45;                ///< rad, clamped to about +-89 degrees when drawn
  double distance = 1.9;                  ///< m from the target
  double fov_y_deg = 45.0;                ///< vertical field of view, degrees

  /// The eye position, m, world.
  Eigen::Vector3d Eye() const {
    const double el = std::clamp(elevation, -1.55, 1.55);
    return target + std::max(distance, 1e-3) * Eigen::Vector3d(std::cos(el) * std::cos(azimuth),
                                                               std::cos(el) * std::sin(azimuth),
                                                               std::sin(el));
  }
  /// The vertical field of view, rad.
  double FovY() const { return fov_y_deg * std::numbers::pi / 180.0; }
};

/// `camera` with the azimuth wrapped to [-pi, pi] and the elevation, distance and target clamped
/// to the limits above; the values must be finite.
inline Camera ClampCamera(Camera camera) {
  camera.azimuth = std::remainder(camera.azimuth, 2.0 * std::numbers::pi);
  camera.elevation = std::clamp(camera.elevation, -kCameraMaxElevation, kCameraMaxElevation);
  camera.distance = std::clamp(camera.distance, kCameraMinDistance, kCameraMaxDistance);
  camera.target.x() = std::clamp(camera.target.x(), -kCameraTargetReach, kCameraTargetReach);
  camera.target.y() = std::clamp(camera.target.y(), -kCameraTargetReach, kCameraTargetReach);
  camera.target.z() = std::clamp(camera.target.z(), kCameraTargetMinZ, kCameraTargetMaxZ);
  return camera;
}

}  // namespace hrisim::view
