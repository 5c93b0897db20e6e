// DDS push latency: from a Push sample's header.stamp (the sender's wall clock) to the end of the
// control tick that first applies it, with a live session paced to real time (2 ms period) and a
// client participant in the same process, on loopback (domain 64).
// Run: hrisim_benchmarks --benchmark_filter=PushLatency
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/net/dds_client.h"

namespace {

void BM_PushLatency(benchmark::State& state) {
  setenv("CYCLONEDDS_URI", "file://" HRISIM_ASSETS_DIR "/../net/cyclonedds-loopback.xml", 0);
  const int domain = 64;
  const hrisim::hri::Scenario scenario = hrisim::hri::LoadScenarioFile(
      std::string(HRISIM_ASSETS_DIR) + "/scenarios/ideal_tracking.yaml");
  hrisim::hri::LiveSession session(scenario);
  hrisim::net::DdsBridge bridge(session, {domain, 100.0, 20.0, ""});
  session.Start(true);
  hrisim::net::PushClient client(domain, "bench");
  if (!client.WaitForSimulator(10.0)) {
    state.SkipWithError("no simulator matched");
    return;
  }
  hrisim::net::PushRequest request;
  request.link = "link_4";
  request.force = {0.0, 0.0, 0.5};
  request.duration = 0.004;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  bridge.TakeLatencies();
  auto next = std::chrono::steady_clock::now();
  for (auto _ : state) {
    client.Send(request);  // 100 pushes/s, at arbitrary phases of the control period
    next += std::chrono::microseconds(10000 + 137);
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::vector<double> latencies = bridge.TakeLatencies();
  session.Stop();
  if (latencies.empty()) {
    state.SkipWithError("no push applied");
    return;
  }
  std::sort(latencies.begin(), latencies.end());
  auto at = [&latencies](double q) {
    return latencies[std::min(latencies.size() - 1,
                              static_cast<std::size_t>(q * static_cast<double>(latencies.size())))];
  };
  state.counters["applied"] = static_cast<double>(latencies.size());
  state.counters["p50_ms"] = at(0.5) * 1e3;
  state.counters["p99_ms"] = at(0.99) * 1e3;
  state.counters["max_ms"] = latencies.back() * 1e3;
  state.counters["lateness_p99_ms"] = session.lateness().p99 * 1e3;
}
BENCHMARK(BM_PushLatency)->Iterations(1000)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
