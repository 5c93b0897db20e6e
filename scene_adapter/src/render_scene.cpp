#include "hrisim/scene_adapter/render_scene.h"

#include <utility>

#include "hrisim/physics/scene.h"

namespace hrisim::scene_adapter {
namespace {

render::SceneItem ItemOf(const physics::ObstacleDesc& o) {
  render::SceneItem item;
  item.position = o.position;
  switch (o.shape) {
    case physics::ObstacleShape::kBox:
      item.shape = render::ItemShape::kBox;
      item.size = o.size;
      break;
    case physics::ObstacleShape::kCylinder:
      item.shape = render::ItemShape::kCylinder;
      item.size = Eigen::Vector3d(o.radius, o.radius, o.length);
      break;
    case physics::ObstacleShape::kSphere:
      item.shape = render::ItemShape::kSphere;
      item.size = Eigen::Vector3d::Constant(o.radius);
      break;
    case physics::ObstacleShape::kMesh:
      item.shape = render::ItemShape::kMesh;
      item.mesh_file = o.mesh_file;
      item.size = Eigen::Vector3d::Constant(o.scale);
      break;
  }
  return item;
}

}  // namespace

std::shared_ptr<const render::StaticScene> MakeStaticScene(const hri::Scene& scene) {
  auto statics = std::make_shared<render::StaticScene>();
  if (scene.table) {
    render::SceneItem table;
    table.shape = render::ItemShape::kBox;
    table.size = physics::TableSize();
    table.position = physics::TableCentre();
    statics->table = table;
  }
  for (const physics::ObstacleDesc& o : scene.obstacles) statics->obstacles.push_back(ItemOf(o));
  return statics;
}

render::Scene SceneBuilder::Build(const hri::Snapshot& snapshot) {
  if (!any_ || snapshot.scene != scenario_) {
    scenario_ = snapshot.scene;
    statics_ = MakeStaticScene(scenario_ ? scenario_->scene : hri::Scene{});
    any_ = true;
  }
  render::Scene scene;
  scene.sequence = snapshot.sequence;
  scene.time = snapshot.sim_time;
  scene.link_poses = snapshot.link_poses;
  scene.tool_pose = snapshot.tool_pose;
  scene.statics = statics_;
  for (const hri::PushView& push : snapshot.pushes) {
    scene.arrows.push_back({push.point_world, push.force_world});
  }
  const bool desired = !snapshot.desired_position.isZero(0.0) &&
                       snapshot.desired_position.allFinite() &&
                       snapshot.desired_orientation.coeffs().allFinite() &&
                       snapshot.desired_orientation.norm() > 1e-9;
  if (desired) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translate(snapshot.desired_position);
    pose.rotate(snapshot.desired_orientation.normalized());
    scene.ghost = pose;
  }
  if (snapshot.teleop.live) {
    scene.gizmo = snapshot.teleop.target.value_or(snapshot.desired_position);
  }
  if (path_length_ > 0) {
    if (snapshot.sim_time < last_time_ - 1e-9) path_.clear();  // a new session
    last_time_ = snapshot.sim_time;
    const Eigen::Vector3d p = snapshot.tool_pose.translation();
    if (p.allFinite()) {
      const Eigen::Vector3f pf = p.cast<float>();
      if (path_.empty() || !((path_.back() - pf).norm() < 5e-4f)) path_.push_back(pf);
      while (static_cast<int>(path_.size()) > path_length_) path_.pop_front();
    }
    scene.path.reserve(path_.size());
    for (const Eigen::Vector3f& q : path_) scene.path.push_back(q.cast<double>());
  }
  return scene;
}

render::SceneSource LiveSceneSource(const hri::LiveSession& session) {
  struct State {
    SceneBuilder builder;
    std::shared_ptr<const hri::Snapshot> snapshot;  // the one `scene` is of
    std::shared_ptr<const render::Scene> scene;
  };
  auto state = std::make_shared<State>();
  return [&session, state]() -> std::shared_ptr<const render::Scene> {
    std::shared_ptr<const hri::Snapshot> snapshot = session.Latest();
    if (!snapshot) return nullptr;
    if (snapshot != state->snapshot) {
      state->scene = std::make_shared<const render::Scene>(state->builder.Build(*snapshot));
      state->snapshot = std::move(snapshot);
    }
    return state->scene;
  };
}

}  // namespace hrisim::scene_adapter
