// Keeps CPUs out of their idle halt, the user-space counterpart of the kernel's idle=poll: one
// thread per CPU, pinned to it, at the SCHED_IDLE policy, spinning on a pause instruction. Any
// other thread takes the CPU from it at once, and a real-time thread woken by a timer finds its
// CPU awake. On a virtual machine an idle CPU that halts can come back milliseconds late (the host
// has to run it again); `hrisim demo --idle-poll` uses this to hold the tick lateness down, at
// the cost of every CPU cycle nothing else wants.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace hrisim::hri {

class IdlePoller {
 public:
  /// Starts one spinning thread on each CPU of `cpus` (CPU numbers as sched_setaffinity takes
  /// them); returns once each runs pinned at SCHED_IDLE, or has given up on it (see status()).
  explicit IdlePoller(const std::vector<int>& cpus = AllowedCpus());
  /// Stops and joins the threads.
  ~IdlePoller();
  IdlePoller(const IdlePoller&) = delete;
  IdlePoller& operator=(const IdlePoller&) = delete;

  /// The CPUs this process may run on (its affinity mask), ascending.
  static std::vector<int> AllowedCpus();

  /// Kernel thread ids of the spinning threads (only those that are pinned and at SCHED_IDLE).
  std::vector<pid_t> thread_ids() const;
  /// One line for the terminal, e.g. "idle poll: 2 CPUs (0, 1), SCHED_IDLE".
  std::string status() const;

 private:
  struct Spinner;
  std::atomic<bool> stop_{false};
  std::vector<std::unique_ptr<Spinner>> spinners_;
};

}  // namespace hrisim::hri
