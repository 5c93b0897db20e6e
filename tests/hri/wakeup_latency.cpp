// The machine's floor for the sim thread's tick lateness: a SCHED_FIFO thread (priority 10, as
// the sim thread asks for) that sleeps to an absolute deadline every control period and records
// how late it wakes, with nothing else of hrisim running. Run it beside a load (a soak, a demo)
// to see how much of the demo's lateness the platform alone gives.
//
//   build/tests/wakeup_latency [SECONDS=30] [--idle-poll] [--period-ms 2]
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "hrisim/hri/realtime/idle_poller.h"
#include "hrisim/hri/realtime/realtime.h"

namespace {

double Now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int Usage(const char* why) {
  std::fprintf(stderr,
               "wakeup_latency: %s\nusage: wakeup_latency [SECONDS in (0, 86400]] [--idle-poll] "
               "[--period-ms MS in [0.1, 100]]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 30.0, period = 2e-3;
  bool idle_poll = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    char* end = nullptr;
    if (arg == "--idle-poll") {
      idle_poll = true;
    } else if (arg == "--period-ms" && i + 1 < argc) {
      period = 1e-3 * std::strtod(argv[++i], &end);
      if (*end != '\0' || !(period >= 1e-4 && period <= 0.1)) return Usage("--period-ms");
    } else {
      seconds = std::strtod(argv[i], &end);
      if (*end != '\0' || !(seconds > 0.0 && seconds <= 86400.0)) return Usage("SECONDS");
    }
  }
  std::unique_ptr<hrisim::hri::IdlePoller> poller;
  if (idle_poll) poller = std::make_unique<hrisim::hri::IdlePoller>();
  const int rc = hrisim::hri::TrySimThreadPriority() ? 0 : EPERM;
  const std::size_t n = static_cast<std::size_t>(seconds / period);
  std::vector<double> late(n);
  const double start = Now();
  for (std::size_t i = 0; i < n; ++i) {
    const double due = start + static_cast<double>(i + 1) * period;
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(due);
    ts.tv_nsec = static_cast<long>((due - static_cast<double>(ts.tv_sec)) * 1e9);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    late[i] = Now() - due;
  }
  poller.reset();
  std::sort(late.begin(), late.end());
  const auto quantile = [&late](double q) {
    return 1e3 * late[std::min(late.size() - 1, static_cast<std::size_t>(q * late.size()))];
  };
  const std::size_t over =
      static_cast<std::size_t>(late.end() - std::upper_bound(late.begin(), late.end(), period));
  std::printf(
      "wakeup_latency: %zu wake-ups every %.3g ms (%s, %s): late p50 %.3f ms, p99 %.3f ms, "
      "p99.9 %.3f ms, max %.3f ms; %zu late by more than one period\n",
      n, 1e3 * period, rc == 0 ? "SCHED_FIFO 10" : std::strerror(rc),
      idle_poll ? "idle poll" : "no idle poll", quantile(0.5), quantile(0.99), quantile(0.999),
      1e3 * late.back(), over);
  return 0;
}
