#include "robot_visuals.h"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <filesystem>

#include "hrisim/control/robot_model.h"
#include "hrisim/control/urdf_pose.h"
#include "mesh_geometry.h"

namespace hrisim::render::detail {

bool LoadRobotVisuals(const std::string& path, std::vector<RobotVisual>& out, std::string* error) {
  using control::ToIsometry;
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model) {
    *error = "cannot parse URDF " + path;
    return false;
  }
  const std::filesystem::path urdf_dir = std::filesystem::path(path).parent_path();
  out.clear();
  for (const auto& [name, link] : model->links_) {
    std::vector<urdf::VisualSharedPtr> visuals = link->visual_array;
    if (visuals.empty() && link->visual) visuals.push_back(link->visual);
    if (visuals.empty()) continue;
    // Walk up through fixed joints to the moving link (or the root) that carries this one.
    Eigen::Isometry3d to_carrier = Eigen::Isometry3d::Identity();
    urdf::LinkConstSharedPtr carrier = link;
    while (carrier->parent_joint && carrier->parent_joint->type == urdf::Joint::FIXED) {
      to_carrier = ToIsometry(carrier->parent_joint->parent_to_joint_origin_transform) * to_carrier;
      carrier = model->getLink(carrier->parent_joint->parent_link_name);
    }
    int index = -1;  // moving joints between the root and the carrier, minus one
    for (urdf::LinkConstSharedPtr l = carrier; l->parent_joint;
         l = model->getLink(l->parent_joint->parent_link_name)) {
      if (l->parent_joint->type != urdf::Joint::FIXED) ++index;
    }
    if (index >= control::kDof) continue;
    for (const urdf::VisualSharedPtr& visual : visuals) {
      if (!visual || !visual->geometry) continue;
      RobotVisual part;
      part.link = index;
      part.fixed_child = carrier != link;
      part.link_to_visual = to_carrier * ToIsometry(visual->origin);
      urdf::MaterialSharedPtr material = visual->material;
      if (!material && !visual->material_name.empty()) {
        material = model->getMaterial(visual->material_name);
      }
      if (material) {
        part.colour = Eigen::Vector3f(material->color.r, material->color.g, material->color.b);
      }
      switch (visual->geometry->type) {
        case urdf::Geometry::MESH: {
          const auto& mesh = static_cast<const urdf::Mesh&>(*visual->geometry);
          part.shape = VisualShape::kMesh;
          part.mesh_file = ResolveMeshPath(mesh.filename, urdf_dir);
          part.size = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
          break;
        }
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*visual->geometry);
          part.shape = VisualShape::kBox;
          part.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& c = static_cast<const urdf::Cylinder&>(*visual->geometry);
          part.shape = VisualShape::kCylinder;
          part.size = Eigen::Vector3d(c.radius, c.radius, c.length);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& s = static_cast<const urdf::Sphere&>(*visual->geometry);
          part.shape = VisualShape::kSphere;
          part.size = Eigen::Vector3d::Constant(s.radius);
          break;
        }
      }
      out.push_back(part);
    }
  }
  if (out.empty()) {
    *error = "URDF " + path + " has no visuals";
    return false;
  }
  return true;
}

}  // namespace hrisim::render::detail
