// The camera's view and projection matrices (OpenGL conventions: right-handed eye frame looking
// down -z, clip depth in [-1, 1]) and the pixel mappings of the renderer. World frame z up, m.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>

#include "hrisim/render/renderer.h"

namespace hrisim::render::detail {

/// World-to-eye matrix of an eye at `eye` looking at `target` with `up_hint` up (m, world).
Eigen::Matrix4d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& up_hint);
/// Perspective projection, vertical field of view in rad, near and far planes in m.
Eigen::Matrix4d Perspective(double fov_y_rad, double aspect, double near, double far);
/// Projection times view for `camera` on a width x height picture (near and far from its distance).
Eigen::Matrix4d ViewProjection(const view::Camera& camera, int width, int height);
/// The world point (m) under pixel (x, y) (origin top-left, y down; the pixel's centre) at
/// window depth `depth` in [0, 1], from the inverse of ViewProjection.
Eigen::Vector3d UnprojectPixel(const Eigen::Matrix4d& inverse_view_proj, int x, int y, double depth,
                               int width, int height);
/// Continuous pixel coordinates (x right, y down) of a world point (m) through `view_proj`.
Eigen::Vector2d ProjectToPixel(const Eigen::Matrix4d& view_proj, const Eigen::Vector3d& world,
                               int width, int height);

/// Orthographic projection of the eye-frame box [left, right] x [bottom, top] x [-far, -near], m.
Eigen::Matrix4d Orthographic(double left, double right, double bottom, double top, double near,
                             double far);
/// Projection times view of a directional light shining along -`light_direction` (unit, world,
/// from the scene towards the light) for a `map_size` square shadow map: its square footprint
/// covers `casters` (m, world), its depth range covers the casters and `receivers`, and the
/// footprint's centre and size are snapped (texel, 5 cm steps) so that it moves in whole texels.
Eigen::Matrix4d FitShadowViewProjection(const Eigen::Vector3d& light_direction,
                                        const Eigen::AlignedBox3d& casters,
                                        const Eigen::AlignedBox3d& receivers, int map_size);
/// When the frame after one due at `due` is due: one `period` later, or `now` when drawing ran
/// past that (the grid restarts there: a late frame is never followed by catch-up frames).
std::chrono::steady_clock::time_point NextFrameDue(std::chrono::steady_clock::time_point due,
                                                   std::chrono::steady_clock::time_point now,
                                                   std::chrono::steady_clock::duration period);

}  // namespace hrisim::render::detail
