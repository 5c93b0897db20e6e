// The scene drawing of the headless renderer: shaders, the multisampled framebuffer with its ID
// attachment and its single-sample resolve, the shadow map, the robot's and the scene's meshes on
// the GPU, push arrows, the tool trace, the grid, frames and ghost; the EGL context, mesh geometry,
// projection, picking and JPEG encoding are in their own units. See renderer.h.
#include "hrisim/render/renderer.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <deque>
#include <map>
#include <numbers>

#include "egl_context.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "jpeg_encoder.h"
#include "mesh_geometry.h"
#include "picking.h"
#include "projection.h"
#include "robot_visuals.h"

namespace hrisim::render {
namespace {

using detail::GlApi;
using detail::kIdBackground;
using detail::kIdBase;
using detail::kIdLink0;
using detail::kIdOverlay;
using detail::kIdTable;
using detail::Vertex;

const Eigen::Vector3f kBackground(0.80f, 0.84f, 0.89f);
const Eigen::Vector3f kTableColour(0.70f, 0.58f, 0.44f);
const Eigen::Vector3f kObstacleColour(0.25f, 0.62f, 0.55f);
const Eigen::Vector3f kArrowColour(0.90f, 0.08f, 0.08f);
const Eigen::Vector3f kTraceColour(0.75f, 0.10f, 0.65f);
const Eigen::Vector3f kGridOnTable(0.60f, 0.50f, 0.38f);
const Eigen::Vector3f kGridOnFloor(0.64f, 0.68f, 0.74f);
const Eigen::Vector3f kGhostColour(0.45f, 0.85f, 1.00f);
const std::array<Eigen::Vector3f, 3> kAxisColours = {Eigen::Vector3f(0.90f, 0.12f, 0.12f),
                                                     Eigen::Vector3f(0.12f, 0.72f, 0.18f),
                                                     Eigen::Vector3f(0.15f, 0.32f, 0.95f)};
constexpr float kGhostAlpha = 0.35f;
constexpr int kShadowMapSize = 1024;  // texels per side (about 1.3 mm each over the arm)
constexpr double kGridStep = 0.1;     // m

struct GpuMesh {
  GLuint vao = 0;
  GLuint vbo = 0;
  int count = 0;               // vertices (triangle list)
  Eigen::AlignedBox3d bounds;  // m, mesh frame
};

// A framebuffer with a colour, an object ID (optional) and a depth renderbuffer.
struct Target {
  GLuint fbo = 0, colour = 0, id = 0, depth = 0;
};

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
  unsigned id = kIdOverlay;
};

// A static scene item (table, obstacle).
struct Item {
  int mesh = 0;
  Eigen::Matrix4d model = Eigen::Matrix4d::Identity();
  Eigen::Vector3f colour;
  unsigned id = kIdTable;
};

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat4 u_view_proj;
uniform mat3 u_normal_matrix;
out vec3 v_normal;
out vec3 v_world;
void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  v_world = world.xyz;
  v_normal = u_normal_matrix * a_normal;
  gl_Position = u_view_proj * world;
}
)";

// Lighting: ambient (with a sky-ground hemisphere term), a fill light from the camera, and the sun
// (u_sun_dir, world-fixed) whose diffuse and specular parts the shadow map takes away.
const char* kFragmentShader = R"(#version 330 core
in vec3 v_normal;
in vec3 v_world;
uniform vec3 u_colour;
uniform float u_alpha;
uniform uint u_id;
uniform float u_lit;    // 0: flat colour, 1: fully lit
uniform float u_shine;  // specular strength
uniform vec3 u_light_dir;
uniform vec3 u_sun_dir;
uniform vec3 u_eye;
uniform int u_shadows;
uniform mat4 u_shadow_matrix;  // world -> shadow map [0, 1]^3
uniform float u_shadow_texel;  // m, world size of one shadow map texel
uniform float u_shadow_bias;   // shadow map depth units
uniform sampler2DShadow u_shadow_map;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out uint o_id;
float Sunlit(vec3 n) {
  if (u_shadows == 0) return 1.0;
  vec4 p = u_shadow_matrix * vec4(v_world + n * (1.5 * u_shadow_texel), 1.0);
  if (p.z >= 1.0) return 1.0;
  // One tap: the sampler's linear filtering compares the 2 x 2 nearest texels (PCF).
  return texture(u_shadow_map, vec3(p.xy, p.z - u_shadow_bias));
}
void main() {
  vec3 c = u_colour;
  if (u_lit > 0.0) {
    vec3 n = normalize(v_normal);
    vec3 v = normalize(u_eye - v_world);
    if (dot(n, v) < 0.0) n = -n;
    float sun = max(dot(n, u_sun_dir), 0.0);
    float lit_by_sun = sun > 0.0 ? Sunlit(n) : 0.0;
    float fill = max(dot(n, u_light_dir), 0.0);
    float hemi = 0.5 + 0.5 * n.z;
    float spec = pow(max(dot(reflect(-u_sun_dir, n), v), 0.0), 24.0);
    vec3 lit = u_colour * (0.16 + 0.14 * hemi + 0.32 * fill + 0.5 * sun * lit_by_sun) +
               vec3(u_shine * spec * lit_by_sun);
    c = mix(u_colour, lit, u_lit);
  }
  o_colour = vec4(clamp(c, 0.0, 1.0), u_alpha);
  o_id = u_id;
}
)";

const char* kDepthVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_model;
uniform mat4 u_view_proj;
void main() { gl_Position = u_view_proj * (u_model * vec4(a_position, 1.0)); }
)";

const char* kDepthFragmentShader = R"(#version 330 core
void main() {}
)";

// The pick pass: object IDs only (same vertex shader as the depth pass).
const char* kIdFragmentShader = R"(#version 330 core
uniform uint u_id;
layout(location = 1) out uint o_id;
void main() { o_id = u_id; }
)";

}  // namespace

struct Renderer::Impl {
  RenderOptions options;
  std::unique_ptr<detail::EglContext> context;  // destroyed after the GL objects below
  GlApi gl;

  // With samples > 1 a picture is drawn into `msaa` (colour, depth), its colour resolved into
  // `resolved` when read, and the IDs and depth for picking drawn into `resolved` by a
  // single-sample pick pass on the first Pick after the Draw; with 1 sample everything is drawn
  // straight into `resolved`.
  int samples = 1;
  Target msaa, resolved;
  bool colour_resolved = true, pick_resolved = true;  // `resolved` holds the last Draw's
  std::vector<PickDraw> pick_draws;                   // the last Draw's opaque meshes
  bool record_picks = false;
  bool trace_drawn = false;  // by the last Draw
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
  GpuMesh trace_mesh, grid_mesh;
  std::vector<Part> parts;
  std::map<std::string, int> mesh_cache;  // obstacle mesh file + scale -> meshes index

  std::shared_ptr<const hri::Scenario> scene;
  bool scene_built = false;
  bool scene_table = false;
  std::vector<Item> items;
  std::string scene_error;

  std::deque<Eigen::Vector3f> trace;
  double last_sim_time = -1.0;

  // State of the last Draw, for Pick, EncodeJpeg.
  bool drawn = false;
  Eigen::Matrix4d view_proj = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d inverse_view_proj = Eigen::Matrix4d::Identity();
  std::array<Eigen::Isometry3d, control::kDof> link_poses;
  double sim_time = 0.0;
  std::uint64_t sequence = 0;
  int triangles = 0;

  std::unique_ptr<detail::JpegEncoder> jpeg;
  std::vector<unsigned char> rgba;  // the last read picture, bottom row first

  ~Impl() {
    if (context) {
      MakeCurrent();
      for (GpuMesh& m : meshes) Delete(m);
      Delete(trace_mesh);
      Delete(grid_mesh);
      for (GLuint p : {program, depth_program, id_program}) {
        if (p != 0) gl.DeleteProgram(p);
      }
      DeleteTarget(msaa);
      DeleteTarget(resolved);
      if (shadow_fbo != 0) gl.DeleteFramebuffers(1, &shadow_fbo);
      if (shadow_texture != 0) gl.DeleteTextures(1, &shadow_texture);
    }
  }

  void Delete(GpuMesh& m) {
    if (m.vbo != 0) gl.DeleteBuffers(1, &m.vbo);
    if (m.vao != 0) gl.DeleteVertexArrays(1, &m.vao);
    m = GpuMesh{};
  }

  void MakeCurrent() const { context->MakeCurrent(); }

  bool CreateContext(std::string* error) {
    context = detail::EglContext::Create(error);
    if (!context) return false;
    gl = context->gl();
    return true;
  }

  GLuint Compile(GLenum type, const char* source, std::string* error) {
    GLuint shader = gl.CreateShader(type);
    gl.ShaderSource(shader, 1, &source, nullptr);
    gl.CompileShader(shader);
    GLint ok = 0;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok == GL_FALSE) {
      char log[2048] = {};
      gl.GetShaderInfoLog(shader, sizeof log, nullptr, log);
      *error = std::string("shader compilation failed: ") + log;
      gl.DeleteShader(shader);
      return 0;
    }
    return shader;
  }

  GLuint Link(const char* vertex, const char* fragment, std::string* error) {
    const GLuint vs = Compile(GL_VERTEX_SHADER, vertex, error);
    if (vs == 0) return 0;
    const GLuint fs = Compile(GL_FRAGMENT_SHADER, fragment, error);
    if (fs == 0) {
      gl.DeleteShader(vs);
      return 0;
    }
    GLuint p = gl.CreateProgram();
    gl.AttachShader(p, vs);
    gl.AttachShader(p, fs);
    gl.LinkProgram(p);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (ok == GL_FALSE) {
      char log[2048] = {};
      gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
      *error = std::string("shader link failed: ") + log;
      gl.DeleteProgram(p);
      return 0;
    }
    return p;
  }

  bool CreatePrograms(std::string* error) {
    program = Link(kVertexShader, kFragmentShader, error);
    if (program == 0) return false;
    auto at = [&](const char* name) { return gl.GetUniformLocation(program, name); };
    u_model = at("u_model");
    u_view_proj = at("u_view_proj");
    u_normal_matrix = at("u_normal_matrix");
    u_colour = at("u_colour");
    u_alpha = at("u_alpha");
    u_id = at("u_id");
    u_lit = at("u_lit");
    u_shine = at("u_shine");
    u_light_dir = at("u_light_dir");
    u_sun_dir = at("u_sun_dir");
    u_eye = at("u_eye");
    u_shadows = at("u_shadows");
    u_shadow_matrix = at("u_shadow_matrix");
    u_shadow_texel = at("u_shadow_texel");
    u_shadow_bias = at("u_shadow_bias");
    u_shadow_map = at("u_shadow_map");
    depth_program = Link(kDepthVertexShader, kDepthFragmentShader, error);
    if (depth_program == 0) return false;
    u_depth_model = gl.GetUniformLocation(depth_program, "u_model");
    u_depth_view_proj = gl.GetUniformLocation(depth_program, "u_view_proj");
    id_program = Link(kDepthVertexShader, kIdFragmentShader, error);
    if (id_program == 0) return false;
    u_pick_model = gl.GetUniformLocation(id_program, "u_model");
    u_pick_view_proj = gl.GetUniformLocation(id_program, "u_view_proj");
    u_pick_id = gl.GetUniformLocation(id_program, "u_id");
    return true;
  }

  void DeleteTarget(Target& t) {
    if (t.fbo != 0) gl.DeleteFramebuffers(1, &t.fbo);
    for (GLuint rb : {t.colour, t.id, t.depth}) {
      if (rb != 0) gl.DeleteRenderbuffers(1, &rb);
    }
    t = Target{};
  }

  // A framebuffer of the current size with `n` samples (1: single-sample storage), with an ID
  // attachment when `with_id`.
  bool CreateTarget(Target& t, int n, bool with_id, std::string* error) {
    const int w = options.width, h = options.height;
    gl.GenFramebuffers(1, &t.fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, t.fbo);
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
    storage(t.colour, GL_RGBA8, GL_COLOR_ATTACHMENT0);
    if (with_id) storage(t.id, GL_R32UI, GL_COLOR_ATTACHMENT1);
    storage(t.depth, GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT);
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

  // Colour and (where the bound target has one) ID outputs written: the opaque scene.
  void DrawBoth() {
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, DrawTarget().id != 0
                                                        ? GLenum{GL_COLOR_ATTACHMENT1}
                                                        : GLenum{GL_NONE}};
    gl.DrawBuffers(2, buffers);
  }
  // Colour only: the ID attachment keeps what lies behind (decorations, the ghost).
  void DrawColourOnly() {
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_NONE};
    gl.DrawBuffers(2, buffers);
  }

  // The draw and resolve framebuffers at the current size; samples fall back to 1 when the
  // multisampled one cannot be made.
  bool CreateTargets(std::string* error) {
    if (!CreateTarget(resolved, 1, true, error)) return false;
    if (samples > 1) {
      std::string msaa_error;
      if (!CreateTarget(msaa, samples, false, &msaa_error)) {
        DeleteTarget(msaa);
        samples = 1;
      }
    }
    gl.GetError();
    ClearTargets();
    return true;
  }

  Target& DrawTarget() { return samples > 1 ? msaa : resolved; }

  void ClearTargets() {
    const GLfloat background[4] = {kBackground.x(), kBackground.y(), kBackground.z(), 1.0f};
    const GLuint no_id[4] = {kIdBackground, 0, 0, 0};
    const GLfloat far_depth = 1.0f;
    for (Target* t : {&resolved, &msaa}) {
      if (t->fbo == 0) continue;
      gl.BindFramebuffer(GL_FRAMEBUFFER, t->fbo);
      gl.ClearBufferfv(GL_COLOR, 0, background);
      if (t->id != 0) gl.ClearBufferuiv(GL_COLOR, 1, no_id);
      gl.ClearBufferfv(GL_DEPTH, 0, &far_depth);
    }
    colour_resolved = pick_resolved = true;
  }

  bool CreateFramebuffers(std::string* error) {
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
      gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_texture,
                              0);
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

  void Resize(int width, int height) {
    const auto [w, h] = ClampRenderSize(width, height);
    if (w == options.width && h == options.height) return;
    MakeCurrent();
    const int old_w = options.width, old_h = options.height;
    DeleteTarget(msaa);
    DeleteTarget(resolved);
    options.width = w;
    options.height = h;
    std::string error;
    if (!CreateTargets(&error)) {  // keep the size that worked
      DeleteTarget(resolved);
      options.width = old_w;
      options.height = old_h;
      CreateTargets(&error);
    }
    drawn = false;
  }

  int Upload(const std::vector<Vertex>& vertices, GLenum usage = GL_STATIC_DRAW) {
    GpuMesh m;
    gl.GenVertexArrays(1, &m.vao);
    gl.BindVertexArray(m.vao);
    gl.GenBuffers(1, &m.vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
                  vertices.empty() ? nullptr : vertices.data(), usage);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), nullptr);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                           reinterpret_cast<const void*>(offsetof(Vertex, normal)));
    gl.EnableVertexAttribArray(1);
    gl.BindVertexArray(0);
    m.count = static_cast<int>(vertices.size());
    for (const Vertex& v : vertices) {
      m.bounds.extend(Eigen::Vector3d(v.position[0], v.position[1], v.position[2]));
    }
    meshes.push_back(m);
    return static_cast<int>(meshes.size()) - 1;
  }

  bool LoadRobot(std::string* error) {
    const std::string path = options.urdf_path.empty() ? hri::ResolveAssetPath("lwr4/lwr4.urdf")
                                                       : hri::ResolveAssetPath(options.urdf_path);
    std::vector<detail::RobotVisual> visuals;
    if (!detail::LoadRobotVisuals(path, visuals, error)) return false;
    std::map<std::string, int> file_meshes;
    for (const detail::RobotVisual& visual : visuals) {
      Part part;
      part.link = visual.link;
      part.link_to_visual = visual.link_to_visual;
      part.colour = visual.colour;
      part.scale = visual.size;
      part.tool = visual.link == control::kDof - 1 && visual.fixed_child;
      switch (visual.shape) {
        case detail::VisualShape::kMesh: {
          const std::string key = visual.mesh_file + "|" + std::to_string(visual.size.x()) + "," +
                                  std::to_string(visual.size.y()) + "," +
                                  std::to_string(visual.size.z());
          auto it = file_meshes.find(key);
          if (it == file_meshes.end()) {
            std::vector<Vertex> vertices;
            if (!detail::LoadMeshFile(visual.mesh_file, visual.size, vertices, error)) return false;
            it = file_meshes.emplace(key, Upload(vertices)).first;
          }
          part.mesh = it->second;
          part.scale = Eigen::Vector3d::Ones();  // scaled in the vertices
          break;
        }
        case detail::VisualShape::kBox:
          part.mesh = box;
          break;
        case detail::VisualShape::kCylinder:
          part.mesh = cylinder;
          break;
        case detail::VisualShape::kSphere:
          part.mesh = sphere;
          break;
      }
      parts.push_back(part);
    }
    // Without a separate tool link the last link stands for the tool.
    if (std::none_of(parts.begin(), parts.end(), [](const Part& p) { return p.tool; })) {
      for (Part& p : parts) p.tool = p.link == control::kDof - 1;
    }
    return true;
  }

  void BuildScene() {
    items.clear();
    scene_error.clear();
    const hri::Scene default_scene;
    const hri::Scene& s = scene ? scene->scene : default_scene;
    auto affine = [](const Eigen::Vector3d& position, const Eigen::Vector3d& scale) {
      Eigen::Affine3d a = Eigen::Affine3d::Identity();
      a.translate(position);
      a.scale(scale);
      return a.matrix();
    };
    scene_table = s.table;
    if (s.table)
      items.push_back(
          {box, affine(physics::TableCentre(), physics::TableSize()), kTableColour, kIdTable});
    unsigned id = kIdTable + 1;
    for (const physics::ObstacleDesc& o : s.obstacles) {
      Item item{box, Eigen::Matrix4d::Identity(), kObstacleColour, id++};
      switch (o.shape) {
        case physics::ObstacleShape::kBox:
          item.model = affine(o.position, o.size);
          break;
        case physics::ObstacleShape::kCylinder:
          item.mesh = cylinder;
          item.model = affine(o.position, Eigen::Vector3d(o.radius, o.radius, o.length));
          break;
        case physics::ObstacleShape::kSphere:
          item.mesh = sphere;
          item.model = affine(o.position, Eigen::Vector3d::Constant(o.radius));
          break;
        case physics::ObstacleShape::kMesh: {
          const std::string key = o.mesh_file + "|" + std::to_string(o.scale);
          auto it = mesh_cache.find(key);
          if (it == mesh_cache.end()) {
            std::vector<Vertex> vertices;
            std::string error;
            if (detail::LoadMeshFile(o.mesh_file, Eigen::Vector3d::Constant(o.scale), vertices,
                                     &error)) {
              it = mesh_cache.emplace(key, Upload(vertices)).first;
            } else {
              scene_error = error;  // drawn as a 10 cm cube instead
              it = mesh_cache.emplace(key, -1).first;
            }
          }
          if (it->second >= 0) {
            item.mesh = it->second;
            item.model = affine(o.position, Eigen::Vector3d::Ones());
          } else {
            item.model = affine(o.position, Eigen::Vector3d::Constant(0.1));
          }
          break;
        }
      }
      items.push_back(item);
    }
    BuildGrid();
    shadow_valid = false;
    scene_built = true;
  }

  // Lines every kGridStep over the table top (or a floor patch around the robot), 1 mm above it.
  void BuildGrid() {
    Eigen::Vector2d lo(-1.0, -1.2), hi(1.5, 1.2);
    if (scene_table) {
      const Eigen::Vector3d c = physics::TableCentre(), half = 0.5 * physics::TableSize();
      lo = c.head<2>() - half.head<2>();
      hi = c.head<2>() + half.head<2>();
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

  // The world model of a robot part in `snapshot`, false when its link pose is not finite.
  bool PartModel(const Part& part, const hri::Snapshot& snapshot, Eigen::Matrix4d& model) const {
    Eigen::Isometry3d carrier = Eigen::Isometry3d::Identity();  // base: the world origin
    if (part.link >= 0) {
      carrier = snapshot.link_poses[static_cast<size_t>(part.link)];
      if (!carrier.matrix().allFinite()) return false;
    }
    model = (carrier * part.link_to_visual).matrix();
    model.topLeftCorner<3, 3>() *= part.scale.asDiagonal();
    return true;
  }

  // The shadow map of the robot and the obstacles (the table only receives); redrawn only when a
  // caster moved or the scene changed.
  void DrawShadowMap(const hri::Snapshot& snapshot) {
    std::vector<Eigen::Matrix4d> models;
    std::vector<int> mesh_of;
    Eigen::AlignedBox3d casters, receivers;
    for (const Part& part : parts) {
      Eigen::Matrix4d model;
      if (!PartModel(part, snapshot, model)) continue;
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

  void DrawMesh(int mesh, const Eigen::Matrix4d& model, const Eigen::Vector3f& colour,
                unsigned id) {
    const GpuMesh& m = meshes[static_cast<size_t>(mesh)];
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

  // A cylinder of `radius` (m) from `from` along the unit `direction` for `length` (m).
  void DrawRod(const Eigen::Vector3d& from, const Eigen::Vector3d& direction, double length,
               double radius, const Eigen::Vector3f& colour) {
    const Eigen::Matrix3d r =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), direction).toRotationMatrix();
    Eigen::Affine3d model = Eigen::Affine3d::Identity();
    model.translate(from).rotate(r).scale(Eigen::Vector3d(radius, radius, length));
    DrawMesh(shaft, model.matrix(), colour, kIdOverlay);
  }

  // x, y, z axes of `pose` (world) as red, green, blue rods of `length` (m).
  void DrawTriad(const Eigen::Isometry3d& pose, double length, double radius) {
    if (!pose.matrix().allFinite()) return;
    for (int k = 0; k < 3; ++k) {
      DrawRod(pose.translation(), pose.linear().col(k).normalized(), length, radius,
              kAxisColours[static_cast<size_t>(k)]);
    }
  }

  void DrawArrow(const hri::PushView& push) {
    const double force = push.force_world.norm();
    if (!(force > 1e-9) || !push.point_world.allFinite()) return;
    const Eigen::Vector3d d = push.force_world / force;
    const double length =
        std::clamp(force * options.arrow_metres_per_newton, 0.03, options.arrow_max_length);
    const double head = std::min(0.06, 0.4 * length), head_radius = 0.022, shaft_radius = 0.008;
    const Eigen::Matrix3d r =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
    const Eigen::Vector3d tip = push.point_world, head_base = tip - head * d;
    const Eigen::Vector3d tail = tip - length * d;
    gl.Uniform1f(u_lit, 0.6f);  // partly self-lit: arrows stay vivid from every side
    DrawRod(tail, d, length - head, shaft_radius, kArrowColour);
    Eigen::Affine3d head_model = Eigen::Affine3d::Identity();
    head_model.translate(head_base).rotate(r).scale(
        Eigen::Vector3d(head_radius, head_radius, head));
    DrawMesh(cone, head_model.matrix(), kArrowColour, kIdOverlay);
    gl.Uniform1f(u_lit, 1.0f);
  }

  // The target gizmo under teleoperation, at the target (else the reference): arrows along world
  // x, y, z to move it and rings about them to turn it, opaque and pickable (IDs detail::kIdGizmo0
  // + h).
  void DrawGizmo(const hri::Snapshot& snapshot) {
    if (!snapshot.teleop.live) return;
    const Eigen::Vector3d centre = snapshot.teleop.target.value_or(snapshot.desired_position);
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
        DrawMesh(shaft, seg.matrix(), ring_colour,
                 detail::kIdGizmo0 + 3 + static_cast<unsigned>(k));
      }
    }
    gl.Uniform1f(u_lit, 1.0f);
  }

  void UpdateTrace(const hri::Snapshot& snapshot) {
    if (options.trace_length <= 0) return;
    if (snapshot.sim_time < last_sim_time - 1e-9) trace.clear();  // a new session
    last_sim_time = snapshot.sim_time;
    const Eigen::Vector3d p = snapshot.tool_pose.translation();
    if (!p.allFinite()) return;
    const Eigen::Vector3f pf = p.cast<float>();
    if (!trace.empty() && (trace.back() - pf).norm() < 5e-4f) return;
    trace.push_back(pf);
    while (static_cast<int>(trace.size()) > options.trace_length) trace.pop_front();
  }

  void SetIdentityModel() {
    const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
    const Eigen::Matrix3f identity3 = Eigen::Matrix3f::Identity();
    gl.UniformMatrix4fv(u_model, 1, GL_FALSE, identity.data());
    gl.UniformMatrix3fv(u_normal_matrix, 1, GL_FALSE, identity3.data());
  }

  void DrawTrace() {
    trace_drawn = trace.size() >= 2;
    if (!trace_drawn) return;
    std::vector<Vertex> v;
    v.reserve(trace.size());
    for (const Eigen::Vector3f& p : trace) v.push_back({{p.x(), p.y(), p.z()}, {0, 0, 1}});
    gl.BindBuffer(GL_ARRAY_BUFFER, trace_mesh.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)), v.data(),
                  GL_STREAM_DRAW);
    trace_mesh.count = static_cast<int>(v.size());
    SetIdentityModel();
    gl.Uniform3fv(u_colour, 1, kTraceColour.data());
    gl.Uniform1ui(u_id, kIdOverlay);
    gl.Uniform1f(u_lit, 0.0f);
    gl.BindVertexArray(trace_mesh.vao);
    gl.LineWidth(2.0f);
    gl.DrawArrays(GL_LINE_STRIP, 0, static_cast<GLsizei>(v.size()));
    gl.GetError();  // a driver without wide lines refuses the width; the line is still drawn
    gl.Uniform1f(u_lit, 1.0f);
  }

  void DrawGrid() {
    if (grid_mesh.count == 0) return;
    SetIdentityModel();
    gl.Uniform3fv(u_colour, 1, (scene_table ? kGridOnTable : kGridOnFloor).data());
    gl.Uniform1f(u_shine, 0.0f);
    gl.BindVertexArray(grid_mesh.vao);
    gl.DrawArrays(GL_LINES, 0, grid_mesh.count);
  }

  // The desired tool pose, false when the snapshot has none (desired_position exactly zero).
  static bool DesiredPose(const hri::Snapshot& snapshot, Eigen::Isometry3d& pose) {
    if (snapshot.desired_position.isZero(0.0) || !snapshot.desired_position.allFinite() ||
        !snapshot.desired_orientation.coeffs().allFinite() ||
        !(snapshot.desired_orientation.norm() > 1e-9)) {
      return false;
    }
    pose = Eigen::Isometry3d::Identity();
    pose.translate(snapshot.desired_position);
    pose.rotate(snapshot.desired_orientation.normalized());
    return true;
  }

  // The tool parts moved from the tool pose to the desired pose, translucent; behind coincident
  // surfaces of the real tool (polygon offset), so a tool on target shows no ghost.
  void DrawGhost(const hri::Snapshot& snapshot, const Eigen::Isometry3d& desired) {
    if (!snapshot.tool_pose.matrix().allFinite()) return;
    const Eigen::Matrix4d shift = (desired * snapshot.tool_pose.inverse()).matrix();
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl.Enable(GL_POLYGON_OFFSET_FILL);
    gl.PolygonOffset(1.0f, 4.0f);
    gl.Uniform1f(u_alpha, kGhostAlpha);
    gl.Uniform1f(u_shine, 0.3f);
    for (const Part& part : parts) {
      Eigen::Matrix4d model;
      if (!part.tool || !PartModel(part, snapshot, model)) continue;
      DrawMesh(part.mesh, shift * model, kGhostColour, kIdOverlay);
    }
    gl.Uniform1f(u_alpha, 1.0f);
    gl.Disable(GL_POLYGON_OFFSET_FILL);
    gl.Disable(GL_BLEND);
  }

  void Draw(const hri::Snapshot& snapshot, const Camera& camera) {
    MakeCurrent();
    if (!scene_built || snapshot.scene != scene) {
      scene = snapshot.scene;
      BuildScene();
    }
    UpdateTrace(snapshot);
    triangles = 0;
    if (options.shadows) DrawShadowMap(snapshot);

    Target& target = DrawTarget();
    gl.BindFramebuffer(GL_FRAMEBUFFER, target.fbo);
    gl.Viewport(0, 0, options.width, options.height);
    const GLfloat background[4] = {kBackground.x(), kBackground.y(), kBackground.z(), 1.0f};
    const GLuint no_id[4] = {kIdBackground, 0, 0, 0};
    const GLfloat far_depth = 1.0f;
    DrawBoth();
    gl.ClearBufferfv(GL_COLOR, 0, background);
    if (target.id != 0) gl.ClearBufferuiv(GL_COLOR, 1, no_id);
    gl.ClearBufferfv(GL_DEPTH, 0, &far_depth);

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

    gl.UseProgram(program);
    gl.UniformMatrix4fv(u_view_proj, 1, GL_FALSE, view_proj_f.data());
    gl.Uniform3fv(u_light_dir, 1, fill.data());
    gl.Uniform3fv(u_sun_dir, 1, sun_f.data());
    gl.Uniform3fv(u_eye, 1, eye_f.data());
    gl.Uniform1f(u_lit, 1.0f);
    gl.Uniform1f(u_alpha, 1.0f);
    gl.Uniform1i(u_shadows, options.shadows ? 1 : 0);
    gl.Uniform1i(u_shadow_map, 0);
    if (options.shadows) {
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

    link_poses = snapshot.link_poses;
    pick_draws.clear();
    record_picks = true;
    gl.Uniform1f(u_shine, 0.18f);
    for (const Part& part : parts) {
      Eigen::Matrix4d model;
      if (!PartModel(part, snapshot, model)) continue;
      const unsigned id = part.link < 0 ? kIdBase : kIdLink0 + static_cast<unsigned>(part.link);
      DrawMesh(part.mesh, model, part.colour, id);
    }
    gl.Uniform1f(u_shine, 0.05f);
    for (const Item& item : items) DrawMesh(item.mesh, item.model, item.colour, item.id);
    gl.Uniform1f(u_shine, 0.18f);
    for (const hri::PushView& push : snapshot.pushes) DrawArrow(push);
    DrawTrace();
    if (options.gizmo) DrawGizmo(snapshot);
    record_picks = false;

    // Decorations: seen where nothing stands in front of them, but they neither hide what lies
    // behind from a pick (no depth, no ID written) nor from each other.
    DrawColourOnly();
    gl.DepthMask(GL_FALSE);
    if (options.grid) DrawGrid();
    gl.Uniform1f(u_shine, 0.1f);
    gl.Uniform1f(u_lit, 0.6f);
    if (options.frames) {
      DrawTriad(Eigen::Isometry3d::Identity(), 0.15, 0.004);
      DrawTriad(snapshot.tool_pose, 0.08, 0.003);
    }
    Eigen::Isometry3d desired;
    const bool ghost = options.ghost && DesiredPose(snapshot, desired);
    if (ghost) DrawTriad(desired, 0.05, 0.0025);
    gl.Uniform1f(u_lit, 1.0f);
    if (ghost) DrawGhost(snapshot, desired);
    gl.DepthMask(GL_TRUE);
    DrawBoth();
    gl.BindVertexArray(0);
    gl.BindTexture(GL_TEXTURE_2D, 0);

    colour_resolved = pick_resolved = samples == 1;
    sim_time = snapshot.sim_time;
    sequence = snapshot.sequence;
    drawn = true;
  }

  // Makes `resolved` hold the last Draw's colour (a multisample resolve) or, for `pick`, its IDs
  // and depth (the opaque meshes and the trace drawn again, one sample per pixel centre).
  void Resolve(bool pick) {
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
    if (trace_drawn) {  // trace_mesh still holds the last Draw's trace
      const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
      gl.UniformMatrix4fv(u_pick_model, 1, GL_FALSE, identity.data());
      gl.Uniform1ui(u_pick_id, kIdOverlay);
      gl.BindVertexArray(trace_mesh.vao);
      gl.LineWidth(2.0f);
      gl.DrawArrays(GL_LINE_STRIP, 0, trace_mesh.count);
      gl.GetError();
    }
    gl.BindVertexArray(0);
    const GLenum both[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    gl.DrawBuffers(2, both);
  }

  // The framebuffer's RGBA bytes (the attachment's own layout: no conversion), bottom row first.
  void ReadBottomUp() {
    MakeCurrent();
    Resolve(false);
    rgba.resize(static_cast<size_t>(options.width) * options.height * 4);
    gl.BindFramebuffer(GL_FRAMEBUFFER, resolved.fbo);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.ReadPixels(0, 0, options.width, options.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  }
};

std::pair<int, int> ClampRenderSize(int width, int height) {
  return {std::clamp(width, kMinPictureWidth, kMaxPictureWidth),
          std::clamp(height, kMinPictureHeight, kMaxPictureHeight)};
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
  for (GpuMesh* owned : {&impl->trace_mesh, &impl->grid_mesh}) {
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

void Renderer::Draw(const hri::Snapshot& snapshot, const Camera& camera) {
  impl_->Draw(snapshot, camera);
}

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

Eigen::Vector2d Renderer::Project(const Eigen::Vector3d& world, const Camera& camera) const {
  const int w = impl_->options.width, h = impl_->options.height;
  return detail::ProjectToPixel(detail::ViewProjection(camera, w, h), world, w, h);
}

void Renderer::ClearTrace() { impl_->trace.clear(); }
void Renderer::Resize(int width, int height) { impl_->Resize(width, height); }
int Renderer::width() const { return impl_->options.width; }
int Renderer::height() const { return impl_->options.height; }
int Renderer::samples() const { return impl_->samples; }
const std::string& Renderer::gl_description() const { return impl_->context->description(); }
int Renderer::last_triangle_count() const { return impl_->triangles; }

}  // namespace hrisim::render
