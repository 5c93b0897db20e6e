// A DDS client (`hrisim push`) stopped with SIGSTOP as soon as its 5 s push acts: its force ends
// once the writer's liveliness lease (500 ms) runs out, as after kill -9 (no message is needed from
// the client), and does not come back when the client resumes.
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

// `hrisim push` asserts its liveliness every 0.1 s, so the lease runs out 0.4 to 0.5 s after the
// stop: the push ends no sooner than that (on the wall clock, which a late observation only adds
// to), and in sim time before its own end, 4.9 s after it was applied (the client is stopped as
// soon as the push acts): only the lease can have ended it. Resumed, the client cannot bring it
// back: no push acts until the sim time passes the push's own end.
TEST(DdsStoppedClientTest, AStoppedClientsPushEndsWhenItsLeaseRunsOut) {
  // The ideal-plant scenario of the DDS tests: no scripted pushes, so every active push is ours.
  Demo demo(kDomain, {std::string(HRISIM_NET_TEST_DIR) + "/push_test.yaml", "--no-render"});
  ASSERT_TRUE(demo.started()) << demo.Output();
  net::test::Child push({HRISIM_BINARY, "push", "--link", "link_4", "--force", "0", "5", "-3",
                         "--duration", "5.0", "--domain", std::to_string(kDomain), "--timeout",
                         "20"});
  ASSERT_GT(push.pid(), 0);
  ASSERT_TRUE(push.WaitOutput("holding it for", 20.0)) << push.Output();
  const std::string out = push.Output();
  const double applied = std::stod(out.substr(out.find("at sim time ") + 12));
  ASSERT_TRUE(WaitStatus(
      demo, [](const json& s) { return s["active_pushes"].get<int>() == 1; }, 20.0));

  const auto stopped = Clock::now();
  ASSERT_EQ(kill(push.pid(), SIGSTOP), 0);
  double ended_sim = -1.0;
  const bool ended = WaitStatus(
      demo,
      [&](const json& s) {
        ended_sim = s["sim_time"].get<double>();  // at or after the tick that ended it
        return s["active_pushes"].get<int>() == 0;
      },
      49.0);
  const double took = Seconds(stopped);
  std::printf(
      "push ended %.0f ms after SIGSTOP, seen at sim time %.3f s (applied at %.3f s, so "
      "%.2f s of it were left)\n",
      took * 1e3, ended_sim, applied, applied + 5.0 - ended_sim);
  ASSERT_TRUE(ended) << "the stopped client's push went on";
  EXPECT_GT(took, 0.4 - 0.05) << "ended before the lease could run out: not the liveliness?";
  EXPECT_LT(ended_sim, applied + 4.9) << "its own end, not the lease, ended it";

  // Resumed, the client asserts its liveliness again, but its push stays ended, up to the sim
  // time at which it would have ended by itself.
  ASSERT_EQ(kill(push.pid(), SIGCONT), 0);
  double last_sim = 0.0;
  const bool decided = WaitStatus(
      demo,
      [&](const json& s) {
        last_sim = s["sim_time"].get<double>();
        return s["active_pushes"].get<int>() != 0 || last_sim > applied + 5.0;
      },
      60.0);
  ASSERT_TRUE(decided) << "no status past the push's own end";
  EXPECT_GT(last_sim, applied + 5.0) << "the push came back after SIGCONT";
  const std::optional<json> s = demo.Status();
  ASSERT_TRUE(s);
  EXPECT_EQ((*s)["active_pushes"].get<int>(), 0);
  EXPECT_EQ((*s)["push_counters"]["applied"].get<int>(), 1);
  push.Wait(20.0);  // it exits once its hold time is over
  EXPECT_EQ(demo.Stop(), 0) << demo.Output();
}

}  // namespace
}  // namespace hrisim::fault
