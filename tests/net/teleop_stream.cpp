// Teleoperation over DDS as a measurement: a real-time live session (the ideal plant of
// push_test.yaml, 2 ms period) with the DDS bridge in this process, and a TeleopClient of its own
// participant that streams rt/hrisim/target samples at RATE Hz along a circle (50 mm radius,
// 1 rad/s, so 50 mm/s) for SECONDS. The send times carry a random phase (each period is drawn
// within +-20 % of 1/RATE) so that the stream does not lock onto the 2 ms ticks. Prints one line:
// samples sent and received, the latency from header.stamp to the end of the first tick whose
// reference the sample moved (p50, p99, max), the circle (the reference's distance from the
// circle's path, and from the circle's point at the same time, which is the lag), the tool's
// distance from the reference, and the tick lateness over the run. Not a ctest test:
// scripts/teleop_stream.sh runs it at 100 Hz and 1 kHz (docs/PERFORMANCE.md).
// Usage: teleop_stream [RATE=100] [SECONDS=10] [DOMAIN=66] [--idle-poll]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/hri/realtime/idle_poller.h"
#include "net_test_util.h"

namespace hrisim::net::test {
namespace {

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

struct TickSample {
  double wall = 0.0;  // steady s at the end of the tick
  Eigen::Vector3d desired = Eigen::Vector3d::Zero(), tool = Eigen::Vector3d::Zero();
};

int Run(double rate, double seconds, int domain, bool idle_poll) {
  std::optional<hri::IdlePoller> poller;
  if (idle_poll) poller.emplace();
  const hri::Scenario scenario = TestScenario();
  hri::LiveSession session(scenario);
  std::vector<TickSample> ticks(static_cast<std::size_t>((seconds + 10.0) / 0.002));
  std::atomic<std::size_t> count{0};
  session.AddTickObserver([&](const hri::Session& s) {
    const std::size_t i = count.load(std::memory_order_relaxed);
    if (i >= ticks.size()) return;
    ticks[i].wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    ticks[i].desired = s.last().desired_position;
    ticks[i].tool = s.last().position;
    count.store(i + 1, std::memory_order_release);
  });
  DdsOptions options;
  options.domain = domain;
  auto bridge = std::make_unique<DdsBridge>(session, options);
  session.Start(/*realtime=*/true);
  TeleopClient client(domain);
  if (!client.WaitForSimulator(10.0)) {
    std::fprintf(stderr, "teleop_stream: no simulator matched\n");
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const Eigen::Vector3d p0 = session.Latest()->tool_pose.translation();
  constexpr double kRadius = 0.05, kOmega = 1.0;
  const Eigen::Vector3d centre = p0 - Eigen::Vector3d(kRadius, 0.0, 0.0);
  const auto circle = [&](double s) {
    return Eigen::Vector3d(
        centre + kRadius * Eigen::Vector3d(std::cos(kOmega * s), std::sin(kOmega * s), 0.0));
  };
  std::mt19937 random(12345);
  std::uniform_real_distribution<double> jitter(0.8, 1.2);
  const auto steady = [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
  const double start = steady();
  const std::size_t first_tick = count.load();
  unsigned sent = 0;
  for (double next = start; steady() - start < seconds; next += jitter(random) / rate) {
    std::this_thread::sleep_until(std::chrono::steady_clock::time_point(
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(next))));
    const Eigen::Vector3d p = circle(steady() - start);
    client.SendTarget({p.x(), p.y(), p.z()}, {0.0, 0.0, 0.0, 0.0});
    ++sent;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const std::size_t n = count.load();
  session.Stop();
  const std::vector<double> latencies = bridge->TakeTeleopLatencies();
  const BridgeStats stats = bridge->stats();
  const hri::LatenessStats lateness = session.lateness();
  // After the first second (the approach from the start point), over the rest of the stream.
  double path = 0.0, lag = 0.0, tool = 0.0;
  for (std::size_t i = first_tick; i < n; ++i) {
    const double s = ticks[i].wall - start;
    if (s < 1.0 || s > seconds) continue;
    const Eigen::Vector3d d = ticks[i].desired - centre;
    path = std::max(path, std::hypot(std::hypot(d.x(), d.y()) - kRadius, d.z()));
    lag = std::max(lag, (ticks[i].desired - circle(s)).norm());
    tool = std::max(tool, (ticks[i].tool - ticks[i].desired).norm());
  }
  std::printf(
      "teleop_stream%s %.0f Hz for %.0f s: sent %u received %llu latencies %zu p50_ms %.3f "
      "p99_ms %.3f max_ms %.3f; circle path_mm %.3f lag_mm %.2f tool_mm %.4f; ticks %llu "
      "lateness_ms p50 %.3f p99 %.3f p999 %.3f max %.3f late_over_period %llu\n",
      idle_poll ? " (idle poll)" : "", rate, seconds, sent,
      static_cast<unsigned long long>(stats.target_samples), latencies.size(),
      Quantile(latencies, 0.5) * 1e3, Quantile(latencies, 0.99) * 1e3,
      Quantile(latencies, 1.0) * 1e3, path * 1e3, lag * 1e3, tool * 1e3,
      static_cast<unsigned long long>(lateness.ticks), lateness.p50 * 1e3, lateness.run_p99 * 1e3,
      lateness.run_p999 * 1e3, lateness.max * 1e3,
      static_cast<unsigned long long>(lateness.late_over_period));
  return 0;
}

}  // namespace
}  // namespace hrisim::net::test

int main(int argc, char** argv) {
  const double rate = argc > 1 ? std::atof(argv[1]) : 100.0;
  const double seconds = argc > 2 ? std::atof(argv[2]) : 10.0;
  const int domain = argc > 3 ? std::atoi(argv[3]) : 66;
  const bool idle_poll = argc > 4 && std::string(argv[4]) == "--idle-poll";
  if (!(rate > 0.0 && rate <= 5000.0) || !(seconds > 0.0 && seconds <= 600.0) || domain < 0 ||
      domain > 232) {
    std::fprintf(stderr,
                 "usage: teleop_stream [RATE in (0, 5000] Hz] [SECONDS in (0, 600]] "
                 "[DOMAIN in [0, 232]]\n");
    return 2;
  }
  return hrisim::net::test::Run(rate, seconds, domain, idle_poll);
}
