// hri benchmarks: the sim thread's cost of recording a run as a ROS 2 bag (RunBag::Record per
// control tick; the SQLite writing is on the bag's own thread).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "hrisim/hri/reports/bag.h"

namespace {

// One tick's Record: a joint state encoded and queued every fifth 2 ms tick (100 Hz).
void BM_RunBagRecordPerTick(benchmark::State& state) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / "hrisim_bench_bag").string();
  hrisim::hri::RunBag bag(dir, /*force=*/true, "bench", "name: bench\n");
  hrisim::hri::TickRecord record;
  record.q << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0;
  long tick = 0;
  for (auto _ : state) {
    record.t = 0.002 * static_cast<double>(tick++);
    bag.Record(record);
  }
  bag.Close();
  state.counters["joint_states"] = static_cast<double>(bag.joint_states());
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_RunBagRecordPerTick);

}  // namespace
