// libFuzzer: the scenario parser on arbitrary YAML text. A ScenarioError (the documented failure)
// must name a key path; anything else (another exception, a crash, a leak, undefined behaviour)
// is a bug. An accepted scenario must satisfy the contract's ranges.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hrisim/hri/scenarios/scenario.h"

namespace {

void Require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_scenario: accepted scenario violates: %s\n", what);
    std::abort();
  }
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void CheckScenario(const hrisim::hri::Scenario& s) {
  using namespace hrisim::hri;
  Require(!s.name.empty() && s.name.size() <= 64, "name length");
  Require(s.duration > 0.0 && s.duration <= 3600.0, "duration in (0, 3600]");
  Require(s.control_period >= 0.0005 && s.control_period <= 0.1, "control_period");
  Require(s.physics_substeps >= 1 && s.physics_substeps <= 100, "physics_substeps");
  Require(s.robot.initial_q.allFinite(), "initial_q finite");
  Require(s.robot.friction_scale >= 0.0 && s.robot.friction_scale <= 1.0, "friction_scale");
  Require(std::abs(s.robot.model_mass_error) < 0.5, "model_mass_error");
  Require(s.task.rows() >= 1 && s.task.rows() <= 6, "task rows");
  const hrisim::control::ControllerGains& gains = s.controller.gains;
  Require(gains.kp.allFinite() && (gains.kp.array() > 0.0).all(), "Kp > 0");
  Require(gains.dv.size() == 0 || gains.dv.size() == s.task.rows(), "Dv");
  Require(gains.dv.allFinite() && (gains.dv.array() > 0.0).all(), "Dv > 0");
  if (s.trajectory.position) {
    const PositionMotion& m = *s.trajectory.position;
    Require((m.to.has_value()) != (m.delta.has_value()), "to or delta");
    Require(!m.to || Finite(*m.to), "to finite");
    Require(!m.delta || Finite(*m.delta), "delta finite");
    Require(m.start >= 0.0 && m.start <= s.duration, "position start");
    Require(std::isfinite(m.acceleration) && m.acceleration > 0.0, "acceleration");
  }
  if (s.trajectory.orientation) {
    Require(std::abs(s.trajectory.orientation->to.norm() - 1.0) < 1e-9, "unit quaternion");
  }
  for (const hrisim::physics::ObstacleDesc& o : s.scene.obstacles) {
    Require(!o.name.empty() && Finite(o.position), "obstacle name, position");
    Require(std::isfinite(o.radius) && o.radius >= 0.0 && std::isfinite(o.length), "radius");
    Require(o.shape != hrisim::physics::ObstacleShape::kBox || (o.size.array() > 0.0).all(),
            "box size");
  }
  for (const ScriptedPush& p : s.pushes) {
    Require(p.start >= 0.0 && p.start <= s.duration, "push start");
    Require(p.duration > 0.0 && p.duration <= 5.0, "push duration (0, 5]");
    Require(Finite(p.point) && p.point.norm() <= 0.3, "push point <= 0.3 m");
    Require(Finite(p.force) && p.force.norm() <= 150.0, "push force <= 150 N");
    Require(Finite(p.torque) && p.torque.norm() <= 20.0, "push torque <= 20 N m");
    Require(!p.link.empty(), "push link");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    CheckScenario(hrisim::hri::ParseScenario(text));
  } catch (const hrisim::hri::ScenarioError& e) {
    // The message starts with the key path: "pushes[2].force: expected 3 numbers".
    const std::string message = e.what();
    const std::size_t colon = message.find(": ");
    if (colon == std::string::npos || colon == 0) {
      std::fprintf(stderr, "fuzz_scenario: error without a key path: %s\n", message.c_str());
      std::abort();
    }
  }
  return 0;
}
