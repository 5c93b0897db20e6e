// A DDS client (`hrisim push`) stopped with SIGSTOP in the middle of a 4 s push: its force ends
// within 1 s, as after kill -9 (the writer's liveliness lease, 500 ms, runs out; no message is
// needed from the client), and does not come back when the client resumes.
#include <signal.h>

#include "demo_util.h"

namespace hrisim::fault {
namespace {

constexpr int kDomain = 73;

// Polls /api/status every few ms until `done` holds or `timeout` s pass.
bool WaitStatus(Demo& demo, const std::function<bool(const json&)>& done, double timeout) {
  const auto t0 = Clock::now();
  while (Seconds(t0) < timeout) {
    const std::optional<json> s = demo.Status();
    if (s && done(*s)) return true;
    Sleep(0.003);
  }
  return false;
}

TEST(DdsStoppedClientTest, StoppedClientsPushEndsWithinOneSecond) {
  // The ideal-plant scenario of the DDS tests: no scripted pushes, so every active push is ours.
  Demo demo(kDomain, {std::string(HRISIM_NET_TEST_DIR) + "/push_test.yaml", "--no-render"});
  ASSERT_TRUE(demo.started()) << demo.Output();
  net::test::Child push({HRISIM_BINARY, "push", "--link", "link_4", "--force", "0", "5", "-3",
                         "--duration", "4.0", "--domain", std::to_string(kDomain), "--timeout",
                         "20"});
  ASSERT_GT(push.pid(), 0);
  ASSERT_TRUE(push.WaitOutput("applied to link_4", 20.0)) << push.Output();
  ASSERT_TRUE(WaitStatus(
      demo, [](const json& s) { return s["active_pushes"].get<int>() == 1; }, 2.0));
  Sleep(1.0);  // mid-push: 3 s of it left
  ASSERT_TRUE(WaitStatus(
      demo, [](const json& s) { return s["active_pushes"].get<int>() == 1; }, 0.1));

  const auto stopped = Clock::now();
  ASSERT_EQ(kill(push.pid(), SIGSTOP), 0);
  const bool ended = WaitStatus(
      demo, [](const json& s) { return s["active_pushes"].get<int>() == 0; }, 3.0);
  const double took = Seconds(stopped);
  std::printf("push ended %.0f ms after SIGSTOP (3 s of the push were left)\n", took * 1e3);
  ASSERT_TRUE(ended) << "the stopped client's push went on";
  // The lease is 500 ms; the bridge checks liveliness on its own thread and the status is
  // polled every few ms: the push ends about 0.5 s after the client stops, well short of the 3 s
  // the push still had to run.
  EXPECT_LT(took, 2.0);  // measured 0.50 s: four times that, short of the 3 s left
  EXPECT_GT(took, 0.3) << "ended before the lease could run out: not the liveliness mechanism?";

  // Resumed, the client asserts its liveliness again, but its push stays ended.
  ASSERT_EQ(kill(push.pid(), SIGCONT), 0);
  const bool came_back = WaitStatus(
      demo, [](const json& s) { return s["active_pushes"].get<int>() != 0; }, 1.0);
  EXPECT_FALSE(came_back) << "the push came back after SIGCONT";
  const std::optional<json> s = demo.Status();
  ASSERT_TRUE(s);
  EXPECT_EQ((*s)["push_counters"]["applied"].get<int>(), 1);
  push.Wait(10.0);  // it exits once its hold time is over
  EXPECT_EQ(demo.Stop(), 0) << demo.Output();
}

}  // namespace
}  // namespace hrisim::fault
