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

Eigen::Matrix4d ViewProjection(const view::Camera& camera, int width, int height) {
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

Eigen::Matrix4d Orthographic(double left, double right, double bottom, double top, double near,
                             double far) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 2.0 / (right - left);
  m(1, 1) = 2.0 / (top - bottom);
  m(2, 2) = -2.0 / (far - near);
  m(0, 3) = -(right + left) / (right - left);
  m(1, 3) = -(top + bottom) / (top - bottom);
  m(2, 3) = -(far + near) / (far - near);
  return m;
}

Eigen::Matrix4d FitShadowViewProjection(const Eigen::Vector3d& light_direction,
                                        const Eigen::AlignedBox3d& casters,
                                        const Eigen::AlignedBox3d& receivers, int map_size) {
  Eigen::Vector3d l = light_direction;
  if (!(l.norm() > 1e-9) || !l.allFinite()) l = Eigen::Vector3d::UnitZ();
  l.normalize();
  const Eigen::AlignedBox3d all = casters.merged(receivers);
  // The eye sits on the light's side of the world origin; the footprint is placed around the
  // casters in that frame, so a fixed scene gives a fixed matrix.
  const double reach = (all.max() - all.min()).norm() + all.max().norm() + all.min().norm() + 1.0;
  const Eigen::Matrix4d view =
      LookAt(reach * l, Eigen::Vector3d::Zero(),
             std::abs(l.z()) > 0.99 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ());
  auto corners = [&](const Eigen::AlignedBox3d& box, Eigen::AlignedBox3d& out) {
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
      out.extend((view * c.homogeneous()).head<3>());
    }
  };
  Eigen::AlignedBox3d caster_box, depth_box;
  corners(casters, caster_box);
  depth_box = caster_box;
  corners(receivers, depth_box);
  const Eigen::Vector3d extent = caster_box.max() - caster_box.min();
  const double half = 0.05 * std::ceil((0.5 * std::max(extent.x(), extent.y()) + 1e-6) / 0.05);
  const double texel = 2.0 * half / std::max(map_size, 1);
  const Eigen::Vector3d centre = caster_box.center();
  const double cx = texel * std::round(centre.x() / texel);
  const double cy = texel * std::round(centre.y() / texel);
  const double near = -depth_box.max().z() - 0.05, far = -depth_box.min().z() + 0.05;
  return Orthographic(cx - half, cx + half, cy - half, cy + half, near, far) * view;
}

std::chrono::steady_clock::time_point NextFrameDue(std::chrono::steady_clock::time_point due,
                                                   std::chrono::steady_clock::time_point now,
                                                   std::chrono::steady_clock::duration period) {
  if (period <= std::chrono::steady_clock::duration::zero()) return now;
  // Late past the next slot: draw at once and keep the period from there (waiting for the slot
  // after would leave a gap of two periods; catching up would bunch frames).
  const std::chrono::steady_clock::time_point next = due + period;
  return next < now ? now : next;
}

}  // namespace hrisim::render::detail
