// hri benchmarks: the sim thread's cost of recording a run as a ROS 2 bag (RunBag::Record per
// control tick; the SQLite writing is on the bag's own thread), and of a live recording: the
// trajectory hash every tick and the journal entry of each input (LiveBag's own work, the CDR
// and SQLite, is on its thread); and the sim thread's whole round of a live session.
#include <benchmark/benchmark.h>

#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/hri/simulation/session_input.h"

namespace {

// One tick's Record: a joint state encoded and queued every fifth 2 ms tick (100 Hz).
void BM_RunBagRecordPerTick(benchmark::State& state) {
  const std::string dir = (std::filesystem::temp_directory_path() / "hrisim_bench_bag").string();
  const hrisim::hri::Scenario scenario =
      hrisim::hri::LoadScenarioFile(hrisim::hri::ResolveAssetPath("scenarios/ideal_tracking.yaml"));
  hrisim::hri::RunBag bag(dir, /*force=*/true, "bench", scenario);
  hrisim::hri::TickRecord record;
  record.q << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0;
  long tick = 0;
  for (auto _ : state) {
    record.t = 0.002 * static_cast<double>(tick++);
    bag.Record(record);
  }
  bag.Close(tick, 0);
  state.counters["joint_states"] = static_cast<double>(bag.joint_states());
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_RunBagRecordPerTick);

// The live session's hash of one tick (q and dq, FNV-1a), done on the sim thread while recording.
void BM_LiveTrajectoryHashPerTick(benchmark::State& state) {
  hrisim::hri::TrajectoryHash hash;
  hrisim::control::Vector7 q, dq;
  q << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0;
  dq.setConstant(0.01);
  for (auto _ : state) {
    hash.Add(q, dq);
    benchmark::DoNotOptimize(hash);
    q[0] += 1e-9;
  }
}
BENCHMARK(BM_LiveTrajectoryHashPerTick);

// One input's journal entry through the lock-free queue (the sim thread pushes, the bag's thread
// pops; both timed here), with the reference count of a swap's scenario.
void BM_LiveJournalEntryPerInput(benchmark::State& state) {
  boost::lockfree::spsc_queue<hrisim::hri::JournalEntry> queue(1 << 15);
  hrisim::hri::JournalEntry entry;
  entry.input.kind = hrisim::hri::SessionInput::Kind::kPush;
  entry.input.push.force = {0.0, 12.0, 0.0};
  entry.scenario = std::make_shared<const hrisim::hri::Scenario>();
  hrisim::hri::JournalEntry out;
  for (auto _ : state) {
    ++entry.tick;
    queue.push(entry);
    queue.pop(out);  // timed too: an upper bound on the sim thread's push
  }
}
BENCHMARK(BM_LiveJournalEntryPerInput);

// A session's snapshot made afresh (MakeSnapshot: a shared_ptr and its buffers each time, what a
// live session without its pool would pay every tick) and refilled in place (FillSnapshot, what
// the pool's snapshots take): ideal_tracking after 500 ticks, one push acting.
std::unique_ptr<hrisim::hri::Session> SnapshotSession() {
  hrisim::hri::Scenario scenario =
      hrisim::hri::LoadScenarioFile(hrisim::hri::ResolveAssetPath("scenarios/ideal_tracking.yaml"));
  scenario.pushes.clear();
  auto session = std::make_unique<hrisim::hri::Session>(scenario);
  hrisim::hri::Push push;
  push.link = "link_4";
  push.force = Eigen::Vector3d(0.0, 5.0, 0.0);
  push.duration = 5.0;
  push.start = 0.0;
  push.client_id = "bench";
  session->arbiter().Submit(push, 0.0);
  for (int i = 0; i < 500; ++i) session->Tick();
  return session;
}

void BM_SnapshotMakeShared(benchmark::State& state) {
  const std::unique_ptr<hrisim::hri::Session> session = SnapshotSession();
  const auto scene = std::make_shared<const hrisim::hri::Scenario>(session->scenario());
  for (auto _ : state) benchmark::DoNotOptimize(hrisim::hri::MakeSnapshot(*session, scene));
}
BENCHMARK(BM_SnapshotMakeShared);

void BM_SnapshotFillInPlace(benchmark::State& state) {
  const std::unique_ptr<hrisim::hri::Session> session = SnapshotSession();
  const auto scene = std::make_shared<const hrisim::hri::Scenario>(session->scenario());
  hrisim::hri::Snapshot snapshot;
  for (auto _ : state) {
    hrisim::hri::FillSnapshot(*session, scene, snapshot);
    benchmark::DoNotOptimize(snapshot);
  }
}
BENCHMARK(BM_SnapshotFillInPlace);

// The sim thread's round of a live session running as fast as it can (the inputs drained, the
// tick, the observers, the snapshot published), no input, one reader taking the newest snapshot
// every millisecond: wall time per tick over 0.2 s windows. Arg 0: ideal_tracking (the ideal
// plant), 1: case1 (Bullet).
void BM_LiveSessionTick(benchmark::State& state) {
  hrisim::hri::Scenario scenario = hrisim::hri::LoadScenarioFile(hrisim::hri::ResolveAssetPath(
      state.range(0) == 0 ? "scenarios/ideal_tracking.yaml" : "scenarios/case1.yaml"));
  scenario.pushes.clear();
  hrisim::hri::LiveSession live(scenario);
  std::atomic<long> ticks{0};
  live.AddTickObserver(
      [&ticks](const hrisim::hri::Session&) { ticks.fetch_add(1, std::memory_order_relaxed); });
  std::atomic<bool> stop{false};
  live.Start(/*realtime=*/false);
  std::thread reader([&] {
    while (!stop) {
      benchmark::DoNotOptimize(live.Latest());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // warm-up
  long counted = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const long from = ticks.load();
    const auto start = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const long n = ticks.load() - from;
    state.SetIterationTime(wall / static_cast<double>(n > 0 ? n : 1));
    counted += n;
    seconds += wall;
  }
  stop = true;
  reader.join();
  live.Stop();
  state.counters["ticks"] = static_cast<double>(counted);
  state.counters["us_per_tick"] = 1e6 * seconds / static_cast<double>(counted > 0 ? counted : 1);
}
BENCHMARK(BM_LiveSessionTick)->Arg(0)->Arg(1)->UseManualTime()->Iterations(10);

}  // namespace
