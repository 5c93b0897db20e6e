// Snapshots of a scenario run by a hri::Session (as fast as it computes), for video tests: the
// fields the renderer draws, filled as LiveSession publishes them. Header only.
#pragma once

#include <memory>
#include <string>

#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/session.h"
#include "hrisim/hri/simulation/snapshot.h"

namespace hrisim::render::testing {

class SessionFrames {
 public:
  /// Builds a session of the scenario file (throws hri::ScenarioError).
  explicit SessionFrames(const std::string& scenario_path)
      : scenario_(std::make_shared<hri::Scenario>(hri::LoadScenarioFile(scenario_path))),
        session_(std::make_unique<hri::Session>(*scenario_)) {}

  /// Ticks until `seconds` (s) of sim time have passed since the last call (none for the first
  /// call) and returns the snapshot of the last tick.
  hri::Snapshot Next(double seconds) {
    if (sequence_ > 0) {
      const double until = session_->time() + seconds - 1e-9;
      while (session_->time() < until) session_->Tick();
    }
    hri::Snapshot s;
    const hri::TickRecord& r = session_->last();
    s.sequence = ++sequence_;
    s.scenario = scenario_->name;
    s.sim_time = session_->ticks() == 0 ? 0.0 : r.t;
    s.duration = scenario_->duration;
    s.q = session_->ticks() == 0 ? scenario_->robot.initial_q : r.q;
    control::ModelData data;
    control::ForwardKinematics(session_->model(), data, s.q);
    s.link_poses = data.link_pose_world;
    s.tool_pose = data.tip_pose_world;
    s.desired_position = r.desired_position;
    s.desired_orientation = Eigen::Quaterniond(r.desired_quaternion[0], r.desired_quaternion[1],
                                               r.desired_quaternion[2], r.desired_quaternion[3]);
    for (const hri::ActiveWrench& w : session_->active_wrenches()) {
      s.pushes.push_back(hri::PushView{
          w.link_index, data.link_pose_world[static_cast<size_t>(w.link_index)] * w.point,
          w.force});
    }
    s.scene = scenario_;
    return s;
  }

  const hri::Scenario& scenario() const { return *scenario_; }

 private:
  std::shared_ptr<const hri::Scenario> scenario_;
  std::unique_ptr<hri::Session> session_;
  std::uint64_t sequence_ = 0;
};

}  // namespace hrisim::render::testing
