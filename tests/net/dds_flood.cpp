// The DDS flood as a measurement: a real-time live session (the ideal plant of push_test.yaml,
// 2 ms period) with the DDS bridge in this process, and a second participant that writes 10
// rt/hrisim/push samples every millisecond (10,000/s) for SECONDS. Prints one line: samples sent,
// received, accepted and rate-limited, and the tick lateness (p50, p99, p99.9, max, ticks late by
// more than a period) over the whole run (0.3 s before the flood included). Not a ctest test:
// scripts/dds_flood.sh runs it N times and sums it up.
// Usage: dds_flood [SECONDS=5] [--idle-poll] [DOMAIN=65]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "hrisim/hri/realtime/idle_poller.h"
#include "net_test_util.h"

namespace hrisim::net::test {
namespace {

int Run(double seconds, bool idle_poll, int domain) {
  std::optional<hri::IdlePoller> poller;
  if (idle_poll) poller.emplace();
  const hri::Scenario scenario = TestScenario();
  hri::LiveSession session(scenario);
  DdsOptions options;
  options.domain = domain;
  auto bridge = std::make_unique<DdsBridge>(session, options);
  session.Start(/*realtime=*/true);
  Participant client(domain);
  const dds_entity_t w = client.Writer(&hrisim_msgs_msg_dds__Push__desc, "rt/hrisim/push", nullptr);
  if (!Participant::WaitMatched(w, 5.0)) {
    std::fprintf(stderr, "dds_flood: the bridge's push reader never matched\n");
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::duration<double>(seconds);
  std::uint32_t sent = 0;
  while (std::chrono::steady_clock::now() < end) {
    for (int k = 0; k < 10; ++k) {
      auto m = MakePush("flood", "link_4", 0.0, 0.0, 2.0, 0.05, ++sent);
      dds_write(w, &m);
    }
    std::this_thread::sleep_until(start + (sent / 10) * std::chrono::milliseconds(1));
  }
  const hri::LatenessStats l = session.lateness();
  const double rtf = session.Latest()->realtime_factor;
  const hri::PushCounters c = session.Latest()->push_counters;
  session.Stop();
  const BridgeStats stats = bridge->stats();
  bridge.reset();
  std::printf(
      "flood%s: sent %u received %llu accepted %llu rate_limited %llu; ticks %llu lateness_ms "
      "p50 %.3f p99 %.3f p999 %.3f max %.3f late_over_period %llu; rtf %.4f\n",
      idle_poll ? " (idle poll)" : "", sent, static_cast<unsigned long long>(stats.push_samples),
      static_cast<unsigned long long>(c.accepted),
      static_cast<unsigned long long>(c.rejected[static_cast<int>(hri::PushVerdict::kRateLimited)]),
      static_cast<unsigned long long>(l.ticks), l.p50 * 1e3, l.p99 * 1e3, l.p999 * 1e3, l.max * 1e3,
      static_cast<unsigned long long>(l.late_over_period), rtf);
  return 0;
}

}  // namespace
}  // namespace hrisim::net::test

int main(int argc, char** argv) {
  double seconds = 5.0;
  bool idle_poll = false;
  int domain = 65;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--idle-poll") == 0) {
      idle_poll = true;
      continue;
    }
    char* rest = nullptr;
    const double v = std::strtod(argv[i], &rest);
    if (rest == argv[i] || *rest != '\0') {
      std::fprintf(stderr, "usage: dds_flood [SECONDS=5 in (0, 600]] [--idle-poll] [DOMAIN=65]\n");
      return 2;
    }
    if (positional == 0 && v > 0.0 && v <= 600.0) {
      seconds = v;
    } else if (positional == 1 && v >= 0.0 && v <= 232.0 && v == static_cast<int>(v)) {
      domain = static_cast<int>(v);
    } else {
      std::fprintf(stderr, "dds_flood: %s: SECONDS must be in (0, 600], DOMAIN in [0, 232]\n",
                   argv[i]);
      return 2;
    }
    ++positional;
  }
  if (std::getenv("CYCLONEDDS_URI") == nullptr) {
    setenv("CYCLONEDDS_URI", "file://" HRISIM_CYCLONEDDS_LOOPBACK, 1);
  }
  return hrisim::net::test::Run(seconds, idle_poll, domain);
}
