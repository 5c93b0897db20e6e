// hri's snapshots and scenarios as the renderer's scenes (render/scene.h): the table and the
// obstacles of a scenario, and per snapshot the link and tool poses, the pushes as arrows, the
// desired tool pose as the ghost, the gizmo under live teleoperation and the tool's path.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <memory>

#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/hri/simulation/snapshot.h"
#include "hrisim/render/render_service.h"
#include "hrisim/render/scene.h"

namespace hrisim::scene_adapter {

/// A scenario's table (physics/scene.h's box) and obstacles as the renderer's static scene.
std::shared_ptr<const render::StaticScene> MakeStaticScene(const hri::Scene& scene);

/// Turns one stream of snapshots (a live session's, a run's) into scenes. It keeps the static
/// scene of the snapshots' scenario (made again when the scenario changes; a snapshot without one
/// has hri::Scene's default, the table alone) and the tool's path: the tool positions of the
/// snapshots built so far, 0.5 mm apart at least, the newest `path_length`, forgotten when the sim
/// time goes back (a new session).
class SceneBuilder {
 public:
  /// `path_length`: positions kept (0: no path).
  explicit SceneBuilder(int path_length = 600) : path_length_(path_length) {}

  /// The scene of `snapshot`, its tool position added to the path. The ghost is the desired
  /// pose unless desired_position is exactly zero (or either is not finite); the gizmo stands at
  /// the teleoperation target (else the desired position) while an operator has control.
  render::Scene Build(const hri::Snapshot& snapshot);
  /// Forgets the path.
  void ClearPath() { path_.clear(); }

 private:
  int path_length_;
  std::deque<Eigen::Vector3f> path_;
  double last_time_ = -1.0;
  bool any_ = false;
  std::shared_ptr<const hri::Scenario> scenario_;  // the statics_ are of this one
  std::shared_ptr<const render::StaticScene> statics_;
};

/// The render service's source over `session` (which must outlive it): the newest snapshot as a
/// scene, built once per snapshot on the render thread by a SceneBuilder of its own.
render::SceneSource LiveSceneSource(const hri::LiveSession& session);

}  // namespace hrisim::scene_adapter
