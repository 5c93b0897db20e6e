// Pushes from other processes (domain 62): `hrisim push`, and a client killed with SIGKILL in the
// middle of a 5 s push.
#include <numbers>

#include "net_test_util.h"
#include "process_util.h"

namespace hrisim::net::test {
namespace {

constexpr int kDomain = 62;

struct Live {
  hri::Scenario scenario = TestScenario();
  hri::LiveSession session{scenario};
  TickWatch watch;
  std::unique_ptr<DdsBridge> bridge;
  Live() {
    watch.Attach(session, scenario);
    bridge = std::make_unique<DdsBridge>(session, DdsOptions{kDomain, 100.0, 20.0, ""});
    session.Start(true);
  }
  ~Live() {
    session.Stop();
    bridge.reset();
  }
};

TEST(DdsProcessTest, HrisimPushMovesTheElbowWithinBounds) {
  Live live;
  const auto start = std::chrono::steady_clock::now();
  Child push({HRISIM_BINARY, "push", "--link", "link_4", "--force", "3", "3", "-3", "--duration",
              "1.0", "--domain", std::to_string(kDomain), "--timeout", "10"});
  ASSERT_GT(push.pid(), 0);
  const int code = push.Wait(20.0);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(code, 0) << push.Output();
  EXPECT_NE(push.Output().find("applied to link_4"), std::string::npos) << push.Output();
  EXPECT_GE(took, 1.0) << "hrisim push returns after holding its push";
  EXPECT_EQ(live.session.Latest()->push_counters.applied, 1u);
  EXPECT_GT(live.watch.max_elbow_move.load(), 0.01) << "the elbow did not move";
  EXPECT_LT(live.watch.max_position_error.load(), *live.scenario.expect.max_position_error);
  EXPECT_LT(live.watch.max_orientation_error.load(),
            *live.scenario.expect.max_orientation_error_deg * std::numbers::pi / 180.0);
}

TEST(DdsProcessTest, HrisimPushTimesOutWithoutSimulator) {
  Child push({HRISIM_BINARY, "push", "--link", "link_4", "--force", "0", "0", "1", "--domain",
              std::to_string(kDomain + 100), "--timeout", "0.5"});
  EXPECT_EQ(push.Wait(10.0), 1) << push.Output();
}

TEST(DdsProcessTest, HrisimPushRejectsBadArguments) {
  const std::vector<std::vector<std::string>> cases = {
      {"--link", "link_4", "--force", "0", "x", "1"},
      {"--link", "link_4", "--force", "0", "1"},
      {"--link", "link_4", "--force", "0", "0", "1", "--duration", "9"},
      {"--link", "link_4", "--force", "0", "0", "1", "--point", "1", "0", "0"},
      {"--link", "link_4", "--force", "0", "0", "nan"},
      {"--link", "link_4", "--force", "0", "0", "1", "--domain", "500"},
  };
  const std::vector<std::string> names = {"--force", "--force", "--duration",
                                          "--point", "--force", "--domain"};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    std::vector<std::string> argv = {HRISIM_BINARY, "push"};
    argv.insert(argv.end(), cases[i].begin(), cases[i].end());
    Child push(argv);
    EXPECT_EQ(push.Wait(10.0), 2) << push.Output();
    EXPECT_NE(push.Output().find(names[i]), std::string::npos) << push.Output();
  }
}

// README ("DDS and ROS 2"): `hrisim push` and the test's client write with a 500 ms liveliness
// lease, so a `kill -9` ends their push 0.5 s after their last liveliness assertion. The client
// asserts every 20 ms; it is killed as soon as its 5 s push is in force. The push ends no sooner
// than the lease allows (0.5 s less one assertion period after the kill, on the wall clock: a late
// observation only adds to it) and, in sim time, before its own end: 4.9 s after it was applied,
// ten times the lease, so that only the lease can have ended it.
TEST(DdsProcessTest, AKilledClientsPushEndsWhenItsLeaseRunsOut) {
  Live live;
  Child client({HRISIM_PUSH_CLIENT, std::to_string(kDomain), "link_4", "0", "5", "-3", "5.0"});
  ASSERT_TRUE(client.WaitOutput("applied at sim time ", 10.0)) << client.Output();
  const std::string out = client.Output();
  const double applied = std::stod(out.substr(out.find("at sim time ") + 12));
  ASSERT_EQ(live.session.Latest()->pushes.size(), 1u);
  const double killed_sim = live.session.Latest()->sim_time;
  const double killed_wall = SteadySeconds();
  kill(client.pid(), SIGKILL);
  ASSERT_TRUE(WaitFor([&] { return live.watch.last_push_end.load() >= 0.0; }, 49.0));
  const double ended_sim = live.watch.last_push_end.load();
  const double ended_wall = live.watch.last_push_end_wall.load() - killed_wall;
  std::printf(
      "push ended %.0f ms of sim time (%.0f ms of wall time) after kill -9; %.2f s of its "
      "5 s were left\n",
      1e3 * (ended_sim - killed_sim), 1e3 * ended_wall, applied + 5.0 - ended_sim);
  EXPECT_GE(ended_wall, 0.5 - 0.02);  // the lease, from the last assertion before the kill
  EXPECT_LT(ended_sim, applied + 4.9);
  EXPECT_TRUE(live.session.Latest()->pushes.empty());
  EXPECT_EQ(client.Wait(5.0), 128 + SIGKILL);
}

}  // namespace
}  // namespace hrisim::net::test
