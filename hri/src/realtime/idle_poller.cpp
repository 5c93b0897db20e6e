#include "hrisim/hri/realtime/idle_poller.h"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <future>
#include <sstream>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace hrisim::hri {
namespace {

// Tells the core that this is a spin loop (lower power, no penalty for the sibling hyperthread).
inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

}  // namespace

struct IdlePoller::Spinner {
  int cpu = -1;
  pid_t tid = 0;
  std::string error;  // empty when pinned and at SCHED_IDLE
  std::thread thread;
};

std::vector<int> IdlePoller::AllowedCpus() {
  std::vector<int> cpus;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  return cpus;
}

IdlePoller::IdlePoller(const std::vector<int>& cpus) {
  for (int cpu : cpus) {
    auto spinner = std::make_unique<Spinner>();
    spinner->cpu = cpu;
    std::promise<void> ready;
    std::future<void> started = ready.get_future();
    Spinner* s = spinner.get();
    s->thread = std::thread([this, s, ready = std::move(ready)]() mutable {
      // The policy first: the thread must never spin at the creator's priority.
      sched_param param{};
      if (int rc = pthread_setschedparam(pthread_self(), SCHED_IDLE, &param); rc != 0) {
        s->error = std::string("SCHED_IDLE: ") + std::strerror(rc);
      } else if (s->cpu < 0 || s->cpu >= CPU_SETSIZE) {
        s->error = "CPU " + std::to_string(s->cpu) + " outside [0, " +
                   std::to_string(CPU_SETSIZE - 1) + "]";
      } else {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(s->cpu, &set);
        if (int err = pthread_setaffinity_np(pthread_self(), sizeof(set), &set); err != 0) {
          s->error = "CPU " + std::to_string(s->cpu) + ": " + std::strerror(err);
        }
      }
      s->tid = static_cast<pid_t>(gettid());
      const bool spin = s->error.empty();
      ready.set_value();
      if (!spin) return;
      while (!stop_.load(std::memory_order_relaxed)) CpuRelax();
    });
    started.wait();
    spinners_.push_back(std::move(spinner));
  }
}

IdlePoller::~IdlePoller() {
  stop_ = true;
  for (auto& spinner : spinners_) {
    if (spinner->thread.joinable()) spinner->thread.join();
  }
}

std::vector<pid_t> IdlePoller::thread_ids() const {
  std::vector<pid_t> ids;
  for (const auto& spinner : spinners_) {
    if (spinner->error.empty()) ids.push_back(spinner->tid);
  }
  return ids;
}

std::string IdlePoller::status() const {
  std::ostringstream out;
  std::size_t running = 0;
  std::string cpus, errors;
  for (const auto& spinner : spinners_) {
    if (spinner->error.empty()) {
      cpus += (running++ ? ", " : "") + std::to_string(spinner->cpu);
    } else {
      errors += "; " + spinner->error;
    }
  }
  out << "idle poll: " << running << (running == 1 ? " CPU" : " CPUs");
  if (running > 0) out << " (" << cpus << "), SCHED_IDLE";
  out << errors;
  return out.str();
}

}  // namespace hrisim::hri
