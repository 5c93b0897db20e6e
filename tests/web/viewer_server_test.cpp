// The viewer server against a live ideal-plant session and a fake frame source: every endpoint,
// bad input, path traversal, reflexes, pushes over HTTP, caps, and the WebSocket's frames and
// state (streams, commands, drags and clients: viewer_server_clients_test.cpp).
#include "viewer_server_fixture.h"

namespace hrisim::net {
namespace {

using namespace viewer_test;  // NOLINT: the fixture and its helpers
TEST_F(ViewerServerTest, ServesThePageAndStaticFiles) {
  const int port = StartServer(Options());
  auto r = Get(port, "/");
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.headers["content-type"].find("text/html"), std::string::npos);
  EXPECT_NE(r.body.find("<canvas"), std::string::npos);
  r = Get(port, "/app.js");
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.headers["content-type"].find("javascript"), std::string::npos);
  EXPECT_EQ(Get(port, "/style.css").status, 200);
  EXPECT_EQ(Get(port, "/nope.html").status, 404);
}

TEST_F(ViewerServerTest, RefusesPathTraversal) {
  // A web root of our own, with a symlink pointing out of it.
  const fs::path root = fs::temp_directory_path() / ("hrisim_web_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "sub");
  std::ofstream(root / "index.html") << "<html>ok</html>";
  std::ofstream(root / "sub" / "a.txt") << "a";
  fs::create_symlink("/etc/passwd", root / "passwd");
  fs::create_directory_symlink("/etc", root / "etc");
  ViewerOptions o = Options();
  o.web_root = root.string();
  const int port = StartServer(o);
  EXPECT_EQ(Get(port, "/").status, 200);
  EXPECT_EQ(Get(port, "/sub/a.txt").status, 200);
  for (const char* bad :
       {"/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/%2E%2E/%2E%2E/etc/passwd", "//etc/passwd",
        "/..%2fCMakeLists.txt", "/sub/../../CMakeLists.txt", "/sub/%2e%2e/index.html", "/%00",
        "/..\\CMakeLists.txt", "/%zz"}) {
    const auto r = Get(port, bad);
    EXPECT_TRUE(r.status == 400 || r.status == 404) << bad << " gave " << r.status;
    EXPECT_EQ(r.body.find("root:"), std::string::npos) << bad;
  }
  EXPECT_EQ(Get(port, "/passwd").status, 404);      // symlink out of the root
  EXPECT_EQ(Get(port, "/etc/passwd").status, 404);  // directory symlink out of the root
  const auto absolute =
      testing::RawRequest(port, "GET /etc/passwd HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(absolute.status, 404);
  fs::remove_all(root);
}

TEST_F(ViewerServerTest, FrameAndState) {
  const int port = StartServer(Options());
  const auto frame = Get(port, "/frame.jpg");
  ASSERT_EQ(frame.status, 200);
  EXPECT_EQ(frame.headers.at("content-type"), "image/jpeg");
  ASSERT_GT(frame.body.size(), 100u);
  EXPECT_EQ(static_cast<unsigned char>(frame.body[0]), 0xFF);
  EXPECT_EQ(static_cast<unsigned char>(frame.body[1]), 0xD8);
  EXPECT_TRUE(frame.headers.count("x-sim-time"));

  Sleep(0.2);
  const json a = State(port);
  for (const char* key :
       {"sim_time", "realtime_factor", "mode", "position_error", "orientation_error",
        "joint_error_norm", "gamma", "tau_ext", "q", "active_pushes", "push_counters",
        "renderer_status", "scenario", "scenarios"}) {
    EXPECT_TRUE(a.contains(key)) << key;
  }
  EXPECT_EQ(a["gamma"].size(), 7u);
  EXPECT_EQ(a["tau_ext"].size(), 7u);
  EXPECT_EQ(a["q"].size(), 7u);
  EXPECT_EQ(a["scenario"], "ideal_tracking");
  EXPECT_EQ(a["scenarios"].size(), 2u);
  EXPECT_TRUE(a["push_counters"]["rejected"].contains("unknown_link"));
  Sleep(0.3);
  EXPECT_GT(State(port)["sim_time"].get<double>(), a["sim_time"].get<double>());
}

// A reflex shows in /api/state and /api/status (mode "reflex", its name, time, value, limit and
// joint) and stays until a reset.
TEST_F(ViewerServerTest, AReflexShowsInTheStateUntilAReset) {
  session_->Stop();
  hri::Scenario fast = hrisim::testing::WithJointSpeedOverrun(LoadScenario("ideal_tracking"));
  fast.name = "fast";
  session_ = std::make_unique<hri::LiveSession>(fast);
  frames_ = std::make_unique<FakeFrameSource>(session_.get());
  session_->Start(true);
  const int port = StartServer(Options());
  ASSERT_TRUE(WaitFor([&] { return State(port)["mode"] == "reflex"; }));
  const json state = State(port);
  ASSERT_TRUE(state["reflex"].is_object()) << state.dump();
  EXPECT_EQ(state["reflex"]["name"], "joint_velocity");
  EXPECT_EQ(state["reflex"]["joint"], 1);
  EXPECT_GT(std::abs(state["reflex"]["value"].get<double>()),
            state["reflex"]["limit"].get<double>());
  EXPECT_GT(state["reflex"]["t"].get<double>(), 0.2);
  const json status = json::parse(Get(port, "/api/status").body);
  EXPECT_EQ(status["reflex"]["name"], "joint_velocity");
  Sleep(0.3);
  EXPECT_EQ(State(port)["mode"], "reflex");  // latched
  session_->Reset();
  ASSERT_TRUE(WaitFor([&] {
    const json s = State(port);
    return s["mode"] == "running" && s["reflex"].is_null() && s["sim_time"].get<double>() < 0.2;
  }));
}

// GET /api/status says whether the sim thread runs under SCHED_FIFO: the fixture's session is
// real time and asks; it is granted exactly when a thread of this process may set SCHED_FIFO at
// the sim thread's priority (asked here on a thread of the test's own). A session that runs as
// fast as it can does not ask.
TEST_F(ViewerServerTest, StatusSaysWhetherTheSimThreadGotSchedFifo) {
  bool permitted = false;
  std::thread probe([&permitted] {
    sched_param param{};
    param.sched_priority = hri::kSimThreadPriority;
    permitted = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  });
  probe.join();
  const int port = StartServer(Options());
  ASSERT_TRUE(WaitFor([&] { return State(port)["sim_time"].get<double>() > 0.0; }));
  const json status = json::parse(Get(port, "/api/status").body);
  ASSERT_TRUE(status["sim_thread"].is_object()) << status.dump();
  EXPECT_EQ(status["sim_thread"]["started"], true);
  EXPECT_EQ(status["sim_thread"]["sched_fifo_requested"], true);
  EXPECT_EQ(status["sim_thread"]["sched_fifo"], permitted);
  EXPECT_EQ(status["sim_thread"]["priority"], permitted ? hri::kSimThreadPriority : 0);
  std::printf("SCHED_FIFO %s to this process; /api/status: %s\n",
              permitted ? "permitted" : "not permitted", status["sim_thread"].dump().c_str());

  server_->Stop();
  server_.reset();
  frames_.reset();
  session_->Stop();
  session_ = std::make_unique<hri::LiveSession>(LoadScenario("ideal_tracking"));
  frames_ = std::make_unique<FakeFrameSource>(session_.get());
  const int free_port = StartServer(Options());
  const json before = json::parse(Get(free_port, "/api/status").body)["sim_thread"];
  EXPECT_EQ(before["started"], false);
  EXPECT_EQ(before["sched_fifo"], false);
  session_->Start(/*realtime=*/false);
  const json free_run = json::parse(Get(free_port, "/api/status").body)["sim_thread"];
  EXPECT_EQ(free_run["started"], true);
  EXPECT_EQ(free_run["sched_fifo_requested"], false);
  EXPECT_EQ(free_run["sched_fifo"], false);
  EXPECT_EQ(free_run["priority"], 0);
}

TEST_F(ViewerServerTest, NoFrameSourceGives503) {
  const int port = StartServer(Options(), false);
  EXPECT_EQ(Get(port, "/frame.jpg").status, 503);
  EXPECT_EQ(Get(port, "/stream.mjpg").status, 503);
  EXPECT_EQ(Get(port, "/api/state").status, 200);
}

TEST_F(ViewerServerTest, PushOverHttp) {
  const int port = StartServer(Options());
  auto r = Post(port, "/api/push",
                R"({"link":"link_4","point":[0,0,0.1],"force":[0,0,20],"torque":[0,0,0],)"
                R"("duration":5,"client_id":"test"})");
  ASSERT_EQ(r.status, 202) << r.body;
  EXPECT_GT(json::parse(r.body)["id"].get<std::uint64_t>(), 0u);
  // The push reached the session as sent: on link 4 (index 3), 20 N up, at (0, 0, 0.1) m in the
  // link's frame. It acts for 5 s, so the snapshot that shows it is waited for within that.
  ASSERT_TRUE(WaitFor([&] { return !session_->Latest()->pushes.empty(); }));
  {
    const std::shared_ptr<const hri::Snapshot> s = session_->Latest();
    ASSERT_EQ(s->pushes.size(), 1u);
    EXPECT_EQ(s->pushes[0].link_index, 3);
    EXPECT_LT((s->pushes[0].force_world - Eigen::Vector3d(0.0, 0.0, 20.0)).norm(), 1e-9);
    EXPECT_LT(
        (s->link_poses[3].inverse() * s->pushes[0].point_world - Eigen::Vector3d(0.0, 0.0, 0.1))
            .norm(),
        1e-9);
  }

  r = Post(port, "/api/push", "{not json");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("bad JSON"), std::string::npos);
  r = Post(port, "/api/push", R"({"link":"link_99","force":[0,0,1]})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("link_99"), std::string::npos);
  EXPECT_NE(r.body.find("unknown_link"), std::string::npos);
  r = Post(port, "/api/push", R"({"link":"link_4","force":"up"})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("force: expected 3 numbers"), std::string::npos);
  r = Post(port, "/api/push", R"({"link":4,"force":[0,0,1]})");
  EXPECT_EQ(r.status, 400);
  r = Post(port, "/api/push", R"({"link":"link_4","force":[0,0,1],"duration":9})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("bad_duration"), std::string::npos);
  r = Post(port, "/api/push", R"({"link":"link_4","force":[0,0,1],"point":[1,0,0]})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("point_too_far"), std::string::npos);
  r = Post(port, "/api/push", R"({"link":"link_4","force":[0,0,1],"colour":"red"})");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("colour"), std::string::npos);
  r = Post(port, "/api/push", R"({"link":"link_4","force":[0,0,1000],"duration":0.2})");
  EXPECT_EQ(r.status, 202);
  EXPECT_TRUE(json::parse(r.body)["force_clamped"].get<bool>());
  EXPECT_EQ(Get(port, "/api/push").status, 405);

  // The two accepted pushes are counted, both applied, the clamped one as clamped, and the
  // refusals by reason.
  ASSERT_TRUE(WaitFor([&] { return State(port)["push_counters"]["applied"].get<int>() == 2; }));
  const json s = State(port);
  EXPECT_EQ(s["push_counters"]["accepted"].get<int>(), 2);
  EXPECT_EQ(s["push_counters"]["force_clamped"].get<int>(), 1);
  EXPECT_EQ(s["push_counters"]["rejected"]["unknown_link"].get<int>(), 1);
  EXPECT_EQ(s["push_counters"]["rejected"]["bad_duration"].get<int>(), 1);
  EXPECT_EQ(s["push_counters"]["rejected"]["point_too_far"].get<int>(), 1);
}

// A sim thread that takes nothing in: its input queue fills (8192 inputs), and then a push or a
// target over HTTP gets 503 with the reason, and the session's counters say so; once the sim
// thread runs and drains the queue, the same requests are taken.
TEST_F(ViewerServerTest, AFullInputQueueGives503) {
  session_->Stop();
  session_ = std::make_unique<hri::LiveSession>(LoadScenario("ideal_tracking"));  // not started
  frames_ = std::make_unique<FakeFrameSource>(session_.get());
  const int port = StartServer(Options());
  const Eigen::Vector3d p = session_->Latest()->tool_pose.translation();
  hri::TeleopSample target;
  target.kind = hri::TeleopSample::Kind::kTarget;
  target.position = p;
  target.client_id = "http/api";  // the owner of POST /api/target without a client_id
  std::size_t queued = 0;
  hri::TeleopResult r;
  while ((r = session_->SubmitTeleop(target)).verdict == hri::TeleopVerdict::kAccepted &&
         queued < 100000) {
    ++queued;
  }
  std::cout << queued << " inputs queued before the queue was full: " << r.message << "\n";
  ASSERT_EQ(r.verdict, hri::TeleopVerdict::kQueueFull);
  EXPECT_EQ(queued, 8192u);  // README, "Limits": the sim thread's input queue of 8192 commands

  auto push = Post(port, "/api/push", R"({"link":"link_4","force":[0,5,0],"duration":0.5})");
  EXPECT_EQ(push.status, 503) << push.body;
  EXPECT_EQ(push.headers.count("retry-after"), 1u);
  EXPECT_EQ(json::parse(push.body)["reason"], "busy") << push.body;
  EXPECT_NE(push.body.find("8192 inputs wait"), std::string::npos) << push.body;
  const std::string position =
      "[" + std::to_string(p.x()) + "," + std::to_string(p.y()) + "," + std::to_string(p.z()) + "]";
  auto posted = Post(port, "/api/target", R"({"position":)" + position + "}");
  EXPECT_EQ(posted.status, 503) << posted.body;
  EXPECT_EQ(json::parse(posted.body)["reason"], "queue_full") << posted.body;

  session_->Start(true);  // drains the queue at its first tick
  ASSERT_TRUE(WaitFor([&] { return session_->Latest()->sim_time > 0.0; }));
  EXPECT_EQ(State(port)["push_counters"]["rejected"]["busy"], 1);  // the refused push, counted
  push = Post(port, "/api/push", R"({"link":"link_4","force":[0,5,0],"duration":0.5})");
  EXPECT_EQ(push.status, 202) << push.body;
  posted = Post(port, "/api/target", R"({"position":)" + position + "}");
  EXPECT_EQ(posted.status, 202) << posted.body;
}

TEST_F(ViewerServerTest, OversizeRequestsAndMessages) {
  const int port = StartServer(Options());
  const std::string big(100 * 1024, 'x');
  auto r = Post(port, "/api/push", big);
  EXPECT_EQ(r.status, 413);
  r = testing::RawRequest(
      port, "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + big + "\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(r.status, 413);

  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  ASSERT_TRUE(ws.SendText(std::string(20 * 1024, ' ')));
  std::optional<testing::WsMessage> m;
  while ((m = ws.Read()) && m->opcode != 8) {
  }
  ASSERT_TRUE(m.has_value());
  ASSERT_GE(m->payload.size(), 2u);
  const int code =
      (static_cast<unsigned char>(m->payload[0]) << 8) | static_cast<unsigned char>(m->payload[1]);
  EXPECT_EQ(code, 1009);
}

// A full stream pool refuses streams with 503; requests have a pool of their own.
TEST_F(ViewerServerTest, CapsStreams) {
  ViewerOptions o = Options();
  o.max_streams = 2;
  const int port = StartServer(o);
  WsClient a(port), b(port);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(server_->stream_count(), 2u);
  EXPECT_EQ(server_->client_count(), 2u);
  EXPECT_EQ(Get(port, "/api/state").status, 200);
  const auto mjpeg = testing::RawRequest(
      port, "GET /stream.mjpg HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(mjpeg.status, 503);
  EXPECT_EQ(mjpeg.headers.count("retry-after"), 1u);
  WsClient c(port);
  EXPECT_FALSE(c.ok());
}

TEST_F(ViewerServerTest, WebSocketSendsFramesAndState) {
  const int port = StartServer(Options());
  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  int frames = 0, states = 0;
  double last_sim = -1.0;
  std::uint64_t last_sequence = 0;
  const auto start = std::chrono::steady_clock::now();
  while ((frames < 10 || states < 5) &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(5)) {
    auto m = ws.Read();
    ASSERT_TRUE(m.has_value());
    if (m->opcode == 2) {
      ASSERT_GT(m->payload.size(), 32u);
      EXPECT_EQ(m->payload.substr(0, 4), "HRF1");
      std::uint32_t header = 0;
      double sim = 0.0, capture = 0.0;
      std::uint64_t sequence = 0;
      std::memcpy(&header, m->payload.data() + 4, 4);
      std::memcpy(&sim, m->payload.data() + 8, 8);
      std::memcpy(&capture, m->payload.data() + 16, 8);
      std::memcpy(&sequence, m->payload.data() + 24, 8);
      EXPECT_EQ(header, 32u);
      EXPECT_GE(sim, last_sim);
      EXPECT_GT(sequence, last_sequence);
      EXPECT_GT(capture, 1.6e9);
      EXPECT_EQ(static_cast<unsigned char>(m->payload[32]), 0xFF);
      EXPECT_EQ(static_cast<unsigned char>(m->payload[33]), 0xD8);
      last_sim = sim;
      last_sequence = sequence;
      ++frames;
    } else if (m->opcode == 1) {
      const json j = json::parse(m->payload);
      if (j["type"] == "state") {
        EXPECT_TRUE(j.contains("sim_time"));
        ++states;
      }
    }
  }
  EXPECT_GE(frames, 10);
  EXPECT_GE(states, 5);
}

}  // namespace
}  // namespace hrisim::net
