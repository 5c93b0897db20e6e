// LiveSession under load: 1000 scenario changes and resets (300 under AddressSanitizer) from the
// main thread while four threads push (valid and invalid pushes, ends of clients), pick (the
// shared model's kinematics against the snapshot's poses), read snapshots and lateness, and stream
// short wrench samples. Checks what each thread can see for itself: verdicts match the pushes'
// validity, snapshots are whole and in order, the model is never dangling, and once every client
// has ended no force is left. Run under ASan and TSan by the sanitizer scripts.
//
// And the sim thread's heap traffic (counting_allocator.cpp counts the allocations and frees of
// the sim thread only): none in the ticks after a warm-up, while pushes, wrench samples and
// teleoperation targets flow in and readers hold snapshots as the DDS publisher, the viewer and
// the renderer do, on the ideal plant and on Bullet, paced and free-running; and no free on the
// sim thread when sessions are swapped in.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "counting_allocator.h"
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

// The counter itself: a counted thread's operator new, malloc, delete and free are counted, another
// thread's meanwhile are not (so the zeros below are the sim thread's own).
TEST(CountingAllocator, CountsTheCountedThreadsAllocationsAndFreesOnly) {
  // Each pointer escapes (an empty asm that may read it), so that the compiler keeps every call.
  const auto keep = [](void* p) { asm volatile("" : : "g"(p) : "memory"); };
  test::ResetAllocationCounts();
  test::CountOnThisThread(true);
  auto* boxed = new std::vector<double>(1000, 1.0);  // two: the vector and its elements
  keep(boxed);
  void* raw = std::malloc(4096);
  keep(raw);
  const test::AllocationCounts allocated = test::CountedAllocations();
  std::thread other([&keep] {
    for (int i = 0; i < 100; ++i) {
      auto* text = new std::string(100, 'x');
      keep(text);
      delete text;
    }
  });
  other.join();
  const test::AllocationCounts joined = test::CountedAllocations();
  std::free(raw);
  delete boxed;
  test::CountOnThisThread(false);
  const test::AllocationCounts freed = test::CountedAllocations();
  auto* late = new std::string(100, 'y');  // not counted any more
  keep(late);
  delete late;
  ASSERT_TRUE(test::CountsMalloc());
  EXPECT_EQ(allocated.allocations, 3u);
  EXPECT_EQ(allocated.frees, 0u);
  // Starting and joining a thread allocates and frees its state on this thread; the other
  // thread's 200 allocations and frees are not counted.
  EXPECT_LT(joined.allocations - allocated.allocations, 5u);
  EXPECT_LT(joined.frees, 5u);
  EXPECT_EQ(freed.frees, joined.frees + 3);
  EXPECT_EQ(test::CountedAllocations().allocations, freed.allocations);
}

// Counts the sim thread's allocations and frees over `window` ticks (or, with a window of 0,
// until Finish), from the first tick at or after `warm_up` at which `ready` holds (a tick observer
// runs on the sim thread, right after each tick: the window covers whole rounds of the loop, the
// snapshot, the inputs and the wait).
class SimThreadCount {
 public:
  SimThreadCount(long warm_up, long window, std::function<bool(const Session&)> ready)
      : warm_up_(warm_up), window_(window), ready_(std::move(ready)) {}
  /// Ends a window of 0 at the next tick.
  void Finish() { finish_ = true; }

  void Attach(LiveSession& live) {
    live.AddTickObserver([this](const Session& s) {
      ++ticks_;
      const int phase = phase_.load(std::memory_order_relaxed);
      if (phase == 0 && ticks_ >= warm_up_ && ready_(s)) {
        start_ = ticks_;
        test::ResetAllocationCounts();
        test::CountOnThisThread(true);
        phase_.store(1, std::memory_order_release);
      } else if (phase == 1 && (window_ > 0 ? ticks_ - start_ >= window_ : finish_.load())) {
        test::CountOnThisThread(false);
        counts_ = test::CountedAllocations();
        counted_ = ticks_ - start_;
        phase_.store(2, std::memory_order_release);
      }
    });
  }
  bool counting() const { return phase_.load(std::memory_order_acquire) == 1; }
  bool done() const { return phase_.load(std::memory_order_acquire) == 2; }
  /// The counts of the window (once done).
  test::AllocationCounts counts() const { return counts_; }
  /// The ticks of the window (once done).
  long window() const { return counted_; }

 private:
  long warm_up_, window_;
  std::function<bool(const Session&)> ready_;
  long ticks_ = 0, start_ = 0, counted_ = 0;  // sim thread (counted_: read once done)
  std::atomic<int> phase_{0};                 // 0 warming up, 1 counting, 2 done
  std::atomic<bool> finish_{false};
  test::AllocationCounts counts_;
};

// Inputs and readers as a demo has them, each on its own thread until Stop: pushes from four
// clients at about 1 kHz with ends of clients, a wrench stream (end and push, as the DDS bridge
// does), teleoperation targets at 100 Hz on a 20 mm circle about `centre` (inside the workspace:
// no target is clipped), and two readers that take the newest snapshot and hold it for a few
// milliseconds (the DDS publisher, the viewer's state, the renderer), with the lateness and the
// ownership.
class Traffic {
 public:
  Traffic(LiveSession& live, const Eigen::Vector3d& centre) : live_(live), centre_(centre) {}
  ~Traffic() { Stop(); }

  /// Starts the threads (the teleoperation one only with `teleop`).
  void Start(bool teleop = true) {
    threads_.emplace_back([this] { Push(); });
    if (teleop) threads_.emplace_back([this] { Teleop(); });
    for (int r = 0; r < 2; ++r) threads_.emplace_back([this, r] { Read(r); });
  }
  void Stop() {
    stop_ = true;
    for (std::thread& t : threads_) t.join();
    threads_.clear();
  }
  long accepted_pushes() const { return accepted_pushes_; }
  long accepted_targets() const { return accepted_targets_; }
  long reads() const { return reads_; }

 private:
  void Push() {
    for (long i = 0; !stop_; ++i) {
      hri::Push push;
      push.link = (i % 2) ? "link_4" : "link_6";
      push.force = Eigen::Vector3d(0.0, 2.0, 1.0);
      push.duration = 0.05;
      push.start = -1.0;
      push.client_id = "pusher/" + std::to_string(i % 4);
      accepted_pushes_ += live_.SubmitPush(push).verdict == PushVerdict::kAccepted;
      if (i % 50 == 49) live_.EndClient(push.client_id);
      if (i % 5 == 0) {
        hri::Push sample = push;
        sample.link = "link_5";
        sample.duration = 0.1;
        sample.client_id = "wrench";
        sample.source = PushSource::kDds;
        live_.EndClient("wrench");
        live_.SubmitPush(sample);
      }
      Pause(1000);
    }
  }
  void Teleop() {
    for (long i = 0; !stop_; ++i) {
      TeleopSample sample;
      sample.kind = TeleopSample::Kind::kTarget;
      const double a = 0.05 * static_cast<double>(i);
      sample.position = centre_ + 0.02 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
      sample.client_id = "operator";
      const TeleopResult r = live_.SubmitTeleop(sample);
      accepted_targets_ += r.verdict == TeleopVerdict::kAccepted && !r.clipped;
      Pause(10000);
    }
  }
  void Read(int r) {
    while (!stop_) {
      const std::shared_ptr<const Snapshot> s = live_.Latest();
      const LatenessStats l = live_.lateness();
      const TeleopOwnership o = live_.teleop_ownership();
      if (s && s->q.allFinite() && l.max >= 0.0 && o.counters.takeovers < 1000000) ++reads_;
      Pause(r == 0 ? 3000 : 7000);  // held meanwhile, as a publisher holds it while it writes
    }
  }

  LiveSession& live_;
  Eigen::Vector3d centre_;
  std::atomic<bool> stop_{false};
  std::atomic<long> accepted_pushes_{0}, accepted_targets_{0}, reads_{0};
  std::vector<std::thread> threads_;
};

struct AllocationCase {
  const char* scenario;
  bool realtime;
  long warm_up, window;  // ticks
};

class SimThreadAllocations : public ::testing::TestWithParam<AllocationCase> {};

// After a warm-up (the first pushes and targets taken, the containers at their sizes), the sim
// thread allocates nothing and frees nothing in its ticks. case1 runs on Bullet with its table and
// its obstacles.
TEST_P(SimThreadAllocations, NoneInTheTicksAfterWarmUpUnderTraffic) {
  const AllocationCase& c = GetParam();
  Scenario scenario =
      LoadScenarioFile(ResolveAssetPath(std::string("scenarios/") + c.scenario + ".yaml"));
  scenario.duration = 1.0;  // it runs on, holding its last reference
  scenario.pushes.clear();
  LiveSession live(scenario);
  SimThreadCount count(c.warm_up, c.window, [](const Session& s) {
    return s.teleop().applied > 0 && s.arbiter().last_inserted_id() > 0;
  });
  count.Attach(live);
  Traffic traffic(live, live.Latest()->tool_pose.translation());
  live.Start(c.realtime);
  traffic.Start();
  // 10 times the window at the slowest pace measured under ThreadSanitizer (2 ms a tick).
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(20 * (c.warm_up + c.window) + 10000);
  while (!count.done() && std::chrono::steady_clock::now() < deadline) Pause(2000);
  traffic.Stop();
  live.Stop();
  ASSERT_TRUE(count.done()) << "the window did not end";
  const test::AllocationCounts n = count.counts();
  std::printf(
      "%s, %s: %llu allocations and %llu frees on the sim thread in %ld ticks (%.3f and "
      "%.3f a tick%s); %ld pushes and %ld targets accepted, %ld snapshot reads\n",
      c.scenario, c.realtime ? "paced" : "free-running",
      static_cast<unsigned long long>(n.allocations), static_cast<unsigned long long>(n.frees),
      count.window(), static_cast<double>(n.allocations) / static_cast<double>(count.window()),
      static_cast<double>(n.frees) / static_cast<double>(count.window()),
      test::CountsMalloc() ? ", malloc counted" : ", malloc not counted", traffic.accepted_pushes(),
      traffic.accepted_targets(), traffic.reads());
  EXPECT_GT(traffic.accepted_pushes(), 0);
  EXPECT_GT(traffic.accepted_targets(), 0);
  EXPECT_GT(traffic.reads(), 0);
  EXPECT_EQ(n.allocations, 0u);
  EXPECT_EQ(n.frees, 0u);
}

// Case 1 whole, on Bullet with its obstacles and its scripted pushes, people pushing meanwhile:
// after the first second the sim thread allocates nothing and frees nothing, as the arm's
// bounding boxes begin and stop overlapping the obstacles' along the path.
TEST(SimThreadAllocationsWholeRun, Case1WithItsObstaclesAfterTheFirstSecond) {
  Scenario scenario = LoadScenarioFile(ResolveAssetPath("scenarios/case1.yaml"));
  ASSERT_FALSE(scenario.scene.obstacles.empty());
  const long ticks = static_cast<long>(scenario.duration / scenario.control_period);
  LiveSession live(scenario);
  SimThreadCount count(500, ticks - 500,
                       [](const Session& s) { return s.arbiter().last_inserted_id() > 0; });
  count.Attach(live);
  Traffic traffic(live, live.Latest()->tool_pose.translation());
  live.Start(false);
  traffic.Start(false);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(20 * ticks + 10000);
  while (!count.done() && std::chrono::steady_clock::now() < deadline) Pause(2000);
  traffic.Stop();
  live.Stop();
  ASSERT_TRUE(count.done()) << "the window did not end";
  const test::AllocationCounts n = count.counts();
  std::printf("case1 whole: %llu allocations and %llu frees on the sim thread in %ld ticks\n",
              static_cast<unsigned long long>(n.allocations),
              static_cast<unsigned long long>(n.frees), count.window());
  EXPECT_EQ(n.allocations, 0u);
  EXPECT_EQ(n.frees, 0u);
}

INSTANTIATE_TEST_SUITE_P(Plants, SimThreadAllocations,
                         ::testing::Values(AllocationCase{"ideal_tracking", false, 2000, 20000},
                                           AllocationCase{"ideal_tracking", true, 500, 1500},
                                           AllocationCase{"case1", false, 1000, 5000},
                                           AllocationCase{"case1", true, 250, 1000}),
                         [](const ::testing::TestParamInfo<AllocationCase>& param_info) {
                           return std::string(param_info.param.scenario) +
                                  (param_info.param.realtime ? "_paced" : "_free");
                         });

// Sessions swapped in while the sim thread counts: 12 resets and scenario changes, each waited for
// in the snapshots, with pushes flowing and readers holding snapshots. The old sessions and the
// pooled snapshots' references to their scenarios are destroyed off the sim thread, and a new
// session's ticks use the room it was built with: the sim thread allocates and frees nothing,
// on the ideal plant and on Bullet (whose collision algorithms, constraint rows and islands,
// made in a fresh world's first steps, come from the block pool).
void ExpectNoAllocationsOverSwaps(const std::vector<Scenario>& scenarios) {
  LiveSession live(scenarios[0]);
  SimThreadCount count(500, 0, [](const Session&) { return true; });
  count.Attach(live);
  Traffic traffic(live, live.Latest()->tool_pose.translation());
  live.Start(/*realtime=*/false);
  traffic.Start(/*teleop=*/false);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!count.counting() && std::chrono::steady_clock::now() < deadline) Pause(1000);
  ASSERT_TRUE(count.counting()) << "the window did not begin";
  constexpr int kSwaps = 12;
  int seen = 0;
  for (int i = 0; i < kSwaps; ++i) {
    if (i % 3 == 0) {
      live.Reset();
    } else {
      live.ChangeScenario(scenarios[static_cast<std::size_t>(i) % scenarios.size()]);
    }
    // In the snapshots once the sim thread has swapped it in (segment counts the sessions).
    while (live.Latest()->segment < static_cast<std::uint64_t>(i + 1) &&
           std::chrono::steady_clock::now() < deadline) {
      Pause(500);
    }
    seen += live.Latest()->segment >= static_cast<std::uint64_t>(i + 1);
    Pause(20000);  // ticks of the new session, and snapshots of it replacing the old ones
  }
  count.Finish();
  while (!count.done() && std::chrono::steady_clock::now() < deadline) Pause(1000);
  traffic.Stop();
  live.Stop();
  ASSERT_TRUE(count.done()) << "the window did not end";
  const test::AllocationCounts n = count.counts();
  std::printf(
      "%s and others, %d swaps: %llu allocations and %llu frees on the sim thread in %ld "
      "ticks%s; %ld pushes accepted\n",
      scenarios[0].name.c_str(), seen, static_cast<unsigned long long>(n.allocations),
      static_cast<unsigned long long>(n.frees), count.window(),
      test::CountsMalloc() ? " (malloc counted)" : " (malloc not counted)",
      traffic.accepted_pushes());
  EXPECT_EQ(seen, kSwaps);
  EXPECT_EQ(n.allocations, 0u);
  EXPECT_EQ(n.frees, 0u);
}

TEST(SimThreadAllocationsOnSwaps, TheSimThreadFreesNothingWhenIdealSessionsAreSwappedIn) {
  ExpectNoAllocationsOverSwaps(
      {Load("ideal_tracking"), Load("ideal_push_kq0"), Load("ideal_push_kq5")});
}

TEST(SimThreadAllocationsOnSwaps, TheSimThreadFreesNothingWhenBulletSessionsAreSwappedIn) {
  ExpectNoAllocationsOverSwaps({Load("case1"), Load("case2"), Load("case3")});
}

}  // namespace
}  // namespace hrisim::hri
