#include "projection.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace hrisim::render::detail {

Eigen::Matrix4d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& up_hint) {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d s = f.cross(up_hint);
  if (s.norm() < 1e-9) s = f.cross(Eigen::Vector3d::UnitY());
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d Perspective(double fov_y_rad, double aspect, double near, double far) {
  const double t = 1.0 / std::tan(fov_y_rad / 2);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2 * far * near / (near - far);
  m(3, 2) = -1;
  return m;
}

Eigen::Matrix4d ViewProjection(const Camera& camera, int width, int height) {
  const double fov = std::clamp(camera.fov_y_deg, 1.0, 170.0) * std::numbers::pi / 180.0;
  const double distance = std::max(camera.distance, 1e-3);
  const double near = std::clamp(distance * 0.01, 0.005, 0.05);
  const double far = distance + 30.0;
  return Perspective(fov, static_cast<double>(width) / height, near, far) *
         LookAt(camera.Eye(), camera.target, Eigen::Vector3d::UnitZ());
}

Eigen::Vector3d UnprojectPixel(const Eigen::Matrix4d& inverse_view_proj, int x, int y, double depth,
                               int width, int height) {
  const Eigen::Vector4d ndc(2.0 * (x + 0.5) / width - 1.0, 1.0 - 2.0 * (y + 0.5) / height,
                            2.0 * depth - 1.0, 1.0);
  const Eigen::Vector4d world = inverse_view_proj * ndc;
  return world.head<3>() / world.w();
}

Eigen::Vector2d ProjectToPixel(const Eigen::Matrix4d& view_proj, const Eigen::Vector3d& world,
                               int width, int height) {
  const Eigen::Vector4d clip = view_proj * world.homogeneous();
  const Eigen::Vector2d ndc = clip.head<2>() / clip.w();
  return Eigen::Vector2d((ndc.x() + 1.0) * 0.5 * width, (1.0 - ndc.y()) * 0.5 * height);
}

}  // namespace hrisim::render::detail
