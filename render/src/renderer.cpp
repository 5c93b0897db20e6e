// The headless renderer's set-up, the frame's draw (the robot, the scene, then the overlays and
// decorations) and the public API; its parts are in the units renderer_impl.h names, the EGL
// context, mesh geometry, projection, picking and JPEG encoding in their own. See renderer.h.
#include "hrisim/render/renderer.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>

#include "fxaa.h"
#include "projection.h"
#include "renderer_impl.h"

namespace hrisim::render {
namespace {

using detail::GlApi;
using detail::kBackground;
using detail::kIdBackground;
using detail::kIdBase;
using detail::kIdLink0;
using detail::kIdTable;
using detail::kShadowMapSize;

}  // namespace

Renderer::Impl::~Impl() {
  if (context) {
    MakeCurrent();
    for (GpuMesh& m : meshes) Delete(m);
    Delete(path_mesh);
    Delete(grid_mesh);
    for (GLuint p : {program, depth_program, id_program, plane_program}) {
      if (p != 0) gl.DeleteProgram(p);
    }
    for (Target* t : {&msaa, &resolved, &cache}) DeleteTarget(*t);
    if (shadow_fbo != 0) gl.DeleteFramebuffers(1, &shadow_fbo);
    if (shadow_texture != 0) gl.DeleteTextures(1, &shadow_texture);
  }
}

bool Renderer::Impl::CreateContext(std::string* error) {
  context = detail::EglContext::Create(error);
  if (!context) return false;
  gl = context->gl();
  return true;
}

// The world model of a robot part in `scene`, false when its link pose is not finite.
bool Renderer::Impl::PartModel(const Part& part, const Scene& scene, Eigen::Matrix4d& model) const {
  Eigen::Isometry3d carrier = Eigen::Isometry3d::Identity();  // base: the world origin
  if (part.link >= 0) {
    carrier = scene.link_poses[static_cast<size_t>(part.link)];
    if (!carrier.matrix().allFinite()) return false;
  }
  model = (carrier * part.link_to_visual).matrix();
  model.topLeftCorner<3, 3>() *= part.scale.asDiagonal();
  return true;
}

// Adds to `dirty` the pixels `bounds` (m) moved by `model` may cover, 3 px around; all of them
// when a corner lies behind the camera.
void Renderer::Impl::MarkDirty(const Eigen::AlignedBox3d& bounds, const Eigen::Matrix4d& model) {
  if (bounds.isEmpty()) return;
  const double w = options.width, h = options.height;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c = bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
    const Eigen::Vector4d clip = view_proj * (model * c.homogeneous());
    if (!(clip.w() > 1e-6) || !clip.allFinite()) {
      dirty.extend(Eigen::Vector2d(0, 0));
      dirty.extend(Eigen::Vector2d(w, h));
      return;
    }
    const Eigen::Vector2d px((0.5 * clip.x() / clip.w() + 0.5) * w,
                             (0.5 * clip.y() / clip.w() + 0.5) * h);
    dirty.extend(px - Eigen::Vector2d::Constant(3.0));
    dirty.extend(px + Eigen::Vector2d::Constant(3.0));
  }
}

void Renderer::Impl::DrawMesh(int mesh, const Eigen::Matrix4d& model, const Eigen::Vector3f& colour,
                              unsigned id) {
  const GpuMesh& m = meshes[static_cast<size_t>(mesh)];
  if (track_dirty) MarkDirty(m.bounds, model);
  const Eigen::Matrix4f model_f = model.cast<float>();
  const Eigen::Matrix3f normal = model.topLeftCorner<3, 3>().inverse().transpose().cast<float>();
  gl.UniformMatrix4fv(u_model, 1, GL_FALSE, model_f.data());
  gl.UniformMatrix3fv(u_normal_matrix, 1, GL_FALSE, normal.data());
  gl.Uniform3fv(u_colour, 1, colour.data());
  gl.Uniform1ui(u_id, id);
  gl.BindVertexArray(m.vao);
  gl.DrawArrays(GL_TRIANGLES, 0, m.count);
  triangles += m.count / 3;
  if (record_picks) pick_draws.push_back({mesh, model_f, id});
}

// The static part: the table and the obstacles, the grid on the table (a decoration: no depth, no
// ID) and, with planar shadows, the obstacles' shadows on the table.
void Renderer::Impl::DrawStatic(bool planar, float shadow_alpha) {
  gl.Uniform1f(u_shine, 0.05f);
  for (const Item& item : items) DrawMesh(item.mesh, item.model, item.colour, item.id);
  if (options.grid) {
    DrawColourOnly();
    gl.DepthMask(GL_FALSE);
    DrawGrid();
    gl.DepthMask(GL_TRUE);
    DrawBoth();
  }
  if (!planar) return;
  std::vector<std::pair<int, Eigen::Matrix4d>> casters;
  for (const Item& item : items) {
    if (item.id != kIdTable) casters.emplace_back(item.mesh, item.model);
  }
  DrawPlanarShadows(casters, shadow_alpha);
}

// The casters (mesh, model) flattened onto the table top along the light, darkening the top's
// colour by `alpha` where they fall on it, once per pixel however many overlap (the stencil counts
// the pixels already darkened since the target was cleared). Hidden where something stands in
// front of the top (depth test, no depth written); leaves the lit program in use.
void Renderer::Impl::DrawPlanarShadows(const std::vector<std::pair<int, Eigen::Matrix4d>>& casters,
                                       float alpha) {
  if (!scene_table || casters.empty() || light.z() < 1e-3) return;
  const double h = table_top_z + 5e-4;  // 0.5 mm above the top
  Eigen::Matrix4d flatten = Eigen::Matrix4d::Identity();
  flatten(0, 2) = -light.x() / light.z();
  flatten(1, 2) = -light.y() / light.z();
  flatten(0, 3) = h * light.x() / light.z();
  flatten(1, 3) = h * light.y() / light.z();
  flatten(2, 2) = 0.0;
  flatten(2, 3) = h;
  gl.UseProgram(plane_program);
  const Eigen::Matrix4f view_proj_f = view_proj.cast<float>();
  gl.UniformMatrix4fv(u_plane_view_proj, 1, GL_FALSE, view_proj_f.data());
  gl.Uniform4f(u_plane_bounds, static_cast<float>(table_top.min().x()),
               static_cast<float>(table_top.min().y()), static_cast<float>(table_top.max().x()),
               static_cast<float>(table_top.max().y()));
  gl.Uniform1f(u_plane_alpha, alpha);
  DrawColourOnly();
  gl.DepthMask(GL_FALSE);
  gl.DepthFunc(GL_LEQUAL);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  gl.Enable(GL_STENCIL_TEST);
  gl.StencilFunc(GL_EQUAL, 0, 0xFF);
  gl.StencilOp(GL_KEEP, GL_KEEP, GL_INCR);
  gl.Enable(GL_POLYGON_OFFSET_FILL);
  gl.PolygonOffset(-1.0f, -2.0f);
  for (const auto& [mesh, model] : casters) {
    const GpuMesh& m = meshes[static_cast<size_t>(mesh)];
    if (track_dirty) MarkDirty(m.bounds, flatten * model);
    const Eigen::Matrix4f model_f = (flatten * model).cast<float>();
    gl.UniformMatrix4fv(u_plane_model, 1, GL_FALSE, model_f.data());
    gl.BindVertexArray(m.vao);
    gl.DrawArrays(GL_TRIANGLES, 0, m.count);
  }
  gl.Disable(GL_POLYGON_OFFSET_FILL);
  gl.Disable(GL_STENCIL_TEST);
  gl.Disable(GL_BLEND);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_TRUE);
  DrawBoth();
  gl.UseProgram(program);
}

void Renderer::Impl::Draw(const Scene& scene, const view::Camera& camera) {
  MakeCurrent();
  if (!scene_built || scene.statics != statics) {
    statics = scene.statics;
    BuildScene();
    cache_valid = false;
  }
  triangles = 0;
  const bool map = options.shadows && options.shadow_method == RenderOptions::ShadowMethod::kMap;
  const bool planar = options.shadows && !map;
  if (map) DrawShadowMap(scene);

  view_proj = detail::ViewProjection(camera, options.width, options.height);
  inverse_view_proj = view_proj.inverse();
  const Eigen::Vector3d eye = camera.Eye();
  const Eigen::Vector3d back = (eye - camera.target).normalized();
  Eigen::Vector3d right = Eigen::Vector3d::UnitZ().cross(back);
  if (right.norm() < 1e-9) right = Eigen::Vector3d::UnitX();
  right.normalize();
  const Eigen::Vector3d up = back.cross(right);
  // A fill light above the camera and a little to its left.
  const Eigen::Vector3f fill = (back + 0.9 * up - 0.45 * right).normalized().cast<float>();
  const Eigen::Matrix4f view_proj_f = view_proj.cast<float>();
  const Eigen::Vector3f eye_f = eye.cast<float>();
  const Eigen::Vector3f sun_f = light.cast<float>();
  // Planar shadows take the sun's diffuse share of the table top's light away (the lit
  // shader's terms for an upward normal), as the shadow map does.
  const double sun = std::max(light.z(), 0.0);
  const float shadow_alpha =
      static_cast<float>(0.5 * sun / (0.30 + 0.32 * std::max<double>(fill.z(), 0.0) + 0.5 * sun));

  gl.UseProgram(program);
  gl.UniformMatrix4fv(u_view_proj, 1, GL_FALSE, view_proj_f.data());
  gl.Uniform3fv(u_light_dir, 1, fill.data());
  gl.Uniform3fv(u_sun_dir, 1, sun_f.data());
  gl.Uniform3fv(u_eye, 1, eye_f.data());
  gl.Uniform1f(u_lit, 1.0f);
  gl.Uniform1f(u_alpha, 1.0f);
  gl.Uniform1i(u_shadows, map ? 1 : 0);
  gl.Uniform1i(u_shadow_map, 0);
  if (map) {
    Eigen::Matrix4d bias = Eigen::Matrix4d::Identity();
    bias.topLeftCorner<3, 3>() *= 0.5;
    bias.topRightCorner<3, 1>().setConstant(0.5);
    const Eigen::Matrix4f shadow_f = (bias * shadow_view_proj).cast<float>();
    const double per_metre_xy = shadow_view_proj.block<1, 3>(0, 0).norm();  // 1 / half width
    const double depth_per_metre = 0.5 * shadow_view_proj.block<1, 3>(2, 0).norm();
    gl.UniformMatrix4fv(u_shadow_matrix, 1, GL_FALSE, shadow_f.data());
    gl.Uniform1f(u_shadow_texel, static_cast<float>(2.0 / (per_metre_xy * kShadowMapSize)));
    gl.Uniform1f(u_shadow_bias, static_cast<float>(0.002 * depth_per_metre));
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, shadow_texture);
  }

  const GLfloat background[4] = {kBackground.x(), kBackground.y(), kBackground.z(), 1.0f};
  const GLuint no_id[4] = {kIdBackground, 0, 0, 0};
  const GLfloat far_depth = 1.0f;
  Target& target = DrawTarget();
  link_poses = scene.link_poses;
  pick_draws.clear();
  // The static part: from the cache (drawn again when the camera or the size changed; the shadow
  // map changes with the arm, so with it the static part is drawn every frame), else drawn here.
  const bool cached = cache.fbo != 0 && !map;
  if (cached && (!cache_valid || cache_view_proj != view_proj)) {
    gl.BindFramebuffer(GL_FRAMEBUFFER, cache.fbo);
    bound_has_id = false;
    gl.Viewport(0, 0, options.width, options.height);
    gl.ClearBufferfv(GL_COLOR, 0, background);
    gl.ClearBufferfi(GL_DEPTH_STENCIL, 0, far_depth, 0);
    DrawColourOnly();
    DrawStatic(planar, shadow_alpha);
    if (cache.texture) {  // smoothed once here, so that each frame smooths only what moves
      gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
      unsmoothed.resize(static_cast<size_t>(options.width) * options.height * 4);
      gl.ReadPixels(0, 0, options.width, options.height, GL_RGBA, GL_UNSIGNED_BYTE,
                    unsmoothed.data());
      detail::Fxaa(unsmoothed, options.width, options.height, rgba);
      gl.BindTexture(GL_TEXTURE_2D, cache.colour);
      gl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, options.width, options.height, GL_RGBA,
                       GL_UNSIGNED_BYTE, rgba.data());
      gl.BindTexture(GL_TEXTURE_2D, 0);
    }
    cache_valid = true;
    cache_view_proj = view_proj;
  }
  dirty.setEmpty();
  dirty_only = cached && cache.texture;
  track_dirty = dirty_only;
  gl.BindFramebuffer(GL_FRAMEBUFFER, target.fbo);
  bound_has_id = target.id != 0;
  gl.Viewport(0, 0, options.width, options.height);
  if (cached) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, cache.fbo);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    DrawColourOnly();
    gl.BlitFramebuffer(0, 0, options.width, options.height, 0, 0, options.width, options.height,
                       GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT,
                       GL_NEAREST);
    gl.BindFramebuffer(GL_FRAMEBUFFER, target.fbo);
    DrawBoth();
    if (target.id != 0) gl.ClearBufferuiv(GL_COLOR, 1, no_id);
    for (const Item& item : items) {
      pick_draws.push_back({item.mesh, item.model.cast<float>(), item.id});
    }
  } else {
    DrawBoth();
    gl.ClearBufferfv(GL_COLOR, 0, background);
    if (target.id != 0) gl.ClearBufferuiv(GL_COLOR, 1, no_id);
    gl.ClearBufferfi(GL_DEPTH_STENCIL, 0, far_depth, 0);
  }
  record_picks = true;
  if (!cached) DrawStatic(planar, shadow_alpha);
  gl.Uniform1f(u_shine, 0.18f);
  std::vector<std::pair<int, Eigen::Matrix4d>> arm;
  for (const Part& part : parts) {
    Eigen::Matrix4d model;
    if (!PartModel(part, scene, model)) continue;
    const unsigned id = part.link < 0 ? kIdBase : kIdLink0 + static_cast<unsigned>(part.link);
    DrawMesh(part.mesh, model, part.colour, id);
    arm.emplace_back(part.mesh, model);
  }
  if (planar) DrawPlanarShadows(arm, shadow_alpha);
  gl.Uniform1f(u_shine, 0.18f);
  for (const SceneArrow& arrow : scene.arrows) DrawArrow(arrow);
  DrawPath(scene.path);
  if (options.gizmo && scene.gizmo) DrawGizmo(*scene.gizmo);
  record_picks = false;

  // Decorations: seen where nothing stands in front of them, but they neither hide what lies
  // behind from a pick (no depth, no ID written) nor from each other.
  DrawColourOnly();
  gl.DepthMask(GL_FALSE);
  gl.Uniform1f(u_shine, 0.1f);
  gl.Uniform1f(u_lit, 0.6f);
  if (options.frames) {
    DrawTriad(Eigen::Isometry3d::Identity(), 0.15, 0.004);
    DrawTriad(scene.tool_pose, 0.08, 0.003);
  }
  const bool ghost = options.ghost && scene.ghost.has_value();
  if (ghost) DrawTriad(*scene.ghost, 0.05, 0.0025);
  gl.Uniform1f(u_lit, 1.0f);
  if (ghost) DrawGhost(scene, *scene.ghost);
  gl.DepthMask(GL_TRUE);
  DrawBoth();
  gl.BindVertexArray(0);
  gl.BindTexture(GL_TEXTURE_2D, 0);
  track_dirty = false;

  colour_resolved = &target == &resolved;
  pick_resolved = &target == &resolved && !cached;
  sim_time = scene.time;
  sequence = scene.sequence;
  drawn = true;
}

std::pair<int, int> ClampRenderSize(int width, int height) {
  return {std::clamp(width, view::kMinPictureWidth, view::kMaxPictureWidth),
          std::clamp(height, view::kMinPictureHeight, view::kMaxPictureHeight)};
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() = default;

std::unique_ptr<Renderer> Renderer::Create(const RenderOptions& options, std::string* error) {
  std::string local_error;
  std::string* err = error != nullptr ? error : &local_error;
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192) {
    *err = "render size must be 16..8192 pixels";
    return nullptr;
  }
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->options.jpeg_quality = std::clamp(options.jpeg_quality, 1, 100);
  if (options.light_direction.allFinite() && options.light_direction.norm() > 1e-9) {
    impl->light = options.light_direction.normalized();
  }
  if (!impl->CreateContext(err) || !impl->CreatePrograms(err) || !impl->CreateFramebuffers(err)) {
    return nullptr;
  }
  impl->box = impl->Upload(detail::MakeBox());
  impl->cylinder = impl->Upload(detail::MakeCylinder(32, -0.5, 0.5));
  impl->shaft = impl->Upload(detail::MakeCylinder(12, 0.0, 1.0));
  impl->cone = impl->Upload(detail::MakeCone(16));
  impl->sphere = impl->Upload(detail::MakeSphere(12, 24));
  for (Impl::GpuMesh* owned : {&impl->path_mesh, &impl->grid_mesh}) {
    *owned = impl->meshes[static_cast<size_t>(impl->Upload({}, GL_STREAM_DRAW))];
    impl->meshes.pop_back();  // owned separately
  }
  if (!impl->LoadRobot(err)) return nullptr;
  impl->jpeg = detail::JpegEncoder::Create(err);
  if (!impl->jpeg) return nullptr;
  if (const GLenum code = impl->gl.GetError(); code != GL_NO_ERROR) {
    *err = "OpenGL error 0x" + std::to_string(code) + " while setting up the renderer";
    return nullptr;
  }
  return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
}

void Renderer::Draw(const Scene& scene, const view::Camera& camera) { impl_->Draw(scene, camera); }

Frame Renderer::EncodeJpeg() {
  Frame frame;
  frame.width = impl_->options.width;
  frame.height = impl_->options.height;
  frame.sim_time = impl_->sim_time;
  frame.sequence = impl_->sequence;
  impl_->ReadBottomUp();
  frame.jpeg = impl_->jpeg->EncodeBottomUp(impl_->rgba.data(), frame.width, frame.height,
                                           impl_->options.jpeg_quality);
  return frame;
}

void Renderer::ReadRgb(std::vector<unsigned char>& rgb) {
  impl_->ReadBottomUp();
  const size_t w = static_cast<size_t>(impl_->options.width);
  const size_t h = static_cast<size_t>(impl_->options.height);
  rgb.resize(w * h * 3);
  for (size_t y = 0; y < h; ++y) {
    const unsigned char* in = impl_->rgba.data() + (h - 1 - y) * w * 4;
    unsigned char* out = rgb.data() + y * w * 3;
    for (size_t x = 0; x < w; ++x, in += 4, out += 3) {
      out[0] = in[0];
      out[1] = in[1];
      out[2] = in[2];
    }
  }
}

PickResult Renderer::Pick(int x, int y) const {
  PickResult result;
  Impl& impl = *impl_;
  if (!impl.drawn || x < 0 || y < 0 || x >= impl.options.width || y >= impl.options.height) {
    return result;
  }
  impl.MakeCurrent();
  impl.Resolve(true);
  const GlApi& gl = impl.gl;
  const int gl_y = impl.options.height - 1 - y;
  GLuint id = kIdBackground;
  GLfloat depth = 1.0f;
  gl.BindFramebuffer(GL_FRAMEBUFFER, impl.resolved.fbo);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
  gl.ReadPixels(x, gl_y, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, &id);
  gl.ReadPixels(x, gl_y, 1, 1, GL_DEPTH_COMPONENT, GL_FLOAT, &depth);
  const Eigen::Vector3d point = detail::UnprojectPixel(impl.inverse_view_proj, x, y, depth,
                                                       impl.options.width, impl.options.height);
  return detail::ClassifyPick(id, point, impl.link_poses);
}

Eigen::Vector2d Renderer::Project(const Eigen::Vector3d& world, const view::Camera& camera) const {
  const int w = impl_->options.width, h = impl_->options.height;
  return detail::ProjectToPixel(detail::ViewProjection(camera, w, h), world, w, h);
}

void Renderer::Resize(int width, int height) { impl_->Resize(width, height); }
int Renderer::width() const { return impl_->options.width; }
int Renderer::height() const { return impl_->options.height; }
int Renderer::samples() const { return impl_->samples; }
const std::string& Renderer::gl_description() const { return impl_->context->description(); }
int Renderer::last_triangle_count() const { return impl_->triangles; }

}  // namespace hrisim::render
