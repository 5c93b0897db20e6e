// The renderer's shadow pass: the robot and the obstacles drawn into the shadow map from the
// light, fitted around them and what receives their shadow.
#include <algorithm>

#include "projection.h"
#include "renderer_impl.h"

namespace hrisim::render {
namespace {

using detail::kIdTable;
using detail::kShadowMapSize;

// The corners of `box` (m) moved by the affine `model`, as a box.
Eigen::AlignedBox3d Transformed(const Eigen::AlignedBox3d& box, const Eigen::Matrix4d& model) {
  Eigen::AlignedBox3d out;
  if (box.isEmpty()) return out;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
    out.extend((model * c.homogeneous()).head<3>());
  }
  return out;
}

}  // namespace

// The shadow map of the robot and the obstacles (the table only receives); redrawn only when a
// caster moved or the scene changed.
void Renderer::Impl::DrawShadowMap(const Scene& scene) {
  std::vector<Eigen::Matrix4d> models;
  std::vector<int> mesh_of;
  Eigen::AlignedBox3d casters, receivers;
  for (const Part& part : parts) {
    Eigen::Matrix4d model;
    if (!PartModel(part, scene, model)) continue;
    models.push_back(model);
    mesh_of.push_back(part.mesh);
    casters.extend(Transformed(meshes[static_cast<size_t>(part.mesh)].bounds, model));
  }
  for (const Item& item : items) {
    const Eigen::AlignedBox3d b =
        Transformed(meshes[static_cast<size_t>(item.mesh)].bounds, item.model);
    if (item.id == kIdTable) {
      receivers.extend(b);
      continue;
    }
    models.push_back(item.model);
    mesh_of.push_back(item.mesh);
    casters.extend(b);
  }
  if (casters.isEmpty()) casters.extend(Eigen::Vector3d::Zero());
  Eigen::AlignedBox3d floor = casters;
  floor.min().z() = std::min(floor.min().z(), 0.0);
  floor.max().z() = std::min(floor.max().z(), 0.0) + 1e-3;
  receivers.extend(floor);
  if (shadow_valid && models == shadow_models) return;
  shadow_view_proj = detail::FitShadowViewProjection(light, casters, receivers, kShadowMapSize);
  gl.BindTexture(GL_TEXTURE_2D, 0);
  gl.BindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
  gl.Viewport(0, 0, kShadowMapSize, kShadowMapSize);
  const GLfloat far_depth = 1.0f;
  gl.ClearBufferfv(GL_DEPTH, 0, &far_depth);
  gl.UseProgram(depth_program);
  const Eigen::Matrix4f light_f = shadow_view_proj.cast<float>();
  gl.UniformMatrix4fv(u_depth_view_proj, 1, GL_FALSE, light_f.data());
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(1.5f, 2.0f);
  for (size_t k = 0; k < models.size(); ++k) {
    const Eigen::Matrix4f model_f = models[k].cast<float>();
    const GpuMesh& m = meshes[static_cast<size_t>(mesh_of[k])];
    gl.UniformMatrix4fv(u_depth_model, 1, GL_FALSE, model_f.data());
    gl.BindVertexArray(m.vao);
    gl.DrawArrays(GL_TRIANGLES, 0, m.count);
  }
  gl.Disable(GL_POLYGON_OFFSET_FILL);
  shadow_models = std::move(models);
  shadow_valid = true;
}

}  // namespace hrisim::render
