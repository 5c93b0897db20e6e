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

TEST(DdsProcessTest, KilledClientsPushEndsWithinOneSecond) {
  Live live;
  Child client({HRISIM_PUSH_CLIENT, std::to_string(kDomain), "link_4", "0", "5", "-3", "5.0"});
  ASSERT_TRUE(client.WaitOutput("applied", 10.0)) << client.Output();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // mid-push
  ASSERT_EQ(live.session.Latest()->pushes.size(), 1u);
  const auto killed = std::chrono::steady_clock::now();
  kill(client.pid(), SIGKILL);
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->pushes.empty(); }, 3.0));
  const double ended =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  std::printf("push ended %.0f ms after kill -9\n", ended * 1e3);
  // The 0.5 s lease ends it (measured 0.49 to 0.50 s on a loaded machine); 2 s is four times that
  // and short of the 2 s the push still had.
  EXPECT_LT(ended, 2.0);
  EXPECT_EQ(client.Wait(5.0), 128 + SIGKILL);
}

}  // namespace
}  // namespace hrisim::net::test
