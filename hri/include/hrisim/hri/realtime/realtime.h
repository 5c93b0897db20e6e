// Real-time support: the named scheduling priorities of hrisim's threads.
#pragma once

namespace hrisim::hri {

/// SCHED_FIFO priority of the sim thread (the tick loop): above every other hrisim thread.
inline constexpr int kSimThreadPriority = 10;
/// SCHED_FIFO priority of the DDS publisher thread: below the sim thread, above ordinary work.
inline constexpr int kDdsPublisherPriority = 5;

/// Nice value of the render thread and the rasteriser threads it starts: ahead of ordinary work
/// (a browser on the same machine) but in the default policy, below every SCHED_FIFO thread.
inline constexpr int kRenderThreadNice = -10;

/// Sets the calling thread's nice value (threads it creates later inherit it); true if granted,
/// false (the value kept) where the process may not raise its priority.
bool TryThreadNice(int nice);

/// Asks for SCHED_FIFO at `priority` on the calling thread; true if granted, false (the default
/// policy kept) where the process may not.
bool TryFifoPriority(int priority);

/// The sim thread's request: TryFifoPriority(kSimThreadPriority).
inline bool TrySimThreadPriority() { return TryFifoPriority(kSimThreadPriority); }

}  // namespace hrisim::hri
