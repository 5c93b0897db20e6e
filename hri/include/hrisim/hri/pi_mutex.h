// A mutex with priority inheritance, for locks that the real-time sim thread shares with
// ordinary threads (viewer, DDS, renderer).
#pragma once

#include <pthread.h>

namespace hrisim::hri {

/// A Lockable mutex with PTHREAD_PRIO_INHERIT: while an ordinary thread holds it and the
/// SCHED_FIFO sim thread waits for it, the holder runs at the sim thread's priority, so a loaded
/// machine cannot park the holder (and with it the sim thread) behind other work for a timeslice.
class PriorityInheritanceMutex {
 public:
  PriorityInheritanceMutex() {
    pthread_mutexattr_t attributes;
    pthread_mutexattr_init(&attributes);
    pthread_mutexattr_setprotocol(&attributes, PTHREAD_PRIO_INHERIT);
    pthread_mutex_init(&mutex_, &attributes);
    pthread_mutexattr_destroy(&attributes);
  }
  ~PriorityInheritanceMutex() { pthread_mutex_destroy(&mutex_); }
  PriorityInheritanceMutex(const PriorityInheritanceMutex&) = delete;
  PriorityInheritanceMutex& operator=(const PriorityInheritanceMutex&) = delete;

  /// Blocks until the calling thread holds the mutex.
  void lock() { pthread_mutex_lock(&mutex_); }
  /// Releases it (the caller must hold it).
  void unlock() { pthread_mutex_unlock(&mutex_); }
  /// Takes it if free; true when taken.
  bool try_lock() { return pthread_mutex_trylock(&mutex_) == 0; }

 private:
  pthread_mutex_t mutex_;
};

}  // namespace hrisim::hri
