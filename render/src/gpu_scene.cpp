// The renderer's meshes on the GPU: uploads, the robot's parts from its URDF visuals and the
// scene's items (table, obstacles) from the scenario.
#include <algorithm>
#include <map>
#include <string>

#include "hrisim/hri/scenarios/scenario.h"
#include "renderer_impl.h"
#include "robot_visuals.h"

namespace hrisim::render {
namespace {

using detail::kIdTable;
using detail::Vertex;

const Eigen::Vector3f kTableColour(0.70f, 0.58f, 0.44f);
const Eigen::Vector3f kObstacleColour(0.25f, 0.62f, 0.55f);

}  // namespace

void Renderer::Impl::Delete(GpuMesh& m) {
  if (m.vbo != 0) gl.DeleteBuffers(1, &m.vbo);
  if (m.vao != 0) gl.DeleteVertexArrays(1, &m.vao);
  m = GpuMesh{};
}

int Renderer::Impl::Upload(const std::vector<Vertex>& vertices, GLenum usage) {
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

bool Renderer::Impl::LoadRobot(std::string* error) {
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

void Renderer::Impl::BuildScene() {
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

}  // namespace hrisim::render
