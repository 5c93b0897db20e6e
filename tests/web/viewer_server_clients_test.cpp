// The viewer server's streams and clients: the frame rate each stream gets, WebSocket commands,
// drags that pull the grabbed link and the gizmo, a late visitor's history, the picture size,
// the camera, pushes while paused, twenty clients, a stalled one, and a released drag.
#include "viewer_server_fixture.h"

namespace hrisim::net {
namespace {

using namespace viewer_test;  // NOLINT: the fixture and its helpers
// Reads the next part of an MJPEG stream whose head has been read: its X-Frame-Sequence, or
// nullopt on error or timeout.
std::optional<std::uint64_t> NextMjpegFrame(testing::Socket& s) {
  std::string part, jpeg;
  if (!s.ReadUntil("\r\n\r\n", part)) return std::nullopt;
  const auto h = testing::ParseHead("HTTP/1.1 200 OK\r\n" + part.substr(part.find("\r\n") + 2));
  if (!h.headers.count("content-length") || !h.headers.count("x-frame-sequence")) {
    return std::nullopt;
  }
  if (!s.ReadExact(std::stoul(h.headers.at("content-length")) + 2, jpeg)) return std::nullopt;
  return std::stoull(h.headers.at("x-frame-sequence"));
}

// A source that makes a new frame every 5 ms (200 a second, whenever the server asks, which it
// does every 10 ms per client) and a WebSocket and an MJPEG client that read as fast as they can:
// each is sent at most frame_rate (30) frames a second. The server sends a client a frame no
// sooner than 0.9 of a frame period after its previous one, so the frames sent within a window of
// W s number at most 1 + W * 30 / 0.9; the bound below, 2 + 40 W, is above that. The window is
// the test's own, from before the connection to after the last frame read: it holds every send
// counted, so a slow machine widens it and loosens the bound, never tightens it. Without the cap
// a client gets a new frame every poll, about 100 a second (and the source's rate at most).
TEST_F(ViewerServerTest, EachStreamGetsAtMostTheFrameRateHoweverFastFramesCome) {
  frames_->SetFrameRate(200.0);
  const ViewerOptions options = Options();
  const int port = StartServer(options);
  const double bound_rate = 40.0;
  ASSERT_LT(options.frame_rate / 0.9, bound_rate);  // the bound holds at the server's cap
  // 60 frames (2 s at the cap), waited for up to 20 s, ten times as long.
  constexpr int kFrames = 60;
  const auto seconds_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  struct Count {
    int frames = 0;
    std::uint64_t first = 0, last = 0;
    double window = 0.0;
  };
  const auto report = [&](const char* what, const Count& c) {
    std::cout << what << ": " << c.frames << " frames in " << c.window << " s ("
              << c.frames / c.window << " a second; the bound lets " << 2.0 + bound_rate * c.window
              << " through); the source made " << c.last - c.first + 1
              << " frames from the first sent to the last\n";
  };

  Count ws_count;
  {
    const auto t0 = std::chrono::steady_clock::now();
    WsClient ws(port);
    ASSERT_TRUE(ws.ok());
    while (ws_count.frames < kFrames && seconds_since(t0) < 20.0) {
      auto m = ws.Read();
      ASSERT_TRUE(m.has_value());
      if (m->opcode != 2) continue;
      ASSERT_GT(m->payload.size(), 32u);
      std::uint64_t sequence = 0;
      std::memcpy(&sequence, m->payload.data() + 24, 8);
      if (ws_count.frames == 0) ws_count.first = sequence;
      ws_count.last = sequence;
      ++ws_count.frames;
    }
    ws_count.window = seconds_since(t0);
  }
  report("WebSocket", ws_count);
  ASSERT_EQ(ws_count.frames, kFrames);
  EXPECT_LE(ws_count.frames, 2.0 + bound_rate * ws_count.window);

  Count mjpeg_count;
  {
    const auto t0 = std::chrono::steady_clock::now();
    testing::Socket s(port);
    std::string head;
    ASSERT_TRUE(s.Send("GET /stream.mjpg HTTP/1.1\r\nHost: x\r\n\r\n"));
    ASSERT_TRUE(s.ReadUntil("\r\n\r\n", head));
    ASSERT_EQ(testing::ParseHead(head).status, 200);
    while (mjpeg_count.frames < kFrames && seconds_since(t0) < 20.0) {
      const std::optional<std::uint64_t> sequence = NextMjpegFrame(s);
      ASSERT_TRUE(sequence.has_value());
      if (mjpeg_count.frames == 0) mjpeg_count.first = *sequence;
      mjpeg_count.last = *sequence;
      ++mjpeg_count.frames;
    }
    mjpeg_count.window = seconds_since(t0);
  }
  report("MJPEG", mjpeg_count);
  ASSERT_EQ(mjpeg_count.frames, kFrames);
  EXPECT_LE(mjpeg_count.frames, 2.0 + bound_rate * mjpeg_count.window);
}

TEST_F(ViewerServerTest, WebSocketCommands) {
  const int port = StartServer(Options());
  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  auto command = [&ws](const std::string& text) { return WsCommand(ws, text); };
  EXPECT_EQ(command("{oops")["type"], "error");
  EXPECT_EQ(command("[1,2]")["type"], "error");
  json r = command(R"({"cmd":"dance"})");
  EXPECT_EQ(r["type"], "error");
  EXPECT_NE(r["message"].get<std::string>().find("dance"), std::string::npos);
  EXPECT_EQ(command(R"({"cmd":"push","link":"nope","force":[0,0,1]})")["type"], "error");

  r = command(R"({"cmd":"push","link":"link_4","point":[0,0,0.1],"force":[0,0,30],"duration":3})");
  ASSERT_EQ(r["type"], "result") << r.dump();
  Sleep(0.2);
  json s = State(port);
  EXPECT_GE(s["push_counters"]["accepted"].get<int>(), 1);
  EXPECT_GE(s["active_pushes"].get<int>(), 1);

  r = command(R"({"cmd":"camera","azimuth":1.0,"elevation":0.5,"distance":2.5})");
  EXPECT_EQ(r["type"], "result");
  EXPECT_DOUBLE_EQ(frames_->camera().azimuth, 1.0);
  EXPECT_DOUBLE_EQ(frames_->camera().distance, 2.5);
  EXPECT_DOUBLE_EQ(State(port)["camera"]["elevation"].get<double>(), 0.5);

  EXPECT_EQ(command(R"({"cmd":"pause"})")["type"], "result");
  Sleep(0.2);
  s = State(port);
  EXPECT_EQ(s["mode"], "paused");
  const double paused_at = s["sim_time"].get<double>();
  Sleep(0.3);
  EXPECT_DOUBLE_EQ(State(port)["sim_time"].get<double>(), paused_at);
  EXPECT_EQ(command(R"({"cmd":"resume"})")["type"], "result");
  Sleep(0.3);
  EXPECT_GT(State(port)["sim_time"].get<double>(), paused_at);

  EXPECT_EQ(command(R"({"cmd":"scenario","name":"nope"})")["type"], "error");
  EXPECT_EQ(command(R"({"cmd":"scenario","name":"ideal_push_kq5"})")["type"], "result");
  EXPECT_TRUE(WaitFor([&] { return State(port)["scenario"] == "ideal_push_kq5"; }));
  Sleep(0.3);
  const double before_reset = State(port)["sim_time"].get<double>();
  EXPECT_EQ(command(R"({"cmd":"reset"})")["type"], "result");
  EXPECT_TRUE(WaitFor([&] { return State(port)["sim_time"].get<double>() < before_reset; }));

  // The HTTP twin of the commands.
  EXPECT_EQ(Post(port, "/api/command", R"({"cmd":"pause"})").status, 200);
  EXPECT_EQ(Post(port, "/api/command", R"({"cmd":"resume"})").status, 200);
  EXPECT_EQ(Post(port, "/api/command", R"({"cmd":"x"})").status, 400);
}

TEST_F(ViewerServerTest, PushesEndWhenTheSocketCloses) {
  const int port = StartServer(Options());
  {
    WsClient ws(port);
    ASSERT_TRUE(ws.ok());
    ASSERT_TRUE(ws.SendText(R"({"cmd":"push","link":"link_3","force":[0,10,0],"duration":4})"));
    ASSERT_TRUE(ws.ReadType("result").has_value());
    Sleep(0.1);
    EXPECT_EQ(State(port)["active_pushes"].get<int>(), 1);
  }
  EXPECT_TRUE(WaitFor([&] { return State(port)["active_pushes"].get<int>() == 0; }, 1.0));
}

// The force of every tick's pushes, written by the sim thread into preallocated slots.
struct ForceTrace {
  static constexpr std::size_t kCapacity = 40000;  // 80 s at 2 ms
  std::vector<double> t = std::vector<double>(kCapacity);
  std::vector<double> force = std::vector<double>(kCapacity);
  std::atomic<std::size_t> count{0};

  void Attach(hri::LiveSession& session) {
    session.AddTickObserver([this](const hri::Session& s) {
      const std::size_t i = count.load(std::memory_order_relaxed);
      if (i >= kCapacity) return;
      t[i] = s.last().t;
      force[i] = s.last().push_force.norm();
      count.store(i + 1, std::memory_order_release);
    });
  }
};

TEST_F(ViewerServerTest, DragPullsTheGrabbedLink) {
  // A session of its own, whose ticks are traced from the start.
  session_->Stop();
  session_ = std::make_unique<hri::LiveSession>(LoadScenario("ideal_tracking"));
  frames_ = std::make_unique<FakeFrameSource>(session_.get());
  ForceTrace trace;
  trace.Attach(*session_);
  session_->Start(true);
  PickedPoint pick;
  pick.link = "link_4";
  pick.point_link = Eigen::Vector3d(0.0, 0.0, 0.1);
  frames_->SetPickAnswer(pick);
  const int port = StartServer(Options());
  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  ASSERT_TRUE(ws.SendText(R"({"cmd":"drag","phase":"start","u":0.5,"v":0.5,"aspect":1.333})"));
  auto started = ws.ReadType("result");
  ASSERT_TRUE(started.has_value());
  EXPECT_EQ(json::parse(*started)["link"], "link_4");
  const json before = State(port);
  // Without pushes the ideal plant keeps q on q_d to 1e-4 rad over the whole scenario, so the drag
  // is measured from there; the state is printed in full should the arm be off its reference.
  EXPECT_LT(before["joint_error_norm"].get<double>(), 0.01) << before.dump();
  json last;
  for (int i = 0; i < 15; ++i) {  // 1.5 s of dragging 0.1 of the picture height to the left
    ASSERT_TRUE(ws.SendText(R"({"cmd":"drag","phase":"move","u":0.4,"v":0.5})"));
    auto moved = ws.ReadType("result");
    ASSERT_TRUE(moved.has_value());
    last = json::parse(*moved);
    Sleep(0.1);
  }
  EXPECT_GT(std::hypot(last["force"][0].get<double>(), last["force"][1].get<double>()), 1.0);
  const json during = State(port);
  EXPECT_GE(during["push_counters"]["accepted"].get<int>(), 15);
  EXPECT_GE(during["push_counters"]["applied"].get<int>(), 10);
  EXPECT_LE(during["active_pushes"].get<int>(), 1);  // renewed, never stacked
  const double e4 = std::abs(during["joint_error"][3].get<double>());
  EXPECT_GT(during["joint_error_norm"].get<double>(),
            before["joint_error_norm"].get<double>() + 0.01)
      << "before: " << before.dump() << "\nduring: " << during.dump();
  EXPECT_LT(during["position_error"].get<double>(), 0.01);
  const double t_end = session_->Latest()->sim_time;  // before the end: the fade starts later
  ASSERT_TRUE(ws.SendText(R"({"cmd":"drag","phase":"end"})"));
  ASSERT_TRUE(ws.ReadType("result").has_value());
  // Released: the force fades from the last one to zero over at least drag_release (0.4 s) and at
  // most drag_release_max (3 s) of sim time, then the push ends. Waited for over ten times the
  // longest fade.
  const ViewerOptions options = Options();
  ASSERT_TRUE(WaitFor([&] { return State(port)["active_pushes"].get<int>() == 0; },
                      10.0 * options.drag_release_max));
  const std::size_t n = trace.count.load(std::memory_order_acquire);
  const auto norm = [](const json& v) {
    return std::hypot(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  };
  const double last_force = norm(last["force"]);
  // From the end command on: the last move's force, held, then falling to zero and staying there.
  // (The fade's push replaces the last move's; queued one after the other, a tick may fall
  // between them and see no force at all, so the fall is checked over the ticks with a force.)
  std::size_t i = 0;
  while (i < n && trace.t[i] < t_end) ++i;
  ASSERT_LT(i, n);
  std::size_t last_nonzero = i;
  for (std::size_t k = i; k < n; ++k) {
    if (trace.force[k] > 0.0) last_nonzero = k;
  }
  ASSERT_LT(last_nonzero + 1, n) << "the push never ended";
  const double dt = LoadScenario("ideal_tracking").control_period;
  const double zero_at = trace.t[last_nonzero + 1];
  double rise = 0.0, previous = trace.force[i], fading_from = -1.0;
  int between = 0;  // ticks with the force between a tenth and nine tenths of the last
  for (std::size_t k = i; k <= last_nonzero; ++k) {
    if (trace.force[k] == 0.0) continue;
    rise = std::max(rise, trace.force[k] - previous);
    previous = trace.force[k];
    if (fading_from < 0.0 && trace.force[k] < 0.999 * last_force) fading_from = trace.t[k];
    between += trace.force[k] > 0.1 * last_force && trace.force[k] < 0.9 * last_force;
  }
  std::cout << "released at " << t_end << " s with " << last_force << " N: below 99.9 % at "
            << fading_from << " s, zero from " << zero_at << " s; " << between
            << " ticks between 10 and 90 % of the last force\n";
  EXPECT_NEAR(trace.force[i], last_force, 1e-9);  // the last move's pull, held to the release
  EXPECT_LE(rise, 1e-9);                          // then it only falls
  ASSERT_GE(fading_from, 0.0);
  // The raised cosine falls below 99.9 % of its start within 2 % of its length and reaches zero
  // at its end: from the one to the other lasts at least 0.98 of the shortest fade and no more
  // than the longest.
  EXPECT_GE(zero_at - fading_from, 0.98 * options.drag_release - dt);
  EXPECT_LE(zero_at - fading_from, options.drag_release_max + dt);
  // A fade, not a step: it spends over half of its length between a tenth and nine tenths (a
  // raised cosine: 0.6 of it).
  EXPECT_GT(between * dt, 0.5 * (zero_at - fading_from));
  RecordProperty("joint4_error", std::to_string(e4));
}

// A drag that grabs the gizmo's y arrow takes control and moves the target along world y only; a
// drag on the z ring turns it about world z only; neither pushes the arm.
TEST_F(ViewerServerTest, DraggingTheGizmoMovesAndTurnsTheTarget) {
  const int port = StartServer(Options());
  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  ASSERT_TRUE(WaitFor([&] { return session_->Latest()->sim_time > 0.2; }));
  const Eigen::Vector3d centre = session_->Latest()->desired_position;
  PickedPoint pick;
  pick.link = std::string(kGizmoPrefix) + "move_y";
  pick.point_world = centre + Eigen::Vector3d(0.0, 0.06, 0.0);
  pick.point_link = pick.point_world;
  frames_->SetPickAnswer(pick);
  json r = WsCommand(ws, R"({"cmd":"drag","phase":"start","u":0.5,"v":0.5,"aspect":1.333})");
  ASSERT_EQ(r["type"], "result") << r.dump();
  EXPECT_EQ(r["gizmo"], "move_y");
  r = WsCommand(ws, R"({"cmd":"drag","phase":"move","u":0.4,"v":0.45})");
  ASSERT_EQ(r["type"], "result") << r.dump();
  const Eigen::Vector3d moved(r["target"][0], r["target"][1], r["target"][2]);
  std::cout << "gizmo move_y: the target moved by " << (moved - centre).transpose() << " m\n";
  EXPECT_NEAR(moved.x(), centre.x(), 1e-9);
  EXPECT_NEAR(moved.z(), centre.z(), 1e-9);
  EXPECT_GT(std::abs(moved.y() - centre.y()), 0.01);
  ASSERT_TRUE(WaitFor([&] {
    const auto s = session_->Latest();
    return s->teleop.live && s->teleop.target && (*s->teleop.target - moved).norm() < 1e-9;
  }));
  EXPECT_EQ(State(port)["active_pushes"], 0);
  r = WsCommand(ws, R"({"cmd":"drag","phase":"end"})");
  ASSERT_EQ(r["type"], "result") << r.dump();

  // The z ring, grabbed on +x: dragging the pointer turns the target about world z.
  const Eigen::Quaterniond q0 = *session_->Latest()->teleop.target_orientation;
  pick.link = std::string(kGizmoPrefix) + "turn_z";
  pick.point_world = moved + Eigen::Vector3d(0.075, 0.0, 0.0);
  frames_->SetPickAnswer(pick);
  r = WsCommand(ws, R"({"cmd":"drag","phase":"start","u":0.5,"v":0.5,"aspect":1.333})");
  ASSERT_EQ(r["type"], "result") << r.dump();
  r = WsCommand(ws, R"({"cmd":"drag","phase":"move","u":0.45,"v":0.5})");
  ASSERT_EQ(r["type"], "result") << r.dump();
  const Eigen::Quaterniond q1(r["target_orientation"][0], r["target_orientation"][1],
                              r["target_orientation"][2], r["target_orientation"][3]);
  const Eigen::AngleAxisd turn(q1 * q0.conjugate());
  std::cout << "gizmo turn_z: the target turned " << turn.angle() << " rad about "
            << turn.axis().transpose() << "\n";
  EXPECT_GT(turn.angle(), 0.05);
  EXPECT_GT(std::abs(turn.axis().z()), 1.0 - 1e-9);
  const Eigen::Vector3d still(r["target"][0], r["target"][1], r["target"][2]);
  EXPECT_LT((still - moved).norm(), 1e-9);  // turning does not move it
  WsCommand(ws, R"({"cmd":"drag","phase":"end"})");

  // Another source owns the target: grabbing the gizmo is refused, naming it.
  r = WsCommand(ws, R"({"cmd":"release"})");
  ASSERT_EQ(r["type"], "result") << r.dump();
  hri::TeleopSample other;
  other.kind = hri::TeleopSample::Kind::kTwist;
  other.client_id = "dds/other";
  ASSERT_EQ(session_->SubmitTeleop(other).verdict, hri::TeleopVerdict::kAccepted);
  r = WsCommand(ws, R"({"cmd":"drag","phase":"start","u":0.5,"v":0.5,"aspect":1.333})");
  EXPECT_EQ(r["type"], "error");
  EXPECT_NE(r["message"].get<std::string>().find("busy: dds/other owns the target"),
            std::string::npos)
      << r.dump();
}

TEST_F(ViewerServerTest, ANewVisitorGetsThePlotHistoryOfTheRun) {
  const int port = StartServer(Options());
  ASSERT_TRUE(WaitFor([&] { return session_->Latest()->sim_time > 1.2; }, 10.0));
  const auto r = Get(port, "/api/history");
  ASSERT_EQ(r.status, 200);
  const json h = json::parse(r.body);
  EXPECT_EQ(h["scenario"], "ideal_tracking");
  EXPECT_EQ(h["seconds"].get<double>(), 60.0);
  EXPECT_LE(h["sequence"].get<std::uint64_t>(), State(port)["sequence"].get<std::uint64_t>());
  EXPECT_GT(h["sequence"].get<std::uint64_t>(), 0u);
  const json& t = h["t"];
  // Sampled at the state rate (20 Hz) from the server's start: about 24 samples by 1.2 s.
  ASSERT_GE(t.size(), 12u) << r.body.substr(0, 400);
  for (const char* key :
       {"position_error", "orientation_error", "joint_error_norm", "gamma", "tau_ext", "pushing"}) {
    EXPECT_EQ(h[key].size(), t.size()) << key;
  }
  EXPECT_EQ(h["gamma"][0].size(), 7u);
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_GT(t[i].get<double>(), t[i - 1].get<double>());
  EXPECT_GT(t.back().get<double>() - t.front().get<double>(), 0.8);
  EXPECT_NEAR(t.back().get<double>(), State(port)["sim_time"].get<double>(), 0.3);
  // A push shows in the history as a pushing interval.
  ASSERT_EQ(Post(port, "/api/push", R"({"link":"link_4","force":[0,5,0],"duration":0.5})").status,
            202);
  Sleep(0.4);
  const json pushed = json::parse(Get(port, "/api/history").body);
  int pushing = 0;
  for (const json& p : pushed["pushing"]) pushing += p.get<bool>() ? 1 : 0;
  EXPECT_GE(pushing, 3);
  // A reset starts a new history.
  ASSERT_EQ(Post(port, "/api/command", R"({"cmd":"reset"})").status, 200);
  ASSERT_TRUE(WaitFor([&] {
    const json again = json::parse(Get(port, "/api/history").body);
    return !again["t"].empty() && again["t"].front().get<double>() < 0.3;
  }));
}

TEST_F(ViewerServerTest, ThePageSetsThePictureSizeWithinLimits) {
  const int port = StartServer(Options());
  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  auto command = [&](const std::string& text) { return WsCommand(ws, text); };
  json r = command(R"({"cmd":"viewport","width":1280,"height":720})");
  EXPECT_EQ(r["type"], "result") << r.dump();
  EXPECT_EQ(frames_->size(), std::make_pair(1280, 720));
  for (const char* bad : {R"({"cmd":"viewport","width":100,"height":720})",
                          R"({"cmd":"viewport","width":2560,"height":720})",
                          R"({"cmd":"viewport","width":1280.5,"height":720})",
                          R"({"cmd":"viewport","width":"abc","height":720})"}) {
    r = command(bad);
    EXPECT_EQ(r["type"], "error") << bad;
    EXPECT_EQ(r["message"], "width: expected a whole number of pixels in [160, 1920]") << bad;
  }
  r = command(R"({"cmd":"viewport","width":640,"height":2000})");
  EXPECT_EQ(r["message"], "height: expected a whole number of pixels in [120, 1080]");
  r = command(R"({"cmd":"viewport","width":640})");
  EXPECT_EQ(r["message"], "height: missing");
  EXPECT_EQ(frames_->size(), std::make_pair(1280, 720));  // refused sizes change nothing
}

TEST_F(ViewerServerTest, CameraPanRecentreAndPick) {
  const int port = StartServer(Options());
  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  auto command = [&](const std::string& text) { return WsCommand(ws, text); };
  json r = command(R"({"cmd":"camera","target":[0.5,0.1,0.4],"azimuth":0.3})");
  EXPECT_EQ(r["type"], "result") << r.dump();
  EXPECT_EQ(frames_->camera().target, Eigen::Vector3d(0.5, 0.1, 0.4));
  EXPECT_DOUBLE_EQ(frames_->camera().azimuth, 0.3);
  EXPECT_EQ(State(port)["camera"]["target"], json::array({0.5, 0.1, 0.4}));
  r = command(R"({"cmd":"camera","target":[9,-9,5]})");  // clamped to the camera's reach
  EXPECT_EQ(frames_->camera().target, Eigen::Vector3d(2.0, -2.0, 2.0));
  r = command(R"({"cmd":"camera","target":[1,"a",2]})");
  EXPECT_EQ(r["message"], "target: expected 3 numbers");
  r = command(R"({"cmd":"camera","reset":true})");
  EXPECT_EQ(frames_->camera().target, CameraPose{}.target);
  EXPECT_DOUBLE_EQ(frames_->camera().azimuth, CameraPose{}.azimuth);
  // A pick answers what lies under a pixel without pushing anything.
  PickedPoint pick;
  pick.link = "link_4";
  pick.point_link = Eigen::Vector3d(0.0, 0.0, 0.1);
  frames_->SetPickAnswer(pick);
  const std::uint64_t accepted = session_->Latest()->push_counters.accepted;
  r = command(R"({"cmd":"pick","u":0.5,"v":0.5})");
  EXPECT_EQ(r["hit"], true);
  EXPECT_EQ(r["link"], "link_4");
  EXPECT_EQ(r["point_world"].size(), 3u);
  frames_->SetPickAnswer(std::nullopt);
  r = command(R"({"cmd":"pick","u":0.5,"v":0.5})");
  EXPECT_EQ(r["hit"], false);
  r = command(R"({"cmd":"pick","u":"x","v":0.5})");
  EXPECT_EQ(r["message"], "u: expected a number");
  EXPECT_EQ(session_->Latest()->push_counters.accepted, accepted);
}

TEST_F(ViewerServerTest, APushWhilePausedSaysItActsOnResume) {
  const int port = StartServer(Options());
  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  ASSERT_TRUE(ws.SendText(R"({"cmd":"pause"})"));
  ASSERT_TRUE(ws.ReadType("result").has_value());
  ASSERT_TRUE(WaitFor([&] { return State(port)["mode"] == "paused"; }));
  ASSERT_TRUE(ws.SendText(R"({"cmd":"push","link":"link_4","force":[0,5,0],"duration":0.5})"));
  auto paused = ws.ReadType("result");
  ASSERT_TRUE(paused.has_value());
  EXPECT_EQ(json::parse(*paused)["acts_on_resume"], true) << *paused;
  const double t_paused = State(port)["sim_time"].get<double>();
  Sleep(0.3);
  EXPECT_EQ(State(port)["sim_time"].get<double>(), t_paused);  // nothing moves while paused
  ASSERT_TRUE(ws.SendText(R"({"cmd":"resume"})"));
  ASSERT_TRUE(ws.ReadType("result").has_value());
  // The push acts once resumed, for its whole duration.
  EXPECT_TRUE(WaitFor([&] { return State(port)["active_pushes"].get<int>() == 1; }, 2.0));
  ASSERT_TRUE(ws.SendText(R"({"cmd":"push","link":"link_4","force":[0,5,0],"duration":0.5})"));
  auto running = ws.ReadType("result");
  ASSERT_TRUE(running.has_value());
  EXPECT_EQ(json::parse(*running)["acts_on_resume"], false);
}

TEST_F(ViewerServerTest, TwentyClientsReceiveFrames) {
  ViewerOptions o = Options();
  o.max_streams_per_peer = 20;  // all of them come from 127.0.0.1
  const int port = StartServer(o);
  std::atomic<int> done{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < 20; ++i) {
    threads.emplace_back([port, i, &done] {
      int frames = 0;
      if (i % 2 == 0) {
        WsClient ws(port);
        if (!ws.ok()) return;
        while (frames < 5) {
          auto m = ws.Read();
          if (!m) return;
          frames += m->opcode == 2;
        }
      } else {
        testing::Socket s(port);
        std::string head;
        if (!s.Send("GET /stream.mjpg HTTP/1.1\r\nHost: x\r\n\r\n") ||
            !s.ReadUntil("\r\n\r\n", head) || testing::ParseHead(head).status != 200) {
          return;
        }
        while (frames < 5) {
          std::string part;
          if (!s.ReadUntil("\r\n\r\n", part)) return;
          const auto h =
              testing::ParseHead("HTTP/1.1 200 OK\r\n" + part.substr(part.find("\r\n") + 2));
          std::string jpeg;
          if (!s.ReadExact(std::stoul(h.headers.at("content-length")) + 2, jpeg)) return;
          if (static_cast<unsigned char>(jpeg[0]) != 0xFF) return;
          ++frames;
        }
      }
      ++done;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(done.load(), 20);
}

TEST_F(ViewerServerTest, AStalledClientDoesNotSlowTheOthers) {
  frames_ = std::make_unique<FakeFrameSource>(session_.get(), 640, 480, true);  // ~300 kB
  const int port = StartServer(Options());
  WsClient stalled(port, 5.0, 4096);  // never reads
  testing::Socket stalled_mjpeg(port, 5.0, 4096);
  ASSERT_TRUE(stalled.ok());
  ASSERT_TRUE(stalled_mjpeg.Send("GET /stream.mjpg HTTP/1.1\r\nHost: x\r\n\r\n"));
  // Stalled: the server is writing to both, more than their buffers hold (a frame is ~300 kB).
  const auto unread = [](int fd) {
    int n = 0;
    return ::ioctl(fd, FIONREAD, &n) == 0 ? n : 0;
  };
  ASSERT_TRUE(WaitFor([&] {
    return unread(stalled.socket().fd()) > 0 && unread(stalled_mjpeg.fd()) > 0 &&
           server_->stream_count() == 2;
  }));
  const double sim_before = session_->Latest()->sim_time;
  WsClient reader(port);
  ASSERT_TRUE(reader.ok());
  // 60 frames (2 s at 30 fps) and 2 s of sim time, within a window ten times as long: a reader or
  // a sim thread held up by the stalled clients would not get there.
  int frames = 0;
  const auto start = std::chrono::steady_clock::now();
  const auto seconds = [&start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  while ((frames < 60 || session_->Latest()->sim_time < sim_before + 2.0) && seconds() < 20.0) {
    auto m = reader.Read();
    ASSERT_TRUE(m.has_value());
    frames += m->opcode == 2;
  }
  const double sim = session_->Latest()->sim_time - sim_before, wall = seconds();
  std::cout << "with two stalled clients: " << frames << " frames to another client and " << sim
            << " s of sim time in " << wall << " s\n";
  EXPECT_GE(frames, 60);
  EXPECT_GE(sim, 2.0);
  EXPECT_EQ(Get(port, "/api/state").status, 200);
}

// The largest tool errors while the elbow is dragged and in the second after the drag is let go,
// on case 1's Bullet plant (its scripted pushes and obstacles removed), with the viewer's drag
// release time. The drag pulls link 4 with about 17 N at release.
struct DragErrors {
  double during_position = 0.0, during_orientation = 0.0;      // m, rad
  double after_position = 0.0, after_orientation = 0.0;        // m, rad, the second after release
  double baseline_position = 0.0, baseline_orientation = 0.0;  // m, rad, before the drag
  double release_force = 0.0;                                  // N
};

DragErrors DragAndRelease(double drag_release) {
  hri::Scenario scenario = LoadScenario("case1");
  scenario.pushes.clear();
  scenario.scene.obstacles.clear();  // the tool runs into them without the pushes
  scenario.duration = 10.0;
  hri::LiveSession session(scenario);
  struct Sample {
    double t, position, orientation;
  };
  std::vector<Sample> samples;
  samples.reserve(20000);
  session.AddTickObserver([&samples](const hri::Session& s) {
    const hri::TickRecord& r = s.last();
    // The constrained position rows of case 1 are x and y.
    if (samples.size() < samples.capacity()) {
      samples.push_back({r.t, r.position_error.head<2>().norm(), r.orientation_error});
    }
  });
  FakeFrameSource frames(&session);
  PickedPoint pick;
  pick.link = "link_4";
  pick.point_link = Eigen::Vector3d::Zero();
  frames.SetPickAnswer(pick);
  ViewerOptions options;
  options.port = 0;
  options.web_root = HRISIM_WEB_ROOT;
  options.drag_release = drag_release;
  ViewerServer server(session, &frames, options);
  session.Start(true);
  server.Start();
  DragErrors e;
  WsClient ws(server.port());
  EXPECT_TRUE(ws.ok());
  EXPECT_TRUE(WaitFor([&] { return session.Latest()->sim_time > 1.5; }, 10.0));
  const double t_start = session.Latest()->sim_time;
  EXPECT_EQ(
      WsCommand(ws, R"({"cmd":"drag","phase":"start","u":0.5,"v":0.5,"aspect":1.333})")["type"],
      "result");
  json last;
  // 1.5 s of dragging, a twentieth of the picture up and left, a move every 0.1 s of sim time
  // (each waited for up to 5 s of wall clock).
  for (int i = 0; i < 15; ++i) {
    last = WsCommand(ws, R"({"cmd":"drag","phase":"move","u":0.45,"v":0.45})");
    EXPECT_TRUE(WaitFor([&] { return session.Latest()->sim_time >= t_start + 0.1 * (i + 1); }));
  }
  const double t_release = session.Latest()->sim_time;
  EXPECT_EQ(WsCommand(ws, R"({"cmd":"drag","phase":"end"})")["type"], "result");
  EXPECT_TRUE(WaitFor([&] { return session.Latest()->sim_time > t_release + 1.0; }, 10.0));
  server.Stop();
  session.Stop();
  e.release_force = std::hypot(last["force"][0].get<double>(), last["force"][1].get<double>(),
                               last["force"][2].get<double>());
  for (const Sample& x : samples) {
    if (x.t > 1.0 && x.t < t_start) {
      e.baseline_position = std::max(e.baseline_position, x.position);
      e.baseline_orientation = std::max(e.baseline_orientation, x.orientation);
    } else if (x.t >= t_start && x.t < t_release) {
      e.during_position = std::max(e.during_position, x.position);
      e.during_orientation = std::max(e.during_orientation, x.orientation);
    } else if (x.t >= t_release && x.t < t_release + 1.0) {
      e.after_position = std::max(e.after_position, x.position);
      e.after_orientation = std::max(e.after_orientation, x.orientation);
    }
  }
  return e;
}

TEST(ViewerDrag, AReleasedDragFadesAndTheToolStaysOnItsPath) {
  const DragErrors fade = DragAndRelease(ViewerOptions{}.drag_release);
  const DragErrors abrupt = DragAndRelease(0.0);
  const auto describe = [](const DragErrors& e) {
    return "before " + std::to_string(1e3 * e.baseline_position) + " mm " +
           std::to_string(e.baseline_orientation * 180 / M_PI) + " deg; during " +
           std::to_string(1e3 * e.during_position) + " mm " +
           std::to_string(e.during_orientation * 180 / M_PI) + " deg; after release " +
           std::to_string(1e3 * e.after_position) + " mm " +
           std::to_string(e.after_orientation * 180 / M_PI) + " deg; force at release " +
           std::to_string(e.release_force) + " N";
  };
  std::cout << "released over " << ViewerOptions{}.drag_release << " s: " << describe(fade)
            << "\nreleased at once: " << describe(abrupt) << "\n";
  RecordProperty("fade", describe(fade));
  RecordProperty("abrupt", describe(abrupt));
  EXPECT_GT(fade.release_force, 5.0);  // a real drag: the spring pulled with several newtons
  EXPECT_GT(abrupt.release_force, 5.0);
  EXPECT_LT(fade.after_position, 0.0025);  // 0.73 mm measured: over three times that
  EXPECT_LT(fade.after_orientation, 1.0 * M_PI / 180);
  // The fade is what keeps the release gentle: the same drag let go at once jolts the tool more
  // in the second after it (measured 0.81 to 0.82 mm against the fade's 0.73 mm, 0.89 to 0.90 of
  // it). Two drags let go alike differ by up to 2 % (their moves go at the same sim times, but
  // reach the sim thread at the wall clock's), so the fade must save at least 5 %.
  EXPECT_LT(fade.after_position, 0.95 * abrupt.after_position);
}

TEST(ViewerServerBind, WarnsWhenNotLoopback) {
  hri::LiveSession session(LoadScenario("ideal_tracking"));
  ViewerOptions o;
  o.port = 0;
  o.bind = "0.0.0.0";
  o.web_root = HRISIM_WEB_ROOT;
  o.token = MakeViewerToken();  // a bind beyond loopback needs one
  ViewerServer server(session, nullptr, o);
  ::testing::internal::CaptureStderr();
  server.Start();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("warning"), std::string::npos);
  EXPECT_GT(server.port(), 0);
  server.Stop();
  ViewerOptions bad = o;
  bad.bind = "not-an-address";
  ViewerServer refused(session, nullptr, bad);
  EXPECT_THROW(refused.Start(), std::runtime_error);
}

}  // namespace
}  // namespace hrisim::net
