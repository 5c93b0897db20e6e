// A released drag jolts the tool no more than grabbing did, on every link: a drag of link 4 (the
// elbow), link 6 and link 7 (the wrist) on case 1's Bullet plant through the viewer's WebSocket,
// the pointer moved and the release sent at fixed sim times. Also the fade's duration rule.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "fake_frame_source.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/viewer_server.h"
#include "test_client.h"

namespace hrisim::net {
namespace {

using nlohmann::json;
using testing::FakeFrameSource;
using testing::WsClient;

hri::Scenario LoadScenario(const std::string& name) {
  return hri::LoadScenarioFile(hri::ResolveAssetPath("scenarios/" + name + ".yaml"));
}

// Sends a command and returns its answer (the next "result" or "error"; null on timeout).
json WsCommand(WsClient& ws, const std::string& text) {
  EXPECT_TRUE(ws.SendText(text));
  for (int i = 0; i < 2000; ++i) {
    auto m = ws.Read();
    if (!m) return json();
    if (m->opcode != 1) continue;
    json j = json::parse(m->payload);
    if (j["type"] == "result" || j["type"] == "error") return j;
  }
  return json();
}

// Waits until the session's sim time reaches t (s); false when it does not within 30 s of wall
// time (a sim that stopped).
bool WaitForSimTime(const hri::LiveSession& session, double t) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < end) {
    const auto s = session.Latest();
    if (s && s->sim_time >= t) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

struct DragJolt {
  double grab_position = 0.0, grab_orientation = 0.0;        // m, rad: the second after the grab
  double held_position = 0.0;                                // m: the last 0.5 s of the hold
  double release_position = 0.0, release_orientation = 0.0;  // m, rad: 4 s after the release
  double release_peak_after = 0.0;  // s from the release to its largest position error
  double force = 0.0;               // N at the release
  double pushes_after = -1.0;       // active pushes 3.5 s after the release
};

std::string Describe(const DragJolt& j) {
  char text[256];
  std::snprintf(
      text, sizeof(text),
      "force %.1f N; grab %.2f mm %.2f deg; held %.2f mm; release %.2f mm %.2f deg (%.2f s "
      "after it)",
      j.force, 1e3 * j.grab_position, j.grab_orientation * 180 / std::numbers::pi,
      1e3 * j.held_position, 1e3 * j.release_position,
      j.release_orientation * 180 / std::numbers::pi, j.release_peak_after);
  return text;
}

// Drags `link` (its origin) on case 1's Bullet plant holding A (scripted pushes, obstacles and the
// line removed):
// from t = 1.5 s the pointer moves to (u, v) = (0.5 - du, 0.5 - du) in five steps 0.1 s apart (the
// grab), stays there until t = 3.5 s (the page renews the drag every 0.1 s), and lets go.
DragJolt DragAndRelease(const std::string& link, double du, double release_rate,
                        double release_max) {
  hri::Scenario scenario = LoadScenario("case1");
  scenario.pushes.clear();
  scenario.scene.obstacles.clear();      // the tool runs into them without the pushes
  scenario.trajectory.position.reset();  // the tool holds A: every error is the drag's
  scenario.duration = 10.0;
  hri::LiveSession session(scenario);
  struct Sample {
    double t, position, orientation;
  };
  std::vector<Sample> samples;
  samples.reserve(10000);
  session.AddTickObserver([&samples](const hri::Session& s) {
    const hri::TickRecord& r = s.last();
    // The constrained position rows of case 1 are x and y.
    if (samples.size() < samples.capacity()) {
      samples.push_back({r.t, r.position_error.head<2>().norm(), r.orientation_error});
    }
  });
  FakeFrameSource frames(&session);
  PickedPoint pick;
  pick.link = link;
  pick.point_link = Eigen::Vector3d::Zero();
  frames.SetPickAnswer(pick);
  ViewerOptions options;
  options.port = 0;
  options.web_root = HRISIM_WEB_ROOT;
  options.drag_release_rate = release_rate;
  options.drag_release_max = release_max;
  ViewerServer server(session, &frames, options);
  session.Start(true);
  server.Start();
  DragJolt jolt;
  WsClient ws(server.port());
  EXPECT_TRUE(ws.ok());
  constexpr double kGrab = 1.5, kRelease = 3.5;
  EXPECT_TRUE(WaitForSimTime(session, kGrab));
  EXPECT_EQ(
      WsCommand(ws, R"({"cmd":"drag","phase":"start","u":0.5,"v":0.5,"aspect":1.333})")["type"],
      "result");
  json last;
  for (int k = 1; k <= 20; ++k) {  // the grab, then the same pointer renewed as the page does
    const double f = std::min(1.0, k / 5.0);
    EXPECT_TRUE(WaitForSimTime(session, kGrab + 0.1 * k));
    const std::string u = std::to_string(0.5 - f * du);
    last = WsCommand(ws, R"({"cmd":"drag","phase":"move","u":)" + u + R"(,"v":)" + u + "}");
    EXPECT_EQ(last["type"], "result") << last.dump();
  }
  EXPECT_TRUE(WaitForSimTime(session, kRelease));
  EXPECT_EQ(WsCommand(ws, R"({"cmd":"drag","phase":"end"})")["type"], "result");
  EXPECT_TRUE(WaitForSimTime(session, kRelease + 3.5));
  jolt.pushes_after = static_cast<double>(session.Latest()->pushes.size());
  EXPECT_TRUE(WaitForSimTime(session, kRelease + 4.0));
  server.Stop();
  session.Stop();
  if (last.contains("force")) {
    jolt.force = std::hypot(last["force"][0].get<double>(), last["force"][1].get<double>(),
                            last["force"][2].get<double>());
  }
  for (const Sample& x : samples) {
    if (x.t >= kGrab && x.t < kGrab + 1.0) {
      jolt.grab_position = std::max(jolt.grab_position, x.position);
      jolt.grab_orientation = std::max(jolt.grab_orientation, x.orientation);
    } else if (x.t >= kRelease - 0.5 && x.t < kRelease) {
      jolt.held_position = std::max(jolt.held_position, x.position);
    } else if (x.t >= kRelease && x.t < kRelease + 4.0) {
      if (x.position > jolt.release_position) jolt.release_peak_after = x.t - kRelease;
      jolt.release_position = std::max(jolt.release_position, x.position);
      jolt.release_orientation = std::max(jolt.release_orientation, x.orientation);
    }
  }
  return jolt;
}

TEST(DragRelease, TheFadeMirrorsTheBuildUpAndKeepsToTheRateLimit) {
  ViewerOptions o;
  o.drag_release = 0.4;
  o.drag_release_rate = 100.0;
  o.drag_release_max = 3.0;
  const double pi = std::numbers::pi;
  // 100 N built in 0.1 s: the rate limit, a raised cosine of pi * 100 / (2 * 100) s.
  EXPECT_NEAR(DragReleaseDuration(o, 100.0, 1000.0), pi / 2, 1e-12);
  // 40 N built in 0.5 s: three times as long.
  EXPECT_NEAR(DragReleaseDuration(o, 40.0, 80.0), 1.5, 1e-12);
  // Small forces get the shortest fade, huge ones (or a drag that never pulled) the longest.
  EXPECT_DOUBLE_EQ(DragReleaseDuration(o, 5.0, 1000.0), 0.4);
  EXPECT_DOUBLE_EQ(DragReleaseDuration(o, 1e6, 1000.0), 3.0);
  EXPECT_DOUBLE_EQ(DragReleaseDuration(o, 100.0, 0.0), 3.0);
  o.drag_release = 0.0;  // let go at once
  EXPECT_DOUBLE_EQ(DragReleaseDuration(o, 100.0, 1000.0), 0.0);
}

// The observer follows a changing force with a lag (time constant 1 / K_I = 0.1 s), and the
// controller's task error is driven by that lag: a force that falls faster than it rose jolts the
// tool more on release than on the grab. Let go three times as slowly as it was built, the release
// must not jolt more than the grab on any link.

TEST(DragRelease, LettingGoJoltsNoMoreThanGrabbing) {
  struct Case {
    const char* link;
    double du;  // pointer offset, a fraction of the picture
  };
  const ViewerOptions defaults;
  for (const Case& c : {Case{"link_4", 0.1}, Case{"link_6", 0.1}, Case{"link_7", 0.15}}) {
    const DragJolt j =
        DragAndRelease(c.link, c.du, defaults.drag_release_rate, defaults.drag_release_max);
    const std::string what = std::string(c.link) + ": " + Describe(j);
    std::cout << what << "\n";
    ::testing::Test::RecordProperty(c.link, what);
    EXPECT_GT(j.force, 20.0) << what;  // a real pull, not a touch
    EXPECT_GT(j.grab_position, j.held_position) << what;
    EXPECT_LT(j.release_position, j.grab_position) << what;
    EXPECT_LT(j.release_orientation, j.grab_orientation) << what;
    EXPECT_EQ(j.pushes_after, 0.0) << what << ": the fade outlived its longest duration";
  }
}

}  // namespace
}  // namespace hrisim::net
