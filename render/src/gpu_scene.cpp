// The renderer's meshes on the GPU: uploads, the robot's parts from its description's visuals and
// the static scene's items (table, obstacles).
#include <algorithm>
#include <map>
#include <string>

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
  if (!options.robot) {
    *error = "no robot description to draw";
    return false;
  }
  std::vector<detail::RobotVisual> visuals;
  if (!detail::RobotVisuals(*options.robot, visuals, error)) return false;
  std::map<std::string, int> file_meshes;
  for (const detail::RobotVisual& visual : visuals) {
    Part part;
    part.link = visual.link;
    part.link_to_visual = visual.link_to_visual;
    part.colour = visual.colour;
    part.scale = visual.size;
    part.tool = visual.link == control::kDof - 1 && visual.fixed_child;
    switch (visual.shape) {
      case control::GeometryShape::kMesh: {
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
      case control::GeometryShape::kBox:
        part.mesh = box;
        break;
      case control::GeometryShape::kCylinder:
        part.mesh = cylinder;
        break;
      case control::GeometryShape::kSphere:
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
  auto affine = [](const Eigen::Vector3d& position, const Eigen::Vector3d& scale) {
    Eigen::Affine3d a = Eigen::Affine3d::Identity();
    a.translate(position);
    a.scale(scale);
    return a.matrix();
  };
  const std::optional<SceneItem> table = statics ? statics->table : std::nullopt;
  scene_table = table.has_value();
  if (table) {
    items.push_back({box, affine(table->position, table->size), kTableColour, kIdTable});
    const Eigen::Vector2d half = 0.5 * table->size.head<2>();
    table_top =
        Eigen::AlignedBox2d(table->position.head<2>() - half, table->position.head<2>() + half);
    table_top_z = table->position.z() + 0.5 * table->size.z();
  }
  unsigned id = kIdTable + 1;
  static const std::vector<SceneItem> kNone;
  for (const SceneItem& o : statics ? statics->obstacles : kNone) {
    Item item{box, Eigen::Matrix4d::Identity(), kObstacleColour, id++};
    switch (o.shape) {
      case ItemShape::kBox:
        item.model = affine(o.position, o.size);
        break;
      case ItemShape::kCylinder:
        item.mesh = cylinder;
        item.model = affine(o.position, o.size);
        break;
      case ItemShape::kSphere:
        item.mesh = sphere;
        item.model = affine(o.position, o.size);
        break;
      case ItemShape::kMesh: {
        const std::string key = o.mesh_file + "|" + std::to_string(o.size.x()) + "," +
                                std::to_string(o.size.y()) + "," + std::to_string(o.size.z());
        auto it = mesh_cache.find(key);
        if (it == mesh_cache.end()) {
          std::vector<Vertex> vertices;
          std::string error;
          if (detail::LoadMeshFile(o.mesh_file, o.size, vertices, &error)) {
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
