// LiveSession's scenario changes and resets: the new session is built on the caller's thread and
// swapped in at a tick boundary; a bad scenario leaves the running one; the model a caller holds
// outlives the session it came from; and 21 changes from two threads while others push and
// read snapshots end in a consistent state.
#include "hrisim/hri/simulation/live_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "reflex_scenario.h"

namespace hrisim::hri {
namespace {

// A shipped scenario cut to 2 s: a session runs on past its duration (holding the last reference),
// and building one plans its whole reference, which under the sanitizers takes seconds per
// simulated 14 s.
Scenario Load(const std::string& name) {
  Scenario scenario = LoadScenarioFile(ResolveAssetPath("scenarios/" + name + ".yaml"));
  scenario.duration = 2.0;
  return scenario;
}

// Polls `done` every 5 ms for up to `timeout` s.
template <typename F>
bool WaitFor(F done, double timeout) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

TEST(LiveSession, TheFirstSnapshotIsTheStateAtTimeZero) {
  const LiveSession live(Load("ideal_tracking"));  // not started: no tick has run
  const std::shared_ptr<const Snapshot> s = live.Latest();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->sim_time, 0.0);
  EXPECT_TRUE(s->q.allFinite() && s->dq.allFinite() && s->q_d.allFinite() && s->tau.allFinite() &&
              s->gamma.allFinite() && s->tau_ext.allFinite());
  EXPECT_EQ(s->dq, control::Vector7::Zero());  // at rest
  EXPECT_NEAR(s->joint_error_norm, (s->q_d - s->q).norm(), 1e-12);
  // ideal_tracking starts on its planned pose, and q_d(0) is initial_q (the IK starts there).
  EXPECT_LT(s->joint_error_norm, 1e-12);
  EXPECT_LT(s->position_error, 1e-12);
}

// The restarts of a looping session, as the sim thread saw them: the sim time of the last tick
// before each (the time drops back to 0 at a restart), and the wall clock from the first tick at
// or past the end and hold to the restart's first tick.
struct RestartTrace {
  static constexpr int kCapacity = 16;
  std::array<double, kCapacity> before{};   // s of sim time
  std::array<double, kCapacity> latency{};  // s of wall time
  std::atomic<int> count{0};
  double previous = -1.0, due_wall = -1.0;

  void Attach(LiveSession& live, double end_and_hold) {
    live.AddTickObserver([this, end_and_hold](const Session& s) {
      const double t = s.last().t;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
              .count();
      const int i = count.load(std::memory_order_relaxed);
      if (t < previous && i < kCapacity) {
        before[i] = previous;
        latency[i] = due_wall >= 0.0 ? wall - due_wall : -1.0;
        count.store(i + 1, std::memory_order_release);
        due_wall = -1.0;
      }
      if (due_wall < 0.0 && t >= end_and_hold - 1e-9) due_wall = wall;
      previous = t;
    });
  }
};

TEST(LiveSession, ALoopingSessionRestartsAfterItsEndAndHolds) {
  Scenario scenario = Load("ideal_tracking");
  scenario.duration = 0.5;
  LiveSession live(scenario);
  const double hold = 0.3;
  RestartTrace trace;
  trace.Attach(live, scenario.duration + hold);
  live.SetLoop(true, hold);
  live.Start(/*realtime=*/true);
  // Finished after 0.5 s; it holds to 0.8 s and then starts again from t = 0.
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->finished; }, 10.0));
  const std::shared_ptr<const Snapshot> finished = live.Latest();
  EXPECT_TRUE(finished->loop);
  EXPECT_EQ(finished->restarts, 0u);
  EXPECT_EQ(finished->duration, 0.5);
  EXPECT_GE(finished->sim_time, 0.5);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->restarts >= 1; }, 10.0));
  const std::shared_ptr<const Snapshot> restarted = live.Latest();
  EXPECT_LT(restarted->sim_time, 0.5);
  EXPECT_FALSE(restarted->finished);
  EXPECT_EQ(restarted->scenario, scenario.name);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->restarts >= 2; }, 10.0));
  // One restart per end, each after the end and the hold: every run reached 0.8 s of sim time
  // before the next began (a second restart for one end would cut a run short of it).
  ASSERT_TRUE(WaitFor([&] { return trace.count.load() >= 2; }, 10.0));
  const int seen = trace.count.load(std::memory_order_acquire);
  double slowest = 0.0;  // s of wall time from a restart being due to its first tick
  for (int i = 0; i < seen; ++i) {
    std::printf("restart %d after the tick at %.3f s, %.1f ms after it was due\n", i + 1,
                trace.before[i], 1e3 * trace.latency[i]);
    EXPECT_GE(trace.before[i], scenario.duration + hold - 1e-9) << "restart " << i + 1;
    slowest = std::max(slowest, trace.latency[i]);
  }
  EXPECT_EQ(live.Latest()->restarts, static_cast<std::uint64_t>(seen));
  // Paused in its hold, it holds: the hold is sim time, which stands still while paused. The window
  // is therefore the wall clock's: ten times the slowest restart above (and at least ten of the
  // loop thread's 20 ms looks).
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->finished; }, 10.0));
  live.SetPaused(true);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->mode == SessionMode::kPaused; }, 5.0));
  const std::uint64_t paused_restarts = live.Latest()->restarts;
  std::this_thread::sleep_for(std::chrono::duration<double>(std::max(10.0 * slowest, 0.2)));
  EXPECT_EQ(live.Latest()->restarts, paused_restarts);
  EXPECT_TRUE(live.Latest()->finished);
  live.Stop();
}

// Stopped by a reflex, a looping session is never restarted, though its sim time runs on past the
// end and the hold: over 1 s of sim time beyond them (50 of the loop thread's looks).
TEST(LiveSession, AReflexStoppedSessionIsNotRestarted) {
  Scenario scenario = hrisim::testing::WithJointSpeedOverrun(Load("ideal_tracking"));
  scenario.duration = 0.5;  // the reflex trips at about 0.26 s
  LiveSession live(scenario);
  live.SetLoop(true, 0.3);
  live.Start(/*realtime=*/true);
  ASSERT_TRUE(WaitFor(
      [&] {
        const std::shared_ptr<const Snapshot> s = live.Latest();
        return s->sim_time >= 0.8 + 1.0 || s->restarts > 0;
      },
      18.0));
  const std::shared_ptr<const Snapshot> s = live.Latest();
  EXPECT_EQ(s->restarts, 0u);
  EXPECT_GE(s->sim_time, 0.8 + 1.0);
  EXPECT_EQ(s->mode, SessionMode::kReflex);
  EXPECT_TRUE(s->finished);
  live.Stop();
}

// The default hold, the demo's (README: "2 s later the demo starts it again"): a scenario that
// ends at 0.3 s restarts after its tick at 2.3 s of sim time, no sooner, and before 3.3 s (a hold
// of 3 s would not have restarted it by then; the loop thread looks every 20 ms).
TEST(LiveSession, ByDefaultALoopRestartsTwoSecondsAfterTheEnd) {
  Scenario scenario = Load("ideal_tracking");
  scenario.duration = 0.3;
  LiveSession live(scenario);
  RestartTrace trace;
  trace.Attach(live, scenario.duration + 2.0);
  live.SetLoop(true);
  live.Start(/*realtime=*/true);
  // 2.3 s of sim time, paced to the wall clock: waited for up to ten times as long.
  ASSERT_TRUE(WaitFor([&] { return trace.count.load() >= 1; }, 23.0));
  std::printf("restarted after the tick at %.3f s, %.1f ms after it was due\n", trace.before[0],
              1e3 * trace.latency[0]);
  EXPECT_GE(trace.before[0], scenario.duration + 2.0 - 1e-9);
  EXPECT_LT(trace.before[0], scenario.duration + 3.0);
  EXPECT_EQ(live.Latest()->restarts, 1u);
  live.Stop();
}

TEST(LiveSession, WithoutLoopAFinishedSessionHoldsItsLastReference) {
  Scenario scenario = Load("ideal_tracking");
  scenario.duration = 0.3;
  LiveSession live(scenario);
  live.Start(/*realtime=*/false);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time > 1.5; }, 20.0));
  const std::shared_ptr<const Snapshot> s = live.Latest();
  EXPECT_TRUE(s->finished);
  EXPECT_FALSE(s->loop);
  EXPECT_EQ(s->restarts, 0u);
  live.Stop();
}

TEST(LiveSession, ChangesAndResetsSwapInWhileTheModelAHolderKeepsStays) {
  LiveSession live(Load("ideal_tracking"));
  // Paced to the wall clock, so that after the reset the sim time stays below `before` (0.5 s or
  // more) for about 0.5 s whatever the load; a free-running session could pass it between polls.
  live.Start(/*realtime=*/true);
  const std::shared_ptr<const control::RobotModel> held = live.model();
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time > 0.5; }, 10.0));

  // A bad scenario throws on the caller's thread and the running one goes on.
  Scenario bad = Load("ideal_push_kq5");
  bad.robot.urdf = "/nonexistent.urdf";
  EXPECT_THROW(live.ChangeScenario(bad), ScenarioError);
  EXPECT_EQ(live.Latest()->scenario, "ideal_tracking");

  live.ChangeScenario(Load("ideal_push_kq5"));
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->scenario == "ideal_push_kq5"; }, 10.0));
  // The model taken before the change is still whole (the old session is gone).
  EXPECT_EQ(held->joints()[3].link_name, "link_4");
  EXPECT_GT(held->drive_inertias().minCoeff(), 0.1);

  // The new session's time starts at 0: let it run 0.5 s, then reset it.
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time > 0.5; }, 10.0));
  const double before = live.Latest()->sim_time;
  live.Reset();
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time < before; }, 10.0));
  EXPECT_EQ(live.Latest()->scenario, "ideal_push_kq5");
  live.Stop();
}

// The run's push counts sum every session: one accepted and applied push and one rejected push
// in each of three sessions (the first, after a reset, after a scenario change).
TEST(LiveSession, TheRunsPushCountsSumEverySession) {
  LiveSession live(Load("ideal_tracking"));
  live.Start(/*realtime=*/false);
  Push push;
  push.link = "link_4";
  push.force = Eigen::Vector3d(0.0, 5.0, 0.0);
  push.duration = 0.1;
  push.start = -1.0;
  push.client_id = "local-a";
  Push bad = push;
  bad.link = "link_9";
  for (int session = 0; session < 3; ++session) {
    if (session == 1) live.Reset();
    if (session == 2) live.ChangeScenario(Load("ideal_push_kq5"));
    ASSERT_TRUE(WaitFor(
        [&] { return live.Latest()->segment == static_cast<std::uint64_t>(session); }, 30.0));
    ASSERT_EQ(live.SubmitPush(push).verdict, PushVerdict::kAccepted);
    ASSERT_EQ(live.SubmitPush(bad).verdict, PushVerdict::kUnknownLink);
    // Until the session has taken this push in: its count of accepted pushes holds it (and the
    // scripted ones, counted when the session is built). A push admitted but still queued when the
    // session stops is not counted, and ideal_push_kq5's own push, applied at 1 s, could meet the
    // wait for an applied push first.
    const std::uint64_t own = session == 2 ? Load("ideal_push_kq5").pushes.size() : 0;
    ASSERT_TRUE(WaitFor(
        [&] {
          const auto s = live.Latest();
          return s->segment == static_cast<std::uint64_t>(session) &&
                 s->push_counters.accepted >= 1 + own && s->push_counters.applied >= 1;
        },
        30.0));
  }
  const std::uint64_t scripted = Load("ideal_push_kq5").pushes.size();
  live.Stop();
  const PushCounters totals = live.run_push_counters();
  EXPECT_EQ(totals.accepted, 3u + scripted);
  EXPECT_EQ(totals.rejected_total(), 3u);
  EXPECT_EQ(totals.rejected[static_cast<int>(PushVerdict::kUnknownLink)], 3u);
  EXPECT_GE(totals.applied, 3u);
}

TEST(LiveSession, ManyChangesFromSeveralThreadsEndConsistent) {
  LiveSession live(Load("ideal_tracking"));
  live.Start(/*realtime=*/false);
  const std::vector<Scenario> scenarios = {Load("ideal_tracking"), Load("ideal_push_kq5"),
                                           Load("ideal_push_kq0")};
  std::atomic<bool> stop{false};
  std::atomic<long> snapshots{0}, pushes{0};
  std::thread reader([&] {
    while (!stop) {
      const auto s = live.Latest();
      ASSERT_TRUE(s && s->q.allFinite());
      const auto model = live.model();
      ASSERT_EQ(model->joints()[6].link_name, "link_7");
      ++snapshots;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  });
  std::thread pusher([&] {
    Push push;
    push.link = "link_4";
    push.force = Eigen::Vector3d(0.0, 3.0, 0.0);
    push.duration = 0.05;
    push.start = -1.0;
    push.client_id = "stress";
    push.source = PushSource::kLocal;
    while (!stop) {
      live.SubmitPush(push);
      ++pushes;
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  std::vector<std::thread> changers;
  for (int t = 0; t < 2; ++t) {
    changers.emplace_back([&, t] {
      for (int i = 0; i < 10; ++i) {
        if ((i + t) % 3 == 0) {
          live.Reset();
        } else {
          live.ChangeScenario(scenarios[(i + t) % scenarios.size()]);
        }
      }
    });
  }
  for (std::thread& c : changers) c.join();
  live.ChangeScenario(scenarios[2]);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->scenario == "ideal_push_kq0"; }, 10.0));
  const double t0 = live.Latest()->sim_time;
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time > t0 + 0.1; }, 10.0));  // it runs on
  stop = true;
  reader.join();
  pusher.join();
  live.Stop();
  std::printf("20 changes and resets from 2 threads: %ld snapshots read, %ld pushes submitted\n",
              snapshots.load(), pushes.load());
  EXPECT_GT(snapshots.load(), 0);
  EXPECT_TRUE(live.Latest()->q.allFinite());
}

}  // namespace
}  // namespace hrisim::hri
