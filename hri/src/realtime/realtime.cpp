#include "hrisim/hri/realtime/realtime.h"

#include <pthread.h>
#include <sched.h>

namespace hrisim::hri {

bool TryFifoPriority(int priority) {
  sched_param param{};
  param.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
}

}  // namespace hrisim::hri
