#include "robot_visuals.h"

namespace hrisim::render::detail {

bool RobotVisuals(const control::RobotDescription& robot, std::vector<RobotVisual>& out,
                  std::string* error) {
  out.clear();
  for (int link = 0; link < static_cast<int>(robot.links().size()); ++link) {
    const control::LinkDescription& description = robot.links()[link];
    if (description.visuals.empty()) continue;
    // The moving link (or the root) that carries this one through fixed joints.
    Eigen::Isometry3d to_carrier = Eigen::Isometry3d::Identity();
    const int carrier = robot.Carrier(link, &to_carrier);
    const int index = robot.MovingJointsAbove(carrier) - 1;  // -1: the root
    if (index >= control::kDof) continue;
    for (const control::VisualDescription& visual : description.visuals) {
      RobotVisual part;
      part.link = index;
      part.fixed_child = carrier != link;
      part.link_to_visual = to_carrier * visual.geometry.origin;
      if (visual.rgba) part.colour = visual.rgba->head<3>().cast<float>();
      part.shape = visual.geometry.shape;
      part.mesh_file = visual.geometry.mesh_file;
      part.size = visual.geometry.size;
      out.push_back(part);
    }
  }
  if (out.empty()) {
    *error = "the robot " + robot.name() + " has no visuals";
    return false;
  }
  return true;
}

}  // namespace hrisim::render::detail
