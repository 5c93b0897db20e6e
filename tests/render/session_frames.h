// Scenes of a scenario run by a hri::Session (as fast as it computes), for video tests: snapshots
// made as LiveSession makes them (hri::MakeSnapshot), turned into scenes as `hrisim run --video`
// turns them (scene_adapter::SceneBuilder). Header only.
#pragma once

#include <memory>
#include <string>

#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/session.h"
#include "hrisim/hri/simulation/snapshot.h"
#include "hrisim/render/scene.h"
#include "hrisim/scene_adapter/render_scene.h"

namespace hrisim::render::testing {

class SessionFrames {
 public:
  /// Builds a session of the scenario file (throws hri::ScenarioError).
  explicit SessionFrames(const std::string& scenario_path)
      : scenario_(std::make_shared<hri::Scenario>(hri::LoadScenarioFile(scenario_path))),
        session_(std::make_unique<hri::Session>(*scenario_)) {}

  /// Ticks until `seconds` (s) of sim time have passed since the last call (none for the first
  /// call) and returns the scene of the last tick.
  render::Scene Next(double seconds) {
    if (sequence_ > 0) {
      const double until = session_->time() + seconds - 1e-9;
      while (session_->time() < until) session_->Tick();
    }
    hri::Snapshot s = *hri::MakeSnapshot(*session_, scenario_);
    s.sequence = ++sequence_;
    return scenes_.Build(s);
  }

  const hri::Scenario& scenario() const { return *scenario_; }

 private:
  std::shared_ptr<const hri::Scenario> scenario_;
  std::unique_ptr<hri::Session> session_;
  scene_adapter::SceneBuilder scenes_;
  std::uint64_t sequence_ = 0;
};

}  // namespace hrisim::render::testing
