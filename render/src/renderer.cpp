// The scene drawing of the headless renderer: shaders, the framebuffer with its ID attachment,
// the robot's and the scene's meshes on the GPU, push arrows and the tool trace; the EGL context,
// mesh geometry, projection, picking and JPEG encoding are in their own units. See renderer.h.
#include "hrisim/render/renderer.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cstring>
#include <deque>
#include <map>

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

struct GpuMesh {
  GLuint vao = 0;
  GLuint vbo = 0;
  int count = 0;  // vertices (triangle list)
};

// A robot visual: mesh, the link it moves with and its fixed offset from that link's frame.
struct Part {
  int mesh = 0;   // index into meshes_
  int link = -1;  // -1 base, 0..6
  Eigen::Isometry3d link_to_visual = Eigen::Isometry3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  // primitives only
  Eigen::Vector3f colour = Eigen::Vector3f(0.6f, 0.6f, 0.6f);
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

const char* kFragmentShader = R"(#version 330 core
in vec3 v_normal;
in vec3 v_world;
uniform vec3 u_colour;
uniform uint u_id;
uniform float u_lit;  // 0: flat colour, 1: fully lit
uniform vec3 u_light_dir;
uniform vec3 u_eye;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out uint o_id;
void main() {
  vec3 c = u_colour;
  if (u_lit > 0.0) {
    vec3 n = normalize(v_normal);
    vec3 v = normalize(u_eye - v_world);
    if (dot(n, v) < 0.0) n = -n;
    float diffuse = max(dot(n, u_light_dir), 0.0);
    float hemi = 0.5 + 0.5 * n.z;
    float spec = pow(max(dot(reflect(-u_light_dir, n), v), 0.0), 24.0);
    vec3 lit = u_colour * (0.18 + 0.14 * hemi + 0.68 * diffuse) + vec3(0.18 * spec);
    c = mix(u_colour, lit, u_lit);
  }
  o_colour = vec4(clamp(c, 0.0, 1.0), 1.0);
  o_id = u_id;
}
)";

}  // namespace

struct Renderer::Impl {
  RenderOptions options;
  std::unique_ptr<detail::EglContext> context;  // destroyed after the GL objects below
  GlApi gl;

  GLuint fbo = 0;
  GLuint colour_rb = 0, id_rb = 0, depth_rb = 0;
  GLuint program = 0;
  GLint u_model = -1, u_view_proj = -1, u_normal_matrix = -1, u_colour = -1, u_id = -1, u_lit = -1,
        u_light_dir = -1, u_eye = -1;

  std::vector<GpuMesh> meshes;
  int box = 0, cylinder = 0, cone = 0, sphere = 0, shaft = 0;
  GpuMesh trace_mesh;
  std::vector<Part> parts;
  std::map<std::string, int> mesh_cache;  // obstacle mesh file + scale -> meshes index

  std::shared_ptr<const hri::Scenario> scene;
  bool scene_built = false;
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
  std::vector<unsigned char> rgb;

  ~Impl() {
    if (context) {
      MakeCurrent();
      for (GpuMesh& m : meshes) Delete(m);
      Delete(trace_mesh);
      if (program != 0) gl.DeleteProgram(program);
      if (fbo != 0) gl.DeleteFramebuffers(1, &fbo);
      for (GLuint rb : {colour_rb, id_rb, depth_rb}) {
        if (rb != 0) gl.DeleteRenderbuffers(1, &rb);
      }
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

  bool CreateProgram(std::string* error) {
    const GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader, error);
    if (vs == 0) return false;
    const GLuint fs = Compile(GL_FRAGMENT_SHADER, kFragmentShader, error);
    if (fs == 0) {
      gl.DeleteShader(vs);
      return false;
    }
    program = gl.CreateProgram();
    gl.AttachShader(program, vs);
    gl.AttachShader(program, fs);
    gl.LinkProgram(program);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint ok = 0;
    gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok == GL_FALSE) {
      char log[2048] = {};
      gl.GetProgramInfoLog(program, sizeof log, nullptr, log);
      *error = std::string("shader link failed: ") + log;
      return false;
    }
    u_model = gl.GetUniformLocation(program, "u_model");
    u_view_proj = gl.GetUniformLocation(program, "u_view_proj");
    u_normal_matrix = gl.GetUniformLocation(program, "u_normal_matrix");
    u_colour = gl.GetUniformLocation(program, "u_colour");
    u_id = gl.GetUniformLocation(program, "u_id");
    u_lit = gl.GetUniformLocation(program, "u_lit");
    u_light_dir = gl.GetUniformLocation(program, "u_light_dir");
    u_eye = gl.GetUniformLocation(program, "u_eye");
    return true;
  }

  bool CreateFramebuffer(std::string* error) {
    const int w = options.width, h = options.height;
    gl.GenFramebuffers(1, &fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    auto storage = [&](GLuint& rb, GLenum format, GLenum attachment) {
      gl.GenRenderbuffers(1, &rb);
      gl.BindRenderbuffer(GL_RENDERBUFFER, rb);
      gl.RenderbufferStorage(GL_RENDERBUFFER, format, w, h);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
    };
    storage(colour_rb, GL_RGBA8, GL_COLOR_ATTACHMENT0);
    storage(id_rb, GL_R32UI, GL_COLOR_ATTACHMENT1);
    storage(depth_rb, GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT);
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    gl.DrawBuffers(2, buffers);
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      *error = "framebuffer incomplete (status 0x" + std::to_string(status) + ")";
      return false;
    }
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    return true;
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
    scene_built = true;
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
    Eigen::Affine3d shaft_model = Eigen::Affine3d::Identity();
    shaft_model.translate(tail).rotate(r).scale(
        Eigen::Vector3d(shaft_radius, shaft_radius, length - head));
    gl.Uniform1f(u_lit, 0.6f);  // partly self-lit: arrows stay vivid from every side
    DrawMesh(shaft, shaft_model.matrix(), kArrowColour, kIdOverlay);
    Eigen::Affine3d head_model = Eigen::Affine3d::Identity();
    head_model.translate(head_base).rotate(r).scale(
        Eigen::Vector3d(head_radius, head_radius, head));
    DrawMesh(cone, head_model.matrix(), kArrowColour, kIdOverlay);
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

  void DrawTrace() {
    if (trace.size() < 2) return;
    std::vector<Vertex> v;
    v.reserve(trace.size());
    for (const Eigen::Vector3f& p : trace) v.push_back({{p.x(), p.y(), p.z()}, {0, 0, 1}});
    gl.BindBuffer(GL_ARRAY_BUFFER, trace_mesh.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)), v.data(),
                  GL_STREAM_DRAW);
    const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
    const Eigen::Matrix3f identity3 = Eigen::Matrix3f::Identity();
    gl.UniformMatrix4fv(u_model, 1, GL_FALSE, identity.data());
    gl.UniformMatrix3fv(u_normal_matrix, 1, GL_FALSE, identity3.data());
    gl.Uniform3fv(u_colour, 1, kTraceColour.data());
    gl.Uniform1ui(u_id, kIdOverlay);
    gl.Uniform1f(u_lit, 0.0f);
    gl.BindVertexArray(trace_mesh.vao);
    gl.LineWidth(2.0f);
    gl.DrawArrays(GL_LINE_STRIP, 0, static_cast<GLsizei>(v.size()));
    gl.GetError();  // a driver without wide lines refuses the width; the line is still drawn
    gl.Uniform1f(u_lit, 1.0f);
  }

  void Draw(const hri::Snapshot& snapshot, const Camera& camera) {
    MakeCurrent();
    if (!scene_built || snapshot.scene != scene) {
      scene = snapshot.scene;
      BuildScene();
    }
    UpdateTrace(snapshot);
    triangles = 0;
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.Viewport(0, 0, options.width, options.height);
    const GLfloat background[4] = {kBackground.x(), kBackground.y(), kBackground.z(), 1.0f};
    const GLuint no_id[4] = {kIdBackground, 0, 0, 0};
    const GLfloat far_depth = 1.0f;
    gl.ClearBufferfv(GL_COLOR, 0, background);
    gl.ClearBufferuiv(GL_COLOR, 1, no_id);
    gl.ClearBufferfv(GL_DEPTH, 0, &far_depth);

    view_proj = detail::ViewProjection(camera, options.width, options.height);
    inverse_view_proj = view_proj.inverse();
    const Eigen::Vector3d eye = camera.Eye();
    const Eigen::Vector3d back = (eye - camera.target).normalized();
    Eigen::Vector3d right = Eigen::Vector3d::UnitZ().cross(back);
    if (right.norm() < 1e-9) right = Eigen::Vector3d::UnitX();
    right.normalize();
    const Eigen::Vector3d up = back.cross(right);
    // A key light above the camera and a little to its left.
    const Eigen::Vector3f light = (back + 0.9 * up - 0.45 * right).normalized().cast<float>();
    const Eigen::Matrix4f view_proj_f = view_proj.cast<float>();
    const Eigen::Vector3f eye_f = eye.cast<float>();

    gl.UseProgram(program);
    gl.UniformMatrix4fv(u_view_proj, 1, GL_FALSE, view_proj_f.data());
    gl.Uniform3fv(u_light_dir, 1, light.data());
    gl.Uniform3fv(u_eye, 1, eye_f.data());
    gl.Uniform1f(u_lit, 1.0f);

    link_poses = snapshot.link_poses;
    for (const Part& part : parts) {
      Eigen::Isometry3d carrier = Eigen::Isometry3d::Identity();  // base: the world origin
      if (part.link >= 0) {
        carrier = snapshot.link_poses[static_cast<size_t>(part.link)];
        if (!carrier.matrix().allFinite()) continue;
      }
      Eigen::Matrix4d model = (carrier * part.link_to_visual).matrix();
      model.topLeftCorner<3, 3>() *= part.scale.asDiagonal();
      const unsigned id = part.link < 0 ? kIdBase : kIdLink0 + static_cast<unsigned>(part.link);
      DrawMesh(part.mesh, model, part.colour, id);
    }
    for (const Item& item : items) DrawMesh(item.mesh, item.model, item.colour, item.id);
    for (const hri::PushView& push : snapshot.pushes) DrawArrow(push);
    DrawTrace();
    gl.BindVertexArray(0);

    sim_time = snapshot.sim_time;
    sequence = snapshot.sequence;
    drawn = true;
  }

  // The framebuffer's RGB bytes, bottom row first.
  void ReadBottomUp() {
    MakeCurrent();
    rgb.resize(static_cast<size_t>(options.width) * options.height * 3);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.ReadPixels(0, 0, options.width, options.height, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
  }
};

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
  if (!impl->CreateContext(err) || !impl->CreateProgram(err) || !impl->CreateFramebuffer(err)) {
    return nullptr;
  }
  impl->box = impl->Upload(detail::MakeBox());
  impl->cylinder = impl->Upload(detail::MakeCylinder(32, -0.5, 0.5));
  impl->shaft = impl->Upload(detail::MakeCylinder(12, 0.0, 1.0));
  impl->cone = impl->Upload(detail::MakeCone(16));
  impl->sphere = impl->Upload(detail::MakeSphere(12, 24));
  impl->trace_mesh = impl->meshes[static_cast<size_t>(impl->Upload({}, GL_STREAM_DRAW))];
  impl->meshes.pop_back();  // the trace buffer is owned separately
  if (!impl->LoadRobot(err)) return nullptr;
  impl->jpeg = detail::JpegEncoder::Create(err);
  if (!impl->jpeg) return nullptr;
  if (impl->gl.GetError() != GL_NO_ERROR) {
    *err = "OpenGL error while setting up the renderer";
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
  frame.jpeg = impl_->jpeg->EncodeBottomUp(impl_->rgb.data(), frame.width, frame.height,
                                           impl_->options.jpeg_quality);
  return frame;
}

void Renderer::ReadRgb(std::vector<unsigned char>& rgb) {
  impl_->ReadBottomUp();
  const size_t row = static_cast<size_t>(impl_->options.width) * 3;
  const size_t h = static_cast<size_t>(impl_->options.height);
  rgb.resize(row * h);
  for (size_t y = 0; y < h; ++y) {
    std::memcpy(rgb.data() + y * row, impl_->rgb.data() + (h - 1 - y) * row, row);
  }
}

PickResult Renderer::Pick(int x, int y) const {
  PickResult result;
  const Impl& impl = *impl_;
  if (!impl.drawn || x < 0 || y < 0 || x >= impl.options.width || y >= impl.options.height) {
    return result;
  }
  impl.MakeCurrent();
  const GlApi& gl = impl.gl;
  const int gl_y = impl.options.height - 1 - y;
  GLuint id = kIdBackground;
  GLfloat depth = 1.0f;
  gl.BindFramebuffer(GL_FRAMEBUFFER, impl.fbo);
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
int Renderer::width() const { return impl_->options.width; }
int Renderer::height() const { return impl_->options.height; }
const std::string& Renderer::gl_description() const { return impl_->context->description(); }
int Renderer::last_triangle_count() const { return impl_->triangles; }

}  // namespace hrisim::render
