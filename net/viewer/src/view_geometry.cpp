#include "view_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hrisim::net::detail {

Eigen::Vector3d DragTarget(const CameraPose& camera, double fov_y, double aspect,
                           const Eigen::Vector3d& grabbed_world, double u0, double v0, double u,
                           double v) {
  const double az = camera.azimuth, el = camera.elevation;
  // The image plane's axes in the world: right and up as the camera sees them.
  const Eigen::Vector3d right(-std::sin(az), std::cos(az), 0.0);
  const Eigen::Vector3d up(-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az),
                           std::cos(el));
  // The picture's height in metres at the grabbed point's depth along the line of sight.
  const Eigen::Vector3d eye = camera.Eye();
  const Eigen::Vector3d forward = (camera.target - eye).normalized();
  const double depth = std::max(0.05, (grabbed_world - eye).dot(forward));
  const double height = 2.0 * depth * std::tan(0.5 * fov_y);
  return grabbed_world + height * ((u - u0) * aspect * right - (v - v0) * up);
}

}  // namespace hrisim::net::detail
