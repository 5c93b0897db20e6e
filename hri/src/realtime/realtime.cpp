#include "hrisim/hri/realtime/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace hrisim::hri {

bool TryFifoPriority(int priority) {
  sched_param param{};
  param.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
}

bool TryThreadNice(int nice) {
  // Linux keeps a nice value per thread: PRIO_PROCESS with a thread id sets that thread's.
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  return setpriority(PRIO_PROCESS, tid, nice) == 0;
}

}  // namespace hrisim::hri
