// LiveSession under load: 1000 scenario changes and resets (300 under AddressSanitizer) from the
// main thread while four threads push (valid and invalid pushes, ends of clients), pick (the
// shared model's kinematics against the snapshot's poses), read snapshots and lateness, and stream
// short wrench samples. Checks what each thread can see for itself: verdicts match the pushes'
// validity, snapshots are whole and in order, the model is never dangling, and once every client
// has ended no force is left. Run under ASan and TSan by the sanitizer scripts.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/control/robot_model.h"
#include "hrisim/hri/simulation/live_session.h"

namespace hrisim::hri {
namespace {

// Under AddressSanitizer (the CI's sanitizer run) 300 changes: a build there is about 40 times
// slower than in Release, and the same interleavings repeat; ThreadSanitizer and Release make 1000.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kChanges = 300;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr int kChanges = 300;
#else
constexpr int kChanges = 1000;
#endif
#else
constexpr int kChanges = 1000;
#endif

// A shipped scenario cut to 0.25 s: building its Session plans the joint reference over the whole
// duration, and every build must fit a sanitizer run.
Scenario Load(const std::string& name) {
  Scenario scenario = LoadScenarioFile(ResolveAssetPath("scenarios/" + name + ".yaml"));
  scenario.duration = 0.25;
  // Only the test's own pushes: the scripted ones (from 1 s on) would outlive every client when a
  // session runs that long before the end of the test.
  scenario.pushes.clear();
  return scenario;
}

void Pause(int microseconds) {
  std::this_thread::sleep_for(std::chrono::microseconds(microseconds));
}

TEST(LiveSessionStress, ThousandChangesAndResetsUnderFourThreads) {
  const std::vector<Scenario> scenarios = {Load("ideal_tracking"), Load("ideal_push_kq5"),
                                           Load("ideal_push_kq0")};
  LiveSession live(scenarios[0]);
  live.Start(/*realtime=*/false);  // free-running: as many ticks between the inputs as it can
  std::atomic<bool> stop{false};
  std::atomic<int> failures{0};  // counted here, reported by the main thread
  auto fail = [&failures](const char* what) {
    if (failures.fetch_add(1) < 10) std::fprintf(stderr, "stress failure: %s\n", what);
  };

  std::atomic<long> valid_submitted{0}, invalid_submitted{0}, accepted{0};
  std::thread pusher([&] {
    long i = 0;
    while (!stop) {
      Push push;
      push.link = (i % 2) ? "link_4" : "tool";
      push.force = Eigen::Vector3d(0.0, 4.0, 1.0);
      push.duration = 0.05;
      push.start = -1.0;
      push.client_id = "pusher/" + std::to_string(i % 4);
      push.source = PushSource::kLocal;
      const bool invalid = i % 5 == 0;
      if (invalid) push.force.x() = std::nan("");
      const SubmitResult r = live.SubmitPush(push);
      if (invalid) {
        ++invalid_submitted;
        if (r.verdict != PushVerdict::kNonFinite) fail("a non-finite push was not refused as such");
      } else {
        ++valid_submitted;
        accepted += r.verdict == PushVerdict::kAccepted;
        if (r.verdict != PushVerdict::kAccepted && r.verdict != PushVerdict::kRateLimited &&
            r.verdict != PushVerdict::kBusy) {
          fail("a valid push got a verdict other than accepted, rate limited or busy");
        }
      }
      if (i % 50 == 49) live.EndClient("pusher/" + std::to_string(i % 4));
      ++i;
      Pause(200);
    }
  });

  std::atomic<long> picks{0};
  std::thread picker([&] {
    control::ModelData data;
    while (!stop) {
      const std::shared_ptr<const control::RobotModel> model = live.model();
      const std::shared_ptr<const Snapshot> s = live.Latest();
      if (!model || !s) {
        fail("no model or no snapshot");
        continue;
      }
      if (model->joints()[3].link_name != "link_4") fail("the shared model is not whole");
      // Every scenario here has the same robot: the model's kinematics at the snapshot's q gives
      // the snapshot's tool pose, unless the snapshot is torn.
      control::ForwardKinematics(*model, data, s->q);
      if ((data.tip_pose_world.translation() - s->tool_pose.translation()).norm() > 1e-9) {
        fail("a snapshot's tool pose does not match its joint angles");
      }
      ++picks;
      Pause(300);
    }
  });

  std::atomic<long> reads{0};
  std::thread reader([&] {
    std::uint64_t last_sequence = 0;
    while (!stop) {
      const std::shared_ptr<const Snapshot> s = live.Latest();
      if (!s || !s->q.allFinite() || !s->tau.allFinite())
        fail("a snapshot is missing or not finite");
      if (s && s->sequence < last_sequence) fail("snapshots went back in sequence");
      if (s) last_sequence = s->sequence;
      if (s && s->scene == nullptr) fail("a snapshot without its scene");
      const LatenessStats l = live.lateness();
      if (l.max < 0.0) fail("negative lateness maximum");
      if (live.renderer_status().empty()) fail("an empty renderer status");
      ++reads;
      Pause(100);
    }
  });

  std::atomic<long> samples{0};
  std::thread streamer([&] {
    long i = 0;
    while (!stop) {
      Push sample;  // a wrench stream's sample: held for 100 ms, replaced by the next
      sample.link = "link_" + std::to_string(1 + i % 7);
      sample.force = Eigen::Vector3d(1.0, 0.0, 0.0);
      sample.duration = 0.1;
      sample.start = -1.0;
      sample.client_id = "wrench";
      sample.source = PushSource::kDds;
      live.EndClient("wrench");
      live.SubmitPush(sample);
      if (i % 200 == 100) live.SetRendererStatus(i % 400 == 100 ? "ok" : "off");
      ++samples;
      ++i;
      Pause(500);
    }
  });

  int resets = 0, changes = 0;
  std::string last = scenarios[0].name;  // the scenario of the last session handed over
  const auto started = std::chrono::steady_clock::now();
  for (int i = 0; i < kChanges; ++i) {
    if (i % 3 == 0) {
      live.Reset();
      ++resets;
    } else {
      const Scenario& next = scenarios[static_cast<std::size_t>(i) % scenarios.size()];
      live.ChangeScenario(next);
      last = next.name;
      ++changes;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  // The last one handed over runs, and runs on.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (live.Latest()->scenario != last && std::chrono::steady_clock::now() < deadline)
    Pause(1000);
  EXPECT_EQ(live.Latest()->scenario, last);

  stop = true;
  pusher.join();
  picker.join();
  reader.join();
  streamer.join();
  for (int c = 0; c < 4; ++c) live.EndClient("pusher/" + std::to_string(c));
  live.EndClient("wrench");
  // Every client has ended: within a few ticks no push acts (pushes last 0.1 s at most here).
  const double t0 = live.Latest()->sim_time;
  while (live.Latest()->sim_time < t0 + 0.2 && std::chrono::steady_clock::now() < deadline) {
    Pause(1000);
  }
  EXPECT_TRUE(live.Latest()->pushes.empty()) << live.Latest()->pushes.size() << " pushes left";
  EXPECT_GE(live.Latest()->sim_time, t0 + 0.2);
  live.Stop();

  std::printf(
      "%d resets and %d scenario changes; %ld valid pushes (%ld accepted), %ld invalid, %ld wrench "
      "samples, %ld picks, %ld snapshot reads in %.1f s; sim time of the last session %.3f s\n",
      resets, changes, valid_submitted.load(), accepted.load(), invalid_submitted.load(),
      samples.load(), picks.load(), reads.load(), seconds, live.Latest()->sim_time);
  EXPECT_EQ(failures.load(), 0);
  EXPECT_GT(accepted.load(), 0);
  EXPECT_GT(invalid_submitted.load(), 0);
  EXPECT_GT(picks.load(), 0);
  EXPECT_GT(reads.load(), 0);
}

}  // namespace
}  // namespace hrisim::hri
