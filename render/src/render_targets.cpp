// The renderer's framebuffers: the multisampled one, the static part's cache, the single-sample
// resolve with the ID attachment, the shadow map's, resizing, the resolve of colour or of IDs (the
// pick pass) and the read-back of the picture (through the FXAA pass on the CPU).
#include <algorithm>
#include <cmath>
#include <string>

#include "fxaa.h"
#include "renderer_impl.h"

namespace hrisim::render {
namespace {

using detail::kBackground;
using detail::kIdBackground;
using detail::kIdOverlay;
using detail::kShadowMapSize;

}  // namespace

void Renderer::Impl::DeleteTarget(Target& t) {
  if (t.fbo != 0) gl.DeleteFramebuffers(1, &t.fbo);
  if (t.texture && t.colour != 0) {
    gl.DeleteTextures(1, &t.colour);
    t.colour = 0;
  }
  for (GLuint rb : {t.colour, t.id, t.depth}) {
    if (rb != 0) gl.DeleteRenderbuffers(1, &rb);
  }
  t = Target{};
}

// A framebuffer of the current size with `n` samples (1: single-sample storage), with an ID
// attachment when `with_id`; its colour is a texture when `t.texture` (single-sample only).
bool Renderer::Impl::CreateTarget(Target& t, int n, bool with_id, std::string* error) {
  const int w = options.width, h = options.height;
  gl.GenFramebuffers(1, &t.fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  if (t.texture) {
    gl.GenTextures(1, &t.colour);
    gl.BindTexture(GL_TEXTURE_2D, t.colour);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.colour, 0);
    gl.BindTexture(GL_TEXTURE_2D, 0);
  }
  auto storage = [&](GLuint& rb, GLenum format, GLenum attachment) {
    gl.GenRenderbuffers(1, &rb);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rb);
    if (n > 1) {
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, n, format, w, h);
    } else {
      gl.RenderbufferStorage(GL_RENDERBUFFER, format, w, h);
    }
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
  };
  if (!t.texture) storage(t.colour, GL_RGBA8, GL_COLOR_ATTACHMENT0);
  if (with_id) storage(t.id, GL_R32UI, GL_COLOR_ATTACHMENT1);
  storage(t.depth, GL_DEPTH24_STENCIL8, GL_DEPTH_STENCIL_ATTACHMENT);  // stencil: planar shadows
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0,
                            with_id ? GLenum{GL_COLOR_ATTACHMENT1} : GLenum{GL_NONE}};
  gl.DrawBuffers(2, buffers);
  const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    *error = "framebuffer incomplete (status 0x" + std::to_string(status) + ", " +
             std::to_string(n) + " samples)";
    return false;
  }
  return true;
}

// Colour and (where the bound target has one: bound_has_id) ID outputs written: the opaque scene.
void Renderer::Impl::DrawBoth() {
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0,
                            bound_has_id ? GLenum{GL_COLOR_ATTACHMENT1} : GLenum{GL_NONE}};
  gl.DrawBuffers(2, buffers);
}

// Colour only: the ID attachment keeps what lies behind (decorations, the ghost).
void Renderer::Impl::DrawColourOnly() {
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_NONE};
  gl.DrawBuffers(2, buffers);
}

// The draw and resolve framebuffers at the current size; samples fall back to 1 when the
// multisampled one cannot be made.
bool Renderer::Impl::CreateTargets(std::string* error) {
  if (!CreateTarget(resolved, 1, true, error)) return false;
  if (samples > 1) {
    std::string msaa_error;
    if (!CreateTarget(msaa, samples, false, &msaa_error)) {
      DeleteTarget(msaa);
      samples = 1;
    }
  }
  cache.texture = fxaa();
  if (options.cache_static && !CreateTarget(cache, samples, false, error)) return false;
  cache_valid = false;
  gl.GetError();
  ClearTargets();
  return true;
}

void Renderer::Impl::ClearTargets() {
  const GLfloat background[4] = {kBackground.x(), kBackground.y(), kBackground.z(), 1.0f};
  const GLuint no_id[4] = {kIdBackground, 0, 0, 0};
  const GLfloat far_depth = 1.0f;
  for (Target* t : {&resolved, &msaa, &cache}) {
    if (t->fbo == 0) continue;
    gl.BindFramebuffer(GL_FRAMEBUFFER, t->fbo);
    gl.ClearBufferfv(GL_COLOR, 0, background);
    if (t->id != 0) gl.ClearBufferuiv(GL_COLOR, 1, no_id);
    gl.ClearBufferfi(GL_DEPTH_STENCIL, 0, far_depth, 0);
  }
  colour_resolved = pick_resolved = true;
}

bool Renderer::Impl::CreateFramebuffers(std::string* error) {
  GLint max_samples = 1;
  gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples = std::clamp(options.samples, 1, std::max(1, max_samples));
  if (!CreateTargets(error)) return false;
  if (options.shadows) {
    gl.GenTextures(1, &shadow_texture);
    gl.BindTexture(GL_TEXTURE_2D, shadow_texture);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, kShadowMapSize, kShadowMapSize, 0,
                  GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
    const GLfloat border[4] = {1.0f, 1.0f, 1.0f, 1.0f};  // outside the map: lit
    gl.TexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    gl.GenFramebuffers(1, &shadow_fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_texture, 0);
    const GLenum none = GL_NONE;
    gl.DrawBuffers(1, &none);
    gl.ReadBuffer(GL_NONE);
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      *error = "shadow framebuffer incomplete (status 0x" + std::to_string(status) + ")";
      return false;
    }
    gl.BindTexture(GL_TEXTURE_2D, 0);
  }
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  return true;
}

void Renderer::Impl::Resize(int width, int height) {
  const auto [w, h] = ClampRenderSize(width, height);
  if (w == options.width && h == options.height) return;
  MakeCurrent();
  const int old_w = options.width, old_h = options.height;
  for (Target* t : {&msaa, &resolved, &cache}) DeleteTarget(*t);
  options.width = w;
  options.height = h;
  std::string error;
  if (!CreateTargets(&error)) {  // keep the size that worked
    for (Target* t : {&msaa, &resolved, &cache}) DeleteTarget(*t);
    options.width = old_w;
    options.height = old_h;
    CreateTargets(&error);
  }
  drawn = false;
}

// Makes `resolved` hold the last Draw's colour (a multisample resolve) or, for `pick`, its IDs
// and depth (the opaque meshes and the path drawn again, one sample per pixel centre).
void Renderer::Impl::Resolve(bool pick) {
  bool& done = pick ? pick_resolved : colour_resolved;
  if (done) return;
  done = true;
  const int w = options.width, h = options.height;
  if (!pick) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa.fbo);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved.fbo);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    const GLenum colour_only[] = {GL_COLOR_ATTACHMENT0, GL_NONE};
    gl.DrawBuffers(2, colour_only);
    gl.BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    const GLenum both[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    gl.DrawBuffers(2, both);
    return;
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, resolved.fbo);
  gl.Viewport(0, 0, w, h);
  const GLenum id_only[] = {GL_NONE, GL_COLOR_ATTACHMENT1};
  gl.DrawBuffers(2, id_only);
  const GLuint no_id[4] = {kIdBackground, 0, 0, 0};
  const GLfloat far_depth = 1.0f;
  gl.ClearBufferuiv(GL_COLOR, 1, no_id);
  gl.ClearBufferfv(GL_DEPTH, 0, &far_depth);
  gl.UseProgram(id_program);
  const Eigen::Matrix4f view_proj_f = view_proj.cast<float>();
  gl.UniformMatrix4fv(u_pick_view_proj, 1, GL_FALSE, view_proj_f.data());
  for (const PickDraw& d : pick_draws) {
    const GpuMesh& m = meshes[static_cast<size_t>(d.mesh)];
    gl.UniformMatrix4fv(u_pick_model, 1, GL_FALSE, d.model.data());
    gl.Uniform1ui(u_pick_id, d.id);
    gl.BindVertexArray(m.vao);
    gl.DrawArrays(GL_TRIANGLES, 0, m.count);
  }
  if (path_drawn) {  // path_mesh still holds the last Draw's path
    const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
    gl.UniformMatrix4fv(u_pick_model, 1, GL_FALSE, identity.data());
    gl.Uniform1ui(u_pick_id, kIdOverlay);
    gl.BindVertexArray(path_mesh.vao);
    gl.LineWidth(2.0f);
    gl.DrawArrays(GL_LINE_STRIP, 0, path_mesh.count);
    gl.GetError();
  }
  gl.BindVertexArray(0);
  const GLenum both[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  gl.DrawBuffers(2, both);
}

// The framebuffer's RGBA bytes (the attachment's own layout: no conversion), bottom row first,
// through the FXAA pass with 1 sample and `fxaa`.
void Renderer::Impl::ReadBottomUp() {
  MakeCurrent();
  Resolve(false);
  std::vector<unsigned char>& read = fxaa() ? unsmoothed : rgba;
  read.resize(static_cast<size_t>(options.width) * options.height * 4);
  gl.BindFramebuffer(GL_FRAMEBUFFER, resolved.fbo);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.ReadPixels(0, 0, options.width, options.height, GL_RGBA, GL_UNSIGNED_BYTE, read.data());
  if (!fxaa()) return;
  if (!dirty_only) {
    detail::Fxaa(unsmoothed, options.width, options.height, rgba);
    return;
  }
  const Eigen::AlignedBox2d d = dirty;  // empty: nothing moving drawn, all smoothed already
  if (d.isEmpty()) {
    rgba = unsmoothed;
    return;
  }
  detail::Fxaa(unsmoothed, options.width, options.height, static_cast<int>(std::floor(d.min().x())),
               static_cast<int>(std::floor(d.min().y())), static_cast<int>(std::ceil(d.max().x())),
               static_cast<int>(std::ceil(d.max().y())), rgba);
}

}  // namespace hrisim::render
