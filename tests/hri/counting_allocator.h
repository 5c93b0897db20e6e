// A counting allocator for a test binary: counting_allocator.cpp replaces the global operator new
// and delete (every form) and malloc, calloc, realloc and free (in a sanitizer build, whose runtime
// owns them, it installs the sanitizer's allocation hooks instead), and counts the allocations
// and frees made by threads that opted in. A thread opts in with CountOnThisThread(true) (a
// thread_local flag: other threads are never counted).
#pragma once

#include <cstdint>

namespace hrisim::test {

/// Allocations and frees counted so far.
struct AllocationCounts {
  std::uint64_t allocations = 0;
  std::uint64_t frees = 0;
};

/// Counts (or stops counting) the calling thread's allocations and frees.
void CountOnThisThread(bool on);
/// The counts since the last ResetAllocationCounts (any thread).
AllocationCounts CountedAllocations();
/// Sets the counts to zero.
void ResetAllocationCounts();
/// True when malloc and free are counted too (always, but where a sanitizer refused its hooks).
bool CountsMalloc();

}  // namespace hrisim::test
