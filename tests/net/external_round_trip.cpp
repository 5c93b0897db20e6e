// The external law's round trip in real time (docs/PERFORMANCE.md): a live session at its control
// rate (500 Hz) on examples/external_controller/case1_external.yaml, the example controller in
// another process, loopback DDS. Prints the round trip from a state's write to its command's
// arrival (p50, p99, max), the age of the answers the ticks applied, and the tick lateness.
// Usage: external_round_trip [SECONDS] [DOMAIN] [--max-age TICKS] [--idle-poll] (--max-age
// replaces the scenario's controller.max_age, 2)
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "hrisim/hri/realtime/idle_poller.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/external_law.h"
#include "process_util.h"

int main(int argc, char** argv) {
  double seconds = 30.0;
  int domain = 98;
  bool idle_poll = false;
  int max_age = 0;  // 0: the scenario's
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--idle-poll") == 0) {
      idle_poll = true;
    } else if (std::strcmp(argv[i], "--max-age") == 0 && i + 1 < argc) {
      max_age = std::atoi(argv[++i]);
      if (max_age < 1 || max_age > 1000) max_age = -1;
    } else if (positional++ == 0) {
      seconds = std::atof(argv[i]);
    } else {
      domain = std::atoi(argv[i]);
    }
  }
  if (!(seconds > 0.0 && seconds <= 3600.0) || domain < 0 || domain > 232) {
    std::fprintf(stderr,
                 "usage: external_round_trip [SECONDS in (0, 3600]] [DOMAIN 0..232] "
                 "[--idle-poll]\n");
    return 2;
  }
  setenv("CYCLONEDDS_URI", "file://" HRISIM_CYCLONEDDS_LOOPBACK, 0);
  using namespace hrisim;
  hri::Scenario scenario = hri::LoadScenarioFile(HRISIM_EXTERNAL_SCENARIO);
  if (max_age > 0) scenario.controller.external.max_age = max_age;
  net::test::Child controller(
      {HRISIM_EXTERNAL_CONTROLLER, "--domain", std::to_string(domain), "--quiet"});
  auto link = std::make_shared<net::ExternalLink>(domain, net::ExternalMode::kRealtime);
  std::unique_ptr<hri::IdlePoller> poller;
  if (idle_poll) poller = std::make_unique<hri::IdlePoller>();
  hri::LiveSession live(scenario, net::LawsWithExternal(link));
  live.SetLoop(true);
  live.Start(/*realtime=*/true);
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  live.Stop();
  ::kill(controller.pid(), SIGTERM);
  controller.Wait(5.0);
  const net::ExternalStats s = link->stats();
  const hri::LatenessStats lateness = live.lateness();
  std::printf("%g s at %g Hz, DDS domain %d, max_age %d ticks%s\n", seconds,
              1.0 / scenario.control_period, domain, scenario.controller.external.max_age,
              idle_poll ? ", idle poll" : "");
  std::printf("  %s\n", net::DescribeExternalStats(s).c_str());
  std::printf("  answers applied by age (ticks 1..7, 8+):");
  for (const std::uint64_t n : s.answer_age)
    std::printf(" %llu", static_cast<unsigned long long>(n));
  std::printf("\n  ticks %llu, lateness p50 %.3f ms, p99 %.3f ms, max %.3f ms\n",
              static_cast<unsigned long long>(lateness.ticks), lateness.p50 * 1e3,
              lateness.p99 * 1e3, lateness.max * 1e3);
  const std::shared_ptr<const hri::Snapshot> last = live.Latest();
  if (last && last->reflex) {
    std::printf("  reflex %s\n", control::DescribeReflex(*last->reflex).c_str());
  }
  return 0;
}
