// Real-time support: the named scheduling priorities of hrisim's threads.
#pragma once

namespace hrisim::hri {

/// SCHED_FIFO priority of the sim thread (the tick loop): above every other hrisim thread.
inline constexpr int kSimThreadPriority = 10;
/// SCHED_FIFO priority of the DDS publisher thread: below the sim thread, above ordinary work.
inline constexpr int kDdsPublisherPriority = 5;

/// Asks for SCHED_FIFO at `priority` on the calling thread; true if granted, false (the default
/// policy kept) where the process may not.
bool TryFifoPriority(int priority);

/// The sim thread's request: TryFifoPriority(kSimThreadPriority).
inline bool TrySimThreadPriority() { return TryFifoPriority(kSimThreadPriority); }

}  // namespace hrisim::hri
