// The renderer's GLSL programs: the lit scene, the shadow map's depth pass, the planar shadows,
// and the pick pass's object IDs, compiled and linked, with their uniform locations.
#include <string>

#include "renderer_impl.h"

namespace hrisim::render {
namespace {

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

// Planar shadows: a caster's vertices flattened onto the table top along the light (u_model holds
// the flattening times the caster's model), drawn black with alpha where they fall on the top.
const char* kPlaneVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_model;
uniform mat4 u_view_proj;
out vec2 v_xy;
void main() {
  vec4 world = u_model * vec4(a_position, 1.0);
  v_xy = world.xy;
  gl_Position = u_view_proj * world;
}
)";

const char* kPlaneFragmentShader = R"(#version 330 core
in vec2 v_xy;
uniform vec4 u_bounds;  // the table top: x min, y min, x max, y max (m)
uniform float u_alpha;  // the share of the table top's light that comes from the sun
layout(location = 0) out vec4 o_colour;
void main() {
  if (any(lessThan(v_xy, u_bounds.xy)) || any(greaterThan(v_xy, u_bounds.zw))) discard;
  o_colour = vec4(0.0, 0.0, 0.0, u_alpha);
}
)";

}  // namespace

GLuint Renderer::Impl::Compile(GLenum type, const char* source, std::string* error) {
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

GLuint Renderer::Impl::Link(const char* vertex, const char* fragment, std::string* error) {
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

bool Renderer::Impl::CreatePrograms(std::string* error) {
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
  plane_program = Link(kPlaneVertexShader, kPlaneFragmentShader, error);
  if (plane_program == 0) return false;
  u_plane_model = gl.GetUniformLocation(plane_program, "u_model");
  u_plane_view_proj = gl.GetUniformLocation(plane_program, "u_view_proj");
  u_plane_bounds = gl.GetUniformLocation(plane_program, "u_bounds");
  u_plane_alpha = gl.GetUniformLocation(plane_program, "u_alpha");
  return true;
}

}  // namespace hrisim::render
