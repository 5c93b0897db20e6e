// The renderer's overlays: push arrows, the target gizmo, the tool's path, the floor or table
// grid, the world and tool frames and the ghost of the desired tool pose.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "renderer_impl.h"

namespace hrisim::render {
namespace {

using detail::kIdOverlay;
using detail::Vertex;

const Eigen::Vector3f kArrowColour(0.90f, 0.08f, 0.08f);
const Eigen::Vector3f kTraceColour(0.75f, 0.10f, 0.65f);
const Eigen::Vector3f kGridOnTable(0.60f, 0.50f, 0.38f);
const Eigen::Vector3f kGridOnFloor(0.64f, 0.68f, 0.74f);
const Eigen::Vector3f kGhostColour(0.45f, 0.85f, 1.00f);
const std::array<Eigen::Vector3f, 3> kAxisColours = {Eigen::Vector3f(0.90f, 0.12f, 0.12f),
                                                     Eigen::Vector3f(0.12f, 0.72f, 0.18f),
                                                     Eigen::Vector3f(0.15f, 0.32f, 0.95f)};
constexpr float kGhostAlpha = 0.35f;
constexpr double kGridStep = 0.1;  // m

}  // namespace

// Lines every kGridStep over the table top (or a floor patch around the robot), 1 mm above it.
void Renderer::Impl::BuildGrid() {
  Eigen::Vector2d lo(-1.0, -1.2), hi(1.5, 1.2);
  if (scene_table) {
    lo = table_top.min();
    hi = table_top.max();
  }
  const float z = 0.001f;
  std::vector<Vertex> v;
  auto line = [&](double x0, double y0, double x1, double y1) {
    v.push_back({{static_cast<float>(x0), static_cast<float>(y0), z}, {0, 0, 1}});
    v.push_back({{static_cast<float>(x1), static_cast<float>(y1), z}, {0, 0, 1}});
  };
  for (double x = kGridStep * std::ceil(lo.x() / kGridStep - 1e-9); x <= hi.x() + 1e-9;
       x += kGridStep) {
    line(x, lo.y(), x, hi.y());
  }
  for (double y = kGridStep * std::ceil(lo.y() / kGridStep - 1e-9); y <= hi.y() + 1e-9;
       y += kGridStep) {
    line(lo.x(), y, hi.x(), y);
  }
  gl.BindBuffer(GL_ARRAY_BUFFER, grid_mesh.vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)), v.data(),
                GL_STATIC_DRAW);
  grid_mesh.count = static_cast<int>(v.size());
}

// A cylinder of `radius` (m) from `from` along the unit `direction` for `length` (m).
void Renderer::Impl::DrawRod(const Eigen::Vector3d& from, const Eigen::Vector3d& direction,
                             double length, double radius, const Eigen::Vector3f& colour) {
  const Eigen::Matrix3d r =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), direction).toRotationMatrix();
  Eigen::Affine3d model = Eigen::Affine3d::Identity();
  model.translate(from).rotate(r).scale(Eigen::Vector3d(radius, radius, length));
  DrawMesh(shaft, model.matrix(), colour, kIdOverlay);
}

// x, y, z axes of `pose` (world) as red, green, blue rods of `length` (m).
void Renderer::Impl::DrawTriad(const Eigen::Isometry3d& pose, double length, double radius) {
  if (!pose.matrix().allFinite()) return;
  for (int k = 0; k < 3; ++k) {
    DrawRod(pose.translation(), pose.linear().col(k).normalized(), length, radius,
            kAxisColours[static_cast<size_t>(k)]);
  }
}

void Renderer::Impl::DrawArrow(const SceneArrow& arrow) {
  const double force = arrow.force.norm();
  if (!(force > 1e-9) || !std::isfinite(force) || !arrow.point.allFinite()) return;
  const Eigen::Vector3d d = arrow.force / force;
  const double length =
      std::clamp(force * options.arrow_metres_per_newton, 0.03, options.arrow_max_length);
  const double head = std::min(0.06, 0.4 * length), head_radius = 0.022, shaft_radius = 0.008;
  const Eigen::Matrix3d r =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
  const Eigen::Vector3d tip = arrow.point, head_base = tip - head * d;
  const Eigen::Vector3d tail = tip - length * d;
  gl.Uniform1f(u_lit, 0.6f);  // partly self-lit: arrows stay vivid from every side
  DrawRod(tail, d, length - head, shaft_radius, kArrowColour);
  Eigen::Affine3d head_model = Eigen::Affine3d::Identity();
  head_model.translate(head_base).rotate(r).scale(Eigen::Vector3d(head_radius, head_radius, head));
  DrawMesh(cone, head_model.matrix(), kArrowColour, kIdOverlay);
  gl.Uniform1f(u_lit, 1.0f);
}

// The target gizmo at `centre`: arrows along world x, y, z to move it and rings about them to turn
// it, opaque and pickable (IDs detail::kIdGizmo0 + h).
void Renderer::Impl::DrawGizmo(const Eigen::Vector3d& centre) {
  if (!centre.allFinite()) return;
  constexpr double kArrowStart = 0.035, kArrowLength = 0.10, kRing = 0.075;
  constexpr int kRingSegments = 24;
  gl.Uniform1f(u_lit, 0.7f);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d a = Eigen::Vector3d::Unit(k);
    const Eigen::Vector3f colour = kAxisColours[static_cast<size_t>(k)];
    const unsigned move_id = detail::kIdGizmo0 + static_cast<unsigned>(k);
    const double head = 0.03;
    const Eigen::Vector3d from = centre + kArrowStart * a;
    const Eigen::Matrix3d r =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), a).toRotationMatrix();
    Eigen::Affine3d rod = Eigen::Affine3d::Identity();
    rod.translate(from).rotate(r).scale(Eigen::Vector3d(0.008, 0.008, kArrowLength - head));
    DrawMesh(shaft, rod.matrix(), colour, move_id);
    Eigen::Affine3d tip = Eigen::Affine3d::Identity();
    tip.translate(from + (kArrowLength - head) * a)
        .rotate(r)
        .scale(Eigen::Vector3d(0.02, 0.02, head));
    DrawMesh(cone, tip.matrix(), colour, move_id);
    // The ring about axis k: short rods along a circle in the plane normal to it.
    const Eigen::Vector3d e1 = Eigen::Vector3d::Unit((k + 1) % 3);
    const Eigen::Vector3d e2 = Eigen::Vector3d::Unit((k + 2) % 3);
    const Eigen::Vector3f ring_colour = 0.75f * colour + Eigen::Vector3f::Constant(0.2f);
    for (int i = 0; i < kRingSegments; ++i) {
      const double t0 = 2.0 * std::numbers::pi * i / kRingSegments;
      const double t1 = 2.0 * std::numbers::pi * (i + 1) / kRingSegments;
      const Eigen::Vector3d p0 = centre + kRing * (std::cos(t0) * e1 + std::sin(t0) * e2);
      const Eigen::Vector3d p1 = centre + kRing * (std::cos(t1) * e1 + std::sin(t1) * e2);
      const Eigen::Vector3d d = (p1 - p0).normalized();
      const Eigen::Matrix3d rr =
          Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
      Eigen::Affine3d seg = Eigen::Affine3d::Identity();
      seg.translate(p0).rotate(rr).scale(Eigen::Vector3d(0.004, 0.004, (p1 - p0).norm()));
      DrawMesh(shaft, seg.matrix(), ring_colour, detail::kIdGizmo0 + 3 + static_cast<unsigned>(k));
    }
  }
  gl.Uniform1f(u_lit, 1.0f);
}

void Renderer::Impl::SetIdentityModel() {
  const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
  const Eigen::Matrix3f identity3 = Eigen::Matrix3f::Identity();
  gl.UniformMatrix4fv(u_model, 1, GL_FALSE, identity.data());
  gl.UniformMatrix3fv(u_normal_matrix, 1, GL_FALSE, identity3.data());
}

// The tool's path as a line strip through its finite points.
void Renderer::Impl::DrawPath(const std::vector<Eigen::Vector3d>& path) {
  std::vector<Vertex> v;
  v.reserve(path.size());
  for (const Eigen::Vector3d& p : path) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3f pf = p.cast<float>();
    v.push_back({{pf.x(), pf.y(), pf.z()}, {0, 0, 1}});
  }
  path_drawn = v.size() >= 2;
  if (!path_drawn) return;
  if (track_dirty) {
    Eigen::AlignedBox3d span;
    for (const Vertex& p : v)
      span.extend(Eigen::Vector3f(p.position[0], p.position[1], p.position[2]).cast<double>());
    MarkDirty(span, Eigen::Matrix4d::Identity());
  }
  gl.BindBuffer(GL_ARRAY_BUFFER, path_mesh.vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)), v.data(),
                GL_STREAM_DRAW);
  path_mesh.count = static_cast<int>(v.size());
  SetIdentityModel();
  gl.Uniform3fv(u_colour, 1, kTraceColour.data());
  gl.Uniform1ui(u_id, kIdOverlay);
  gl.Uniform1f(u_lit, 0.0f);
  gl.BindVertexArray(path_mesh.vao);
  gl.LineWidth(2.0f);
  gl.DrawArrays(GL_LINE_STRIP, 0, static_cast<GLsizei>(v.size()));
  gl.GetError();  // a driver without wide lines refuses the width; the line is still drawn
  gl.Uniform1f(u_lit, 1.0f);
}

void Renderer::Impl::DrawGrid() {
  if (grid_mesh.count == 0) return;
  SetIdentityModel();
  gl.Uniform3fv(u_colour, 1, (scene_table ? kGridOnTable : kGridOnFloor).data());
  gl.Uniform1f(u_shine, 0.0f);
  gl.BindVertexArray(grid_mesh.vao);
  gl.DrawArrays(GL_LINES, 0, grid_mesh.count);
}

// The tool parts moved from the tool pose to the desired pose, translucent; behind coincident
// surfaces of the real tool (polygon offset), so a tool on target shows no ghost.
void Renderer::Impl::DrawGhost(const Scene& scene, const Eigen::Isometry3d& desired) {
  if (!scene.tool_pose.matrix().allFinite() || !desired.matrix().allFinite()) return;
  const Eigen::Matrix4d shift = (desired * scene.tool_pose.inverse()).matrix();
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(1.0f, 4.0f);
  gl.Uniform1f(u_alpha, kGhostAlpha);
  gl.Uniform1f(u_shine, 0.3f);
  for (const Part& part : parts) {
    Eigen::Matrix4d model;
    if (!part.tool || !PartModel(part, scene, model)) continue;
    DrawMesh(part.mesh, shift * model, kGhostColour, kIdOverlay);
  }
  gl.Uniform1f(u_alpha, 1.0f);
  gl.Disable(GL_POLYGON_OFFSET_FILL);
  gl.Disable(GL_BLEND);
}

}  // namespace hrisim::render
