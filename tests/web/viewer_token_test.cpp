// The viewer's token against a live ideal-plant session and a fake frame source: without the
// token the page, the state and the frames are served and a WebSocket is view-only (its commands
// get an error naming the reason and change nothing); POSTs without or with a wrong token get
// 403; with the token (header, query or cookie) a POST and a WebSocket command act; wrong tokens
// from one address get 429 after the limit while another address drives. Also the token
// functions (the comparison, where a request carries it, the form, random tokens, loopback
// binds), the limiter on a clock of the test's own, and `hrisim demo`'s --token and --no-token.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>

#include "demo_util.h"
#include "fake_frame_source.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/viewer_server.h"
#include "run_command.h"
#include "test_client.h"
#include "viewer_auth.h"

namespace hrisim::net {
namespace {

using nlohmann::json;
using testing::FakeFrameSource;
using testing::Get;
using testing::Post;
using testing::WsClient;

constexpr const char* kToken = "test-token_0123456789ABCDEF";

using testing::Sleep;
using testing::WaitFor;

// Reads WebSocket messages until a "result" or "error" (null when none comes).
json Answer(WsClient& ws) {
  for (int i = 0; i < 2000; ++i) {
    const auto m = ws.Read();
    if (!m) return json();
    if (m->opcode != 1) continue;
    json j = json::parse(m->payload);
    if (j["type"] == "result" || j["type"] == "error") return j;
  }
  return json();
}

// The first message of a connection, which must be its hello.
json Hello(WsClient& ws) {
  const auto m = ws.Read();
  if (!m || m->opcode != 1) return json();
  return json::parse(m->payload);
}

class ViewerTokenTest : public ::testing::Test {
 protected:
  void SetUp() override {
    hri::Scenario scenario =
        hri::LoadScenarioFile(hri::ResolveAssetPath("scenarios/ideal_tracking.yaml"));
    scenario.duration = 60.0;  // no end within a test
    session_ = std::make_unique<hri::LiveSession>(scenario);
    frames_ = std::make_unique<FakeFrameSource>(session_.get());
    PickedPoint pick;  // drags grab link 4
    pick.link = "link_4";
    pick.point_link = Eigen::Vector3d(0.0, 0.0, 0.1);
    frames_->SetPickAnswer(pick);
    session_->Start(true);
  }
  void TearDown() override {
    if (server_) server_->Stop();
    session_->Stop();
  }
  int StartServer(ViewerOptions o = Options()) {
    server_ = std::make_unique<ViewerServer>(*session_, frames_.get(), std::move(o));
    server_->Start();
    return server_->port();
  }
  static ViewerOptions Options() {
    ViewerOptions o;
    o.port = 0;
    o.web_root = HRISIM_WEB_ROOT;
    o.token = kToken;
    o.scenario_names = {"ideal_tracking", "ideal_push_kq5"};
    o.load_scenario = [](const std::string& name) -> std::optional<hri::Scenario> {
      if (name != "ideal_tracking" && name != "ideal_push_kq5") return std::nullopt;
      return hri::LoadScenarioFile(hri::ResolveAssetPath("scenarios/" + name + ".yaml"));
    };
    return o;
  }
  json State(int port) {
    const auto r = Get(port, "/api/state");
    EXPECT_EQ(r.status, 200);
    return json::parse(r.body, nullptr, false);
  }
  double SimTime() const { return session_->Latest() ? session_->Latest()->sim_time : 0.0; }
  // Waits for `seconds` of sim time: whatever a command queued has acted by then (a tick drains
  // the queue every 2 ms).
  bool WaitSimTime(double seconds) {
    const double until = SimTime() + seconds;
    return WaitFor([&] { return SimTime() >= until; }, 10.0 * seconds + 5.0);
  }

  std::unique_ptr<hri::LiveSession> session_;
  std::unique_ptr<FakeFrameSource> frames_;
  std::unique_ptr<ViewerServer> server_;
};

TEST(ViewerTokenCompare, EqualOnlyForTheSameCharacters) {
  using detail::TokensEqual;
  const std::string token = kToken;
  EXPECT_TRUE(TokensEqual(token, token));
  EXPECT_TRUE(TokensEqual(token, std::string(kToken)));  // another buffer, same text
  EXPECT_TRUE(TokensEqual("", ""));
  std::string first = token, last = token;
  first.front() = 'X';
  last.back() = 'x';
  EXPECT_FALSE(TokensEqual(token, first));
  EXPECT_FALSE(TokensEqual(token, last));
  EXPECT_FALSE(TokensEqual(token, token.substr(0, token.size() - 1)));  // a prefix
  EXPECT_FALSE(TokensEqual(token, token + "0"));                        // longer
  EXPECT_FALSE(TokensEqual(token, ""));
  EXPECT_FALSE(TokensEqual("", token));
  // Characters that differ in one bit only, and a difference hidden behind a NUL.
  EXPECT_FALSE(TokensEqual("aaaaaaaaaaaaaaaa", "aaaaaaaaaaaaaaac"));
  EXPECT_FALSE(TokensEqual(std::string("ab\0c", 4), std::string("ab\0d", 4)));
  EXPECT_FALSE(TokensEqual("ab", std::string("ab\0", 3)));
}

TEST(ViewerTokenCompare, FindsTheTokenInTheHeaderTheQueryAndTheCookie) {
  using detail::FindToken;
  using detail::TokenSource;
  const std::string cookie = "hrisim_token_8080";
  auto found = FindToken("/api/command", "token abc", "", cookie);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->value, "abc");
  EXPECT_EQ(found->source, TokenSource::kHeader);
  found = FindToken("/", "Bearer  xyz ", "", cookie);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->value, "xyz");
  found = FindToken("/", "TOKEN q", "", cookie);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->value, "q");
  EXPECT_FALSE(FindToken("/", "Basic dXNlcjpwYXNz", "", cookie));  // another scheme
  found = FindToken("/ws?a=1&token=t1&b=2#x", "", "", cookie);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->value, "t1");
  EXPECT_EQ(found->source, TokenSource::kQuery);
  EXPECT_FALSE(FindToken("/?tokens=t1&xtoken=t2", "", "", cookie));
  EXPECT_FALSE(FindToken("/?token=", "", "", cookie));  // empty: none
  found = FindToken("/", "", "a=1; hrisim_token_8080=c1; hrisim_token_9090=c2", cookie);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->value, "c1");
  EXPECT_EQ(found->source, TokenSource::kCookie);
  EXPECT_FALSE(FindToken("/", "", "hrisim_token_9090=c2", cookie));  // another port's
  // The header comes first, then the query, then the cookie.
  found = FindToken("/?token=q", "token h", "hrisim_token_8080=c", cookie);
  EXPECT_EQ(found->source, TokenSource::kHeader);
  found = FindToken("/?token=q", "", "hrisim_token_8080=c", cookie);
  EXPECT_EQ(found->source, TokenSource::kQuery);
}

TEST(ViewerTokenForm, RandomTokensAndTheAllowedForm) {
  const std::string a = MakeViewerToken(), b = MakeViewerToken();
  EXPECT_EQ(a.size(), 48u);  // 192 bits
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos) << a;
  EXPECT_NE(a, b);
  EXPECT_EQ(CheckViewerToken(a), "");
  EXPECT_EQ(CheckViewerToken(std::string(16, 'a')), "");
  EXPECT_EQ(CheckViewerToken(std::string(256, 'Z')), "");
  EXPECT_EQ(CheckViewerToken("AZaz09_-AZaz09_-"), "");
  const std::string short_one = CheckViewerToken(std::string(15, 'a'));
  EXPECT_NE(short_one.find("16 to 256"), std::string::npos) << short_one;
  EXPECT_NE(short_one.find("got 15"), std::string::npos) << short_one;
  EXPECT_NE(CheckViewerToken(std::string(257, 'a')), "");
  const std::string space = CheckViewerToken("abcdefgh ijklmnopq");
  EXPECT_NE(space.find("position 9"), std::string::npos) << space;
  EXPECT_NE(CheckViewerToken("abcdefghijklmnop;"), "");
  EXPECT_NE(CheckViewerToken("abcdefghijklmnop%"), "");
  EXPECT_NE(CheckViewerToken(std::string("abcdefghijklmnop\0", 17)), "");

  for (const char* loopback : {"127.0.0.1", "127.1.2.3", "::1", "::ffff:127.0.0.1", "localhost"}) {
    EXPECT_TRUE(IsLoopbackBind(loopback)) << loopback;
  }
  for (const char* other : {"0.0.0.0", "::", "192.168.1.2", "128.0.0.1", "::ffff:10.0.0.1",
                            "example.org", "", "127.0.0.1.5"}) {
    EXPECT_FALSE(IsLoopbackBind(other)) << other;
  }
}

TEST(ViewerTokenForm, StartRefusesNoTokenBeyondLoopbackAndAMalformedToken) {
  hri::LiveSession session(
      hri::LoadScenarioFile(hri::ResolveAssetPath("scenarios/ideal_tracking.yaml")));
  ViewerOptions o;
  o.port = 0;
  o.web_root = HRISIM_WEB_ROOT;
  o.bind = "0.0.0.0";
  const auto refusal = [&session](const ViewerOptions& options) -> std::string {
    ViewerServer server(session, nullptr, options);
    try {
      server.Start();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  const std::string none = refusal(o);
  EXPECT_NE(none.find("token"), std::string::npos) << none;
  EXPECT_NE(none.find("loopback"), std::string::npos) << none;
  o.token = "short";
  const std::string bad = refusal(o);
  EXPECT_NE(bad.find("token: expected 16 to 256"), std::string::npos) << bad;
  o.bind = "127.0.0.1";
  o.token = "";
  EXPECT_EQ(refusal(o), "");  // loopback: no token allowed
  o.token = kToken;
  o.auth_failures = 0;
  EXPECT_NE(refusal(o).find("auth_failures"), std::string::npos);
}

TEST(ViewerTokenLimiter, BlocksAnAddressAfterTheLimitForTheBlockTime) {
  using Clock = detail::AuthLimiter::Clock;
  detail::AuthLimiter limiter(10, 60.0, 30.0);
  const Clock::time_point t0 = Clock::now();
  const auto at = [t0](double s) {
    return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  };
  for (int i = 0; i < 9; ++i) limiter.Fail("10.0.0.1", at(i));
  EXPECT_EQ(limiter.BlockedFor("10.0.0.1", at(9)), 0);  // 9 failures: still allowed
  limiter.Fail("10.0.0.1", at(9));                      // the 10th within 60 s
  EXPECT_EQ(limiter.BlockedFor("10.0.0.1", at(9)), 30);
  EXPECT_EQ(limiter.BlockedFor("10.0.0.1", at(38.5)), 1);
  EXPECT_EQ(limiter.BlockedFor("10.0.0.2", at(10)), 0);  // another address
  limiter.Fail("10.0.0.1", at(20));  // while blocked: nothing was compared, nothing counts
  EXPECT_EQ(limiter.BlockedFor("10.0.0.1", at(39)), 0);  // the block is over
  for (int i = 0; i < 9; ++i) limiter.Fail("10.0.0.1", at(40 + i));
  EXPECT_EQ(limiter.BlockedFor("10.0.0.1", at(49)), 0);  // a fresh count after the block

  // Failures spread wider than the window never block.
  detail::AuthLimiter slow(10, 60.0, 30.0);
  for (int i = 0; i < 30; ++i) slow.Fail("10.0.0.3", at(7.0 * i));
  EXPECT_EQ(slow.BlockedFor("10.0.0.3", at(210)), 0);

  // Addresses whose window is over are forgotten once the map grows.
  detail::AuthLimiter many(10, 60.0, 30.0);
  for (int i = 0; i < 1500; ++i)
    many.Fail("10.1." + std::to_string(i / 250) + "." + std::to_string(i % 250), at(0));
  EXPECT_EQ(many.peers(), 1500u);
  for (int i = 0; i < 600; ++i)
    many.Fail("10.2." + std::to_string(i / 250) + "." + std::to_string(i % 250), at(100));
  EXPECT_LT(many.peers(), 1100u);
}

TEST_F(ViewerTokenTest, WithoutTheTokenEverythingShowsAndNothingDrives) {
  const int port = StartServer();
  EXPECT_EQ(Get(port, "/").status, 200);
  EXPECT_EQ(Get(port, "/app.js").status, 200);
  EXPECT_EQ(Get(port, "/api/history").status, 200);
  EXPECT_EQ(Get(port, "/api/status").status, 200);
  ASSERT_TRUE(WaitFor([&] { return Get(port, "/frame.jpg").status == 200; }));
  const json auth = json::parse(Get(port, "/api/auth").body, nullptr, false);
  EXPECT_EQ(auth, json({{"token_required", true}, {"can_drive", false}, {"reason", "no_token"}}));
  const json before = State(port);
  ASSERT_EQ(before["mode"], "running");
  const CameraPose camera = frames_->camera();
  const std::pair<int, int> size = frames_->size();

  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  const json hello = Hello(ws);
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["can_drive"], false);
  EXPECT_EQ(hello["reason"], "no_token");
  EXPECT_TRUE(ws.ReadType("state").has_value());
  for (const char* command :
       {R"({"cmd":"pause"})", R"({"cmd":"reset"})", R"({"cmd":"scenario","name":"ideal_push_kq5"})",
        R"({"cmd":"push","link":"link_4","force":[0,0,30],"duration":3})",
        R"({"cmd":"drag","phase":"start","u":0.5,"v":0.5})",
        R"({"cmd":"drag","phase":"move","u":0.6,"v":0.5})", R"({"cmd":"take_control"})",
        R"({"cmd":"twist","linear":[0.1,0,0]})", R"({"cmd":"target","position":[0.5,0,0.4]})",
        R"({"cmd":"camera","azimuth":1.0})", R"({"cmd":"viewport","width":800,"height":600})",
        R"({"cmd":"pick","u":0.5,"v":0.5})", R"({"cmd":"release"})"}) {
    ASSERT_TRUE(ws.SendText(command));
    const json r = Answer(ws);
    EXPECT_EQ(r["type"], "error") << command << ": " << r.dump();
    EXPECT_EQ(r["reason"], "no_token") << command;
    EXPECT_EQ(r["cmd"], json::parse(command)["cmd"]) << command;
    EXPECT_NE(r["message"].get<std::string>().find("view only"), std::string::npos) << r.dump();
  }
  ASSERT_TRUE(WaitSimTime(0.3));
  // The connection still shows: new states and frames come.
  EXPECT_TRUE(ws.ReadType("state").has_value());
  bool frame = false;
  for (int i = 0; i < 200 && !frame; ++i) {
    const auto m = ws.Read();
    ASSERT_TRUE(m.has_value());
    frame = m->opcode == 2 && m->payload.compare(0, 4, "HRF1") == 0;
  }
  EXPECT_TRUE(frame);
  // And the session is as it was.
  const json after = State(port);
  EXPECT_EQ(after["mode"], "running");
  EXPECT_EQ(after["scenario"], before["scenario"]);
  EXPECT_GT(after["sim_time"].get<double>(), before["sim_time"].get<double>());
  EXPECT_EQ(after["push_counters"]["accepted"], 0);
  EXPECT_EQ(after["active_pushes"], 0);
  EXPECT_EQ(after["teleop"]["active"], false);
  EXPECT_EQ(after["teleop"]["owner"], "");
  EXPECT_EQ(after["restarts"], before["restarts"]);
  EXPECT_EQ(frames_->pick_count(), 0);
  EXPECT_DOUBLE_EQ(frames_->camera().azimuth, camera.azimuth);
  EXPECT_EQ(frames_->size(), size);
}

TEST_F(ViewerTokenTest, PostsWithoutOrWithAWrongTokenGet403) {
  const int port = StartServer();
  const std::string push = R"({"link":"link_4","force":[0,0,30],"duration":2})";
  const std::string target = R"({"position":[0.5,0.0,0.4]})";
  const std::string pause = R"({"cmd":"pause"})";
  for (const auto& [path, body] : {std::pair{"/api/push", push}, std::pair{"/api/target", target},
                                   std::pair{"/api/command", pause}}) {
    auto r = Post(port, path, body);
    EXPECT_EQ(r.status, 403) << path;
    json j = json::parse(r.body, nullptr, false);
    EXPECT_EQ(j["reason"], "no_token") << path;
    EXPECT_NE(j["error"].get<std::string>().find("Authorization: token"), std::string::npos);
    r = Post(port, path, body, "Authorization: token wrong-token-0123456789\r\n");
    EXPECT_EQ(r.status, 403) << path;
    j = json::parse(r.body, nullptr, false);
    EXPECT_EQ(j["reason"], "wrong_token") << path;
    EXPECT_EQ(j["error"], "wrong token");
  }
  // Any method but GET and HEAD needs it.
  EXPECT_EQ(testing::RawRequest(port,
                                "DELETE /api/state HTTP/1.1\r\nHost: x\r\nConnection: "
                                "close\r\n\r\n")
                .status,
            403);
  // A wrong cookie is refused and removed.
  const auto r = Post(port, "/api/command", pause,
                      "Cookie: hrisim_token_" + std::to_string(port) + "=wrong-token-00000000\r\n");
  EXPECT_EQ(r.status, 403);
  EXPECT_NE(r.headers.at("set-cookie").find("Max-Age=0"), std::string::npos);
  ASSERT_TRUE(WaitSimTime(0.3));
  const json s = State(port);
  EXPECT_EQ(s["mode"], "running");
  EXPECT_EQ(s["push_counters"]["accepted"], 0);
  EXPECT_EQ(s["teleop"]["active"], false);
}

TEST_F(ViewerTokenTest, WithTheTokenAPostAndASocketCommandAct) {
  const int port = StartServer();
  const std::string header = std::string("Authorization: token ") + kToken + "\r\n";
  // POST /api/command with the header pauses; with "Bearer" it resumes.
  auto r = Post(port, "/api/command", R"({"cmd":"pause"})", header);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(WaitFor([&] { return State(port)["mode"] == "paused"; }));
  r = Post(port, "/api/command", R"({"cmd":"resume"})",
           std::string("Authorization: Bearer ") + kToken + "\r\n");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(WaitFor([&] { return State(port)["mode"] == "running"; }));
  // POST /api/push with ?token= acts.
  r = Post(port, std::string("/api/push?token=") + kToken,
           R"({"link":"link_4","force":[0,0,30],"duration":3})");
  ASSERT_EQ(r.status, 202) << r.body;
  EXPECT_TRUE(WaitFor([&] { return State(port)["active_pushes"] == 1; }));
  EXPECT_EQ(State(port)["push_counters"]["accepted"], 1);

  // A WebSocket with ?token= drives.
  {
    WsClient ws(port, 5.0, 0, std::string("/ws?token=") + kToken);
    ASSERT_TRUE(ws.ok());
    const json hello = Hello(ws);
    EXPECT_EQ(hello["can_drive"], true);
    EXPECT_EQ(hello["token_required"], true);
    ASSERT_TRUE(ws.SendText(R"({"cmd":"pause"})"));
    EXPECT_EQ(Answer(ws)["type"], "result");
    EXPECT_TRUE(WaitFor([&] { return State(port)["mode"] == "paused"; }));
  }
  // The page loaded with ?token= sets the cookie; with it a WebSocket and a POST drive.
  const auto page = Get(port, std::string("/?token=") + kToken);
  ASSERT_EQ(page.status, 200);
  const std::string set_cookie =
      page.headers.count("set-cookie") ? page.headers.at("set-cookie") : "";
  const std::string cookie = "hrisim_token_" + std::to_string(port) + "=" + kToken;
  EXPECT_EQ(set_cookie.rfind(cookie + ";", 0), 0u) << set_cookie;
  EXPECT_NE(set_cookie.find("HttpOnly"), std::string::npos);
  EXPECT_NE(set_cookie.find("SameSite=Strict"), std::string::npos);
  EXPECT_EQ(page.headers.at("referrer-policy"), "no-referrer");
  EXPECT_EQ(Get(port, "/").headers.count("set-cookie"), 0u);  // no token: no cookie
  {
    WsClient ws(port, 5.0, 0, "/ws", "Cookie: " + cookie + "\r\n");
    ASSERT_TRUE(ws.ok());
    EXPECT_EQ(Hello(ws)["can_drive"], true);
    ASSERT_TRUE(ws.SendText(R"({"cmd":"resume"})"));
    EXPECT_EQ(Answer(ws)["type"], "result");
    EXPECT_TRUE(WaitFor([&] { return State(port)["mode"] == "running"; }));
  }
  const json auth =
      json::parse(Get(port, "/api/auth", "Cookie: " + cookie + "\r\n").body, nullptr, false);
  EXPECT_EQ(auth, json({{"token_required", true}, {"can_drive", true}}));
  // Read before the POST: the new session may be in by the time its answer is read.
  ASSERT_TRUE(WaitFor([&] { return SimTime() > 0.1; }));
  const double before_reset = SimTime();
  r = Post(port, "/api/command", R"({"cmd":"reset"})", "Cookie: " + cookie + "\r\n");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(WaitFor([&] { return SimTime() < before_reset; }));
}

// 10 wrong tokens from 127.0.0.2: the next attempt there gets 429 with Retry-After, even with the
// right token, and the address still views; 127.0.0.3 drives meanwhile.
TEST_F(ViewerTokenTest, WrongTokensGet429AfterTheLimitWhileAnotherAddressDrives) {
  const int port = StartServer();
  const std::string pause = R"({"cmd":"pause"})";
  const std::string right = std::string("Authorization: token ") + kToken + "\r\n";
  for (int i = 0; i < 10; ++i) {
    const auto r =
        Post(port, "/api/command", pause,
             "Authorization: token guess-" + std::to_string(1000000000 + i) + "\r\n", "127.0.0.2");
    ASSERT_EQ(r.status, 403) << "attempt " << i + 1 << ": " << r.body;
  }
  auto r = Post(port, "/api/command", pause, right, "127.0.0.2");
  EXPECT_EQ(r.status, 429) << r.body;
  json j = json::parse(r.body, nullptr, false);
  EXPECT_EQ(j["reason"], "rate_limited");
  ASSERT_TRUE(r.headers.count("retry-after"));
  const int retry = std::stoi(r.headers.at("retry-after"));
  EXPECT_GE(retry, 1);
  EXPECT_LE(retry, 60);
  EXPECT_EQ(testing::RawRequest(port,
                                std::string("GET /api/auth?token=") + kToken +
                                    " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
                                "127.0.0.2")
                .status,
            429);
  // It still views.
  EXPECT_EQ(
      testing::RawRequest(port, "GET /api/state HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
                          "127.0.0.2")
          .status,
      200);
  ASSERT_TRUE(WaitSimTime(0.2));
  EXPECT_EQ(State(port)["mode"], "running");  // the refused pause did nothing
  // Another address is not affected: its right token pauses.
  r = Post(port, "/api/command", pause, right, "127.0.0.3");
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(WaitFor([&] { return State(port)["mode"] == "paused"; }));
}

TEST_F(ViewerTokenTest, WithoutATokenOnLoopbackAnyoneDrives) {
  ViewerOptions o = Options();
  o.token = "";
  const int port = StartServer(o);
  const json auth = json::parse(Get(port, "/api/auth").body, nullptr, false);
  EXPECT_EQ(auth, json({{"token_required", false}, {"can_drive", true}}));
  WsClient ws(port);
  ASSERT_TRUE(ws.ok());
  EXPECT_EQ(Hello(ws)["can_drive"], true);
  EXPECT_EQ(Post(port, "/api/command", R"({"cmd":"pause"})").status, 200);
  EXPECT_TRUE(WaitFor([&] { return State(port)["mode"] == "paused"; }));
}

// `hrisim demo`: --no-token beyond loopback, a malformed --token and both together are refused
// (exit 2) naming the option; a demo prints its URL with a random token, or the given one, and
// commands need it.
TEST(ViewerTokenDemo, TheCommandLineChecksAndPrintsTheToken) {
  using hrisim::testing::RunHrisim;
  auto r = RunHrisim("demo --bind 0.0.0.0 --no-token --no-render");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--no-token: allowed only with a loopback --bind"), std::string::npos)
      << r.output;
  r = RunHrisim("demo --bind 192.168.7.7 --no-token --no-render");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = RunHrisim("demo --token short --no-render");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--token: expected 16 to 256 characters"), std::string::npos) << r.output;
  r = RunHrisim("demo --token 'abcdefghijklmnop!' --no-render");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'!' at position 17"), std::string::npos) << r.output;
  r = RunHrisim(std::string("demo --token ") + kToken + " --no-token --no-render");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("excludes"), std::string::npos) << r.output;

  std::set<std::string> tokens;
  for (const std::string given : {"", kToken}) {
    std::vector<std::string> extra = {"ideal_tracking", "--no-render"};
    if (!given.empty()) extra.insert(extra.end(), {"--token", given});
    fault::Demo demo(97, extra);
    ASSERT_TRUE(demo.started()) << demo.Output();
    const std::string output = demo.Output();
    const std::string prefix =
        "viewer: http://127.0.0.1:" + std::to_string(demo.port()) + "/?token=";
    const std::size_t at = output.find(prefix);
    ASSERT_NE(at, std::string::npos) << output;
    const std::string token = output.substr(
        at + prefix.size(), output.find(' ', at + prefix.size()) - at - prefix.size());
    if (given.empty()) {
      EXPECT_EQ(token.size(), 48u) << token;
      EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos) << token;
    } else {
      EXPECT_EQ(token, given);
    }
    tokens.insert(token);
    EXPECT_EQ(Post(demo.port(), "/api/command", R"({"cmd":"pause"})").status, 403);
    EXPECT_EQ(Post(demo.port(), "/api/command", R"({"cmd":"pause"})",
                   "Authorization: token " + token + "\r\n")
                  .status,
              200);
    EXPECT_EQ(demo.Stop(), 0);
  }
  EXPECT_EQ(tokens.size(), 2u);
}

}  // namespace
}  // namespace hrisim::net
