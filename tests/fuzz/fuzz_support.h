// Shared pieces of the viewer fuzzers: a small live session (ideal plant, never started, so each
// input sees the same state) and a deterministic frame source.
#pragma once

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/net/viewer_server.h"

namespace hrisim::fuzz {

/// A scenario that builds fast: the ideal plant holding its start, K_gamma given.
inline hri::Scenario TinyScenario() {
  return hri::ParseScenario(R"(name: fuzz
duration: 1.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
task:
  axes: [x, y, rx, ry, rz]
controller:
  Kgamma: 1.0e7
)");
}

/// One fixed frame; a pick inside the picture hits link_4 5 cm from its origin.
class StubFrames : public net::FrameSource {
 public:
  StubFrames() {
    auto frame = std::make_shared<net::EncodedFrame>();
    frame->jpeg = {0xff, 0xd8, 0xff, 0xe0, 0x00, 0x02, 0xff, 0xd9};
    frame->sim_time = 0.0;
    frame->capture_time = 1.0e9;
    frame->sequence = 1;
    frame_ = frame;
  }
  std::shared_ptr<const net::EncodedFrame> Latest() const override { return frame_; }
  std::optional<net::PickedPoint> Pick(double u, double v) const override {
    if (!(u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0)) return std::nullopt;
    net::PickedPoint p;
    p.link = "link_4";
    p.point_link = Eigen::Vector3d(0.0, 0.0, 0.05);
    p.point_world = Eigen::Vector3d(0.3, 0.0, 0.6);
    return p;
  }

 private:
  std::shared_ptr<const net::EncodedFrame> frame_;
};

}  // namespace hrisim::fuzz
