// The headless renderer's state (Renderer::Impl), shared by its units: renderer.cpp (set-up, the
// frame's draw, the public API), shaders.cpp (the GLSL programs), render_targets.cpp (the
// framebuffers, resolve and read-back), gpu_scene.cpp (meshes on the GPU, the robot's parts, the
// scene's items), shadow_pass.cpp (the shadow map), fxaa.cpp (anti-aliasing) and overlays.cpp
// (arrows, gizmo, path, grid, frames, ghost).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "egl_context.h"
#include "hrisim/render/renderer.h"
#include "jpeg_encoder.h"
#include "mesh_geometry.h"
#include "picking.h"

namespace hrisim::render {
namespace detail {

inline const Eigen::Vector3f kBackground(0.80f, 0.84f, 0.89f);
inline constexpr int kShadowMapSize = 1024;  // texels per side (about 1.3 mm each over the arm)

}  // namespace detail

struct Renderer::Impl {
  struct GpuMesh {
    GLuint vao = 0;
    GLuint vbo = 0;
    int count = 0;               // vertices (triangle list)
    Eigen::AlignedBox3d bounds;  // m, mesh frame
  };

  // A framebuffer with a colour (a renderbuffer, or a texture when `texture`), an object ID
  // (optional) and a depth-stencil renderbuffer.
  struct Target {
    GLuint fbo = 0, colour = 0, id = 0, depth = 0;
    bool texture = false;
  };

  // A robot visual: mesh, the link it moves with and its fixed offset from that link's frame.
  struct Part {
    int mesh = 0;   // index into meshes_
    int link = -1;  // -1 base, 0..6
    Eigen::Isometry3d link_to_visual = Eigen::Isometry3d::Identity();
    Eigen::Vector3d scale = Eigen::Vector3d::Ones();  // primitives only
    Eigen::Vector3f colour = Eigen::Vector3f(0.6f, 0.6f, 0.6f);
    bool tool = false;  // drawn again as the ghost
  };

  // One opaque draw of the last picture, replayed by the pick pass.
  struct PickDraw {
    int mesh = 0;
    Eigen::Matrix4f model = Eigen::Matrix4f::Identity();
    unsigned id = detail::kIdOverlay;
  };

  // A static scene item (table, obstacle).
  struct Item {
    int mesh = 0;
    Eigen::Matrix4d model = Eigen::Matrix4d::Identity();
    Eigen::Vector3f colour;
    unsigned id = detail::kIdTable;
  };

  RenderOptions options;
  std::unique_ptr<detail::EglContext> context;  // destroyed after the GL objects below
  detail::GlApi gl;

  // With samples > 1 a picture is drawn into `msaa` (colour, depth), its colour resolved into
  // `resolved` when read, and the IDs and depth for picking drawn into `resolved` by a
  // single-sample pick pass on the first Pick after the Draw; with 1 sample everything is drawn
  // straight into `resolved`.
  // With `cache_static` each Draw starts from a copy of `cache` (colour, depth, stencil; as many
  // samples as the draw target), redrawn only when the camera, the size or the static scene
  // changed; picking then uses the pick pass too. With 1 sample and `fxaa` the read-back picture
  // goes through the FXAA pass (fxaa.h) on its way to `rgba`.
  int samples = 1;
  Target msaa, resolved, cache;
  bool cache_valid = false;
  Eigen::Matrix4d cache_view_proj = Eigen::Matrix4d::Zero();
  bool fxaa() const { return samples == 1 && options.fxaa; }
  // With the cache and FXAA, the cache holds the static part already smoothed (its colour is a
  // texture the smoothed picture is written back to) and each frame smooths only `dirty`: the
  // pixels (GL's, bottom row first) that the frame's moving draws may cover, 3 px around.
  bool dirty_only = false, track_dirty = false;
  Eigen::AlignedBox2d dirty;
  void MarkDirty(const Eigen::AlignedBox3d& bounds, const Eigen::Matrix4d& model);
  GLuint plane_program = 0;
  GLint u_plane_model = -1, u_plane_view_proj = -1, u_plane_bounds = -1, u_plane_alpha = -1;
  double table_top_z = 0.0;   // m
  bool bound_has_id = false;  // the framebuffer drawn into has the ID attachment
  bool colour_resolved = true, pick_resolved = true;  // `resolved` holds the last Draw's
  std::vector<PickDraw> pick_draws;                   // the last Draw's opaque meshes
  bool record_picks = false;
  bool path_drawn = false;  // by the last Draw
  GLuint id_program = 0;
  GLint u_pick_model = -1, u_pick_view_proj = -1, u_pick_id = -1;
  GLuint program = 0;
  GLint u_model = -1, u_view_proj = -1, u_normal_matrix = -1, u_colour = -1, u_alpha = -1,
        u_id = -1, u_lit = -1, u_shine = -1, u_light_dir = -1, u_sun_dir = -1, u_eye = -1,
        u_shadows = -1, u_shadow_matrix = -1, u_shadow_texel = -1, u_shadow_bias = -1,
        u_shadow_map = -1;
  GLuint depth_program = 0;
  GLint u_depth_model = -1, u_depth_view_proj = -1;
  GLuint shadow_fbo = 0, shadow_texture = 0;
  Eigen::Vector3d light = Eigen::Vector3d::UnitZ();  // unit, world, towards the light
  Eigen::Matrix4d shadow_view_proj = Eigen::Matrix4d::Identity();
  std::vector<Eigen::Matrix4d> shadow_models;  // caster models of the map's last pass
  bool shadow_valid = false;

  std::vector<GpuMesh> meshes;
  int box = 0, cylinder = 0, cone = 0, sphere = 0, shaft = 0;
  GpuMesh path_mesh, grid_mesh;
  std::vector<Part> parts;
  std::map<std::string, int> mesh_cache;  // obstacle mesh file + scale -> meshes index

  std::shared_ptr<const StaticScene> statics;  // what `items` were built from
  bool scene_built = false;
  bool scene_table = false;
  Eigen::AlignedBox2d table_top;  // x, y of the table's top face, m
  std::vector<Item> items;
  std::string scene_error;

  // State of the last Draw, for Pick, EncodeJpeg.
  bool drawn = false;
  Eigen::Matrix4d view_proj = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d inverse_view_proj = Eigen::Matrix4d::Identity();
  std::array<Eigen::Isometry3d, control::kDof> link_poses;
  double sim_time = 0.0;
  std::uint64_t sequence = 0;
  int triangles = 0;

  std::unique_ptr<detail::JpegEncoder> jpeg;
  std::vector<unsigned char> rgba;        // the last read picture, bottom row first
  std::vector<unsigned char> unsmoothed;  // the same before the FXAA pass

  // renderer.cpp: set-up and the frame's draw.
  ~Impl();
  bool CreateContext(std::string* error);
  bool PartModel(const Part& part, const Scene& scene, Eigen::Matrix4d& model) const;
  void DrawMesh(int mesh, const Eigen::Matrix4d& model, const Eigen::Vector3f& colour, unsigned id);
  void Draw(const Scene& scene, const view::Camera& camera);
  void DrawStatic(bool planar, float shadow_alpha);
  void DrawPlanarShadows(const std::vector<std::pair<int, Eigen::Matrix4d>>& casters, float alpha);
  void MakeCurrent() const { context->MakeCurrent(); }

  // shaders.cpp: the programs and their uniforms.
  GLuint Compile(GLenum type, const char* source, std::string* error);
  GLuint Link(const char* vertex, const char* fragment, std::string* error);
  bool CreatePrograms(std::string* error);

  // render_targets.cpp: the framebuffers at the current size, resolve and read-back.
  void DeleteTarget(Target& t);
  bool CreateTarget(Target& t, int n, bool with_id, std::string* error);
  void DrawBoth();
  void DrawColourOnly();
  bool CreateTargets(std::string* error);
  void ClearTargets();
  bool CreateFramebuffers(std::string* error);
  void Resize(int width, int height);
  void Resolve(bool pick);
  void ReadBottomUp();
  Target& DrawTarget() { return samples > 1 ? msaa : resolved; }

  // gpu_scene.cpp: meshes on the GPU, the robot's parts and the scene's items.
  void Delete(GpuMesh& m);
  int Upload(const std::vector<detail::Vertex>& vertices, GLenum usage = GL_STATIC_DRAW);
  bool LoadRobot(std::string* error);
  void BuildScene();

  // shadow_pass.cpp: the shadow map.
  void DrawShadowMap(const Scene& scene);

  // overlays.cpp: arrows, the gizmo, the path, the grid, frames and the ghost.
  void BuildGrid();
  void DrawRod(const Eigen::Vector3d& from, const Eigen::Vector3d& direction, double length,
               double radius, const Eigen::Vector3f& colour);
  void DrawTriad(const Eigen::Isometry3d& pose, double length, double radius);
  void DrawArrow(const SceneArrow& arrow);
  void DrawGizmo(const Eigen::Vector3d& centre);
  void SetIdentityModel();
  void DrawPath(const std::vector<Eigen::Vector3d>& path);
  void DrawGrid();
  void DrawGhost(const Scene& scene, const Eigen::Isometry3d& desired);
};

}  // namespace hrisim::render
