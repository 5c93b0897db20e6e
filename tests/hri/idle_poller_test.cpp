// IdlePoller: one spinning thread per CPU, pinned, at SCHED_IDLE; gone with the poller; bad CPUs
// reported instead of spun on; a normal thread on the same CPU keeps its share of it.
#include "hrisim/hri/realtime/idle_poller.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace hrisim::hri {
namespace {

std::size_t ThreadsOfThisProcess() {
  std::size_t n = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
    (void)entry;
    ++n;
  }
  return n;
}

// The state letter of /proc/self/task/TID/stat (R: running or runnable).
char ThreadState(pid_t tid) {
  std::ifstream in("/proc/self/task/" + std::to_string(tid) + "/stat");
  std::string line;
  std::getline(in, line);
  const std::size_t paren = line.rfind(')');
  return paren == std::string::npos || paren + 2 >= line.size() ? '?' : line[paren + 2];
}

TEST(IdlePoller, OneSpinnerPerAllowedCpuPinnedAtSchedIdle) {
  const std::vector<int> cpus = IdlePoller::AllowedCpus();
  ASSERT_FALSE(cpus.empty());
  // A thread first, so that helper threads a runtime starts with the first one (TSan's) are in
  // the count before.
  std::thread([] {}).join();
  const std::size_t before = ThreadsOfThisProcess();
  {
    IdlePoller poller;
    const std::vector<pid_t> ids = poller.thread_ids();
    ASSERT_EQ(ids.size(), cpus.size()) << poller.status();
    EXPECT_EQ(ThreadsOfThisProcess(), before + cpus.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      EXPECT_EQ(sched_getscheduler(ids[i]), SCHED_IDLE) << "thread " << ids[i];
      cpu_set_t set;
      CPU_ZERO(&set);
      ASSERT_EQ(sched_getaffinity(ids[i], sizeof(set), &set), 0);
      EXPECT_EQ(CPU_COUNT(&set), 1);
      EXPECT_TRUE(CPU_ISSET(cpus[i], &set)) << "thread " << ids[i] << " not on CPU " << cpus[i];
      EXPECT_EQ(ThreadState(ids[i]), 'R') << "a spinner never sleeps";
    }
    EXPECT_NE(poller.status().find(std::to_string(cpus.size()) + " CPU"), std::string::npos)
        << poller.status();
    EXPECT_NE(poller.status().find("SCHED_IDLE"), std::string::npos);
  }
  EXPECT_EQ(ThreadsOfThisProcess(), before) << "the spinners end with the poller";
}

TEST(IdlePoller, CpusOutsideTheMaskAreReportedNotSpunOn) {
  const IdlePoller poller({-1, CPU_SETSIZE - 1});
  EXPECT_TRUE(poller.thread_ids().empty());
  const std::string status = poller.status();
  EXPECT_NE(status.find("0 CPUs"), std::string::npos) << status;
  EXPECT_NE(status.find("CPU -1 outside [0, 1023]"), std::string::npos) << status;
  EXPECT_NE(status.find("CPU " + std::to_string(CPU_SETSIZE - 1) + ": Invalid argument"),
            std::string::npos)
      << status;
}

// CPU time a normal thread pinned to `cpu` gets over `wall` of busy looping, s.
double CpuTimeOfABusyThread(int cpu, std::chrono::milliseconds wall) {
  double cpu_time = 0.0;
  std::thread worker([&] {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    const auto end = std::chrono::steady_clock::now() + wall;
    volatile unsigned long sink = 0;
    while (std::chrono::steady_clock::now() < end) sink = sink + 1;
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    cpu_time = static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  });
  worker.join();
  return cpu_time;
}

TEST(IdlePoller, ANormalThreadKeepsItsCpu) {
  // SCHED_IDLE has a weight of 3 against 1024 for a nice-0 thread: the worker should get over
  // 99 % of what it gets alone. Best of 3 against best of 3, at least 80 % of it, so that another
  // process taking the CPU during one measurement does not decide the test.
  const int cpu = IdlePoller::AllowedCpus().front();
  const auto wall = std::chrono::milliseconds(200);
  double alone = 0.0, beside = 0.0;
  for (int i = 0; i < 3; ++i) alone = std::max(alone, CpuTimeOfABusyThread(cpu, wall));
  {
    IdlePoller poller({cpu});
    ASSERT_EQ(poller.thread_ids().size(), 1u) << poller.status();
    for (int i = 0; i < 3; ++i) beside = std::max(beside, CpuTimeOfABusyThread(cpu, wall));
  }
  EXPECT_GT(alone, 0.1) << "the worker barely ran on its own";
  EXPECT_GE(beside, 0.8 * alone) << "alone " << alone << " s, beside the spinner " << beside
                                 << " s";
}

}  // namespace
}  // namespace hrisim::hri
