// The counting of counting_allocator.h: in plain builds the replaced operator new and delete and
// malloc and free; in sanitizer builds, whose runtimes own those functions, the sanitizers'
// allocation hooks (every malloc and operator new, and every free and delete, reach them). The
// counters are process-wide by necessity (the allocation functions are); only threads that opted
// in are counted, through a thread_local flag that only its own thread reads and writes.
#include "counting_allocator.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HRISIM_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define HRISIM_SANITIZED 1
#endif
#endif

#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

#if defined(HRISIM_SANITIZED)
#include <sanitizer/allocator_interface.h>
#endif

namespace {

std::atomic<std::uint64_t> g_allocations{0};
std::atomic<std::uint64_t> g_frees{0};
thread_local bool t_counting = false;
// Set while a counted call runs: malloc called from inside operator new counts once.
thread_local bool t_inside = false;

// HRISIM_ALLOCATION_BACKTRACE=1 in the environment prints the stack of every counted allocation
// and free to stderr (to find what allocated; backtrace() is warmed up before any count).
const bool g_print_stacks = [] {
  const char* v = std::getenv("HRISIM_ALLOCATION_BACKTRACE");
  if (v == nullptr || v[0] != '1') return false;
  void* frames[4];
  backtrace(frames, 4);
  return true;
}();

void PrintStack(const char* what) {
  if (!g_print_stacks) return;
  t_inside = true;
  void* frames[32];
  const int n = backtrace(frames, 32);
  (void)!write(2, what, __builtin_strlen(what));
  backtrace_symbols_fd(frames, n, 2);
  t_inside = false;
}

void CountAllocation() {
  if (t_counting && !t_inside) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    PrintStack("counted allocation:\n");
  }
}
void CountFree() {
  if (t_counting && !t_inside) {
    g_frees.fetch_add(1, std::memory_order_relaxed);
    PrintStack("counted free:\n");
  }
}

}  // namespace

#if defined(HRISIM_SANITIZED)

namespace {
void OnAllocation(const volatile void*, std::size_t) { CountAllocation(); }
void OnFree(const volatile void*) { CountFree(); }
const int kHooksInstalled = __sanitizer_install_malloc_and_free_hooks(OnAllocation, OnFree);
}  // namespace

#else

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  CountAllocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  CountAllocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  CountAllocation();
  return __libc_realloc(p, size);
}
void free(void* p) {
  if (p != nullptr) CountFree();
  __libc_free(p);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  CountAllocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  CountAllocation();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  CountAllocation();
  return __libc_memalign(alignment, size);
}
}

namespace {

void* Allocate(std::size_t size) {
  CountAllocation();
  t_inside = true;
  void* p = std::malloc(size == 0 ? 1 : size);
  t_inside = false;
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

void* AllocateAligned(std::size_t size, std::align_val_t alignment) {
  CountAllocation();
  t_inside = true;
  const std::size_t a = static_cast<std::size_t>(alignment);
  void* p = nullptr;
  const int rc = ::posix_memalign(&p, a < sizeof(void*) ? sizeof(void*) : a, size == 0 ? 1 : size);
  t_inside = false;
  if (rc != 0 || p == nullptr) throw std::bad_alloc();
  return p;
}

void Release(void* p) {
  if (p == nullptr) return;
  CountFree();
  t_inside = true;
  std::free(p);
  t_inside = false;
}

}  // namespace

void* operator new(std::size_t size) { return Allocate(size); }
void* operator new[](std::size_t size) { return Allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return Allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return Allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t a) { return AllocateAligned(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return AllocateAligned(size, a); }
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return AllocateAligned(size, a);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return AllocateAligned(size, a);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { Release(p); }
void operator delete[](void* p) noexcept { Release(p); }
void operator delete(void* p, std::size_t) noexcept { Release(p); }
void operator delete[](void* p, std::size_t) noexcept { Release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { Release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { Release(p); }
void operator delete(void* p, std::align_val_t) noexcept { Release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { Release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { Release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { Release(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { Release(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { Release(p); }

#endif  // HRISIM_SANITIZED

namespace hrisim::test {

void CountOnThisThread(bool on) { t_counting = on; }

AllocationCounts CountedAllocations() {
  return AllocationCounts{g_allocations.load(std::memory_order_relaxed),
                          g_frees.load(std::memory_order_relaxed)};
}

void ResetAllocationCounts() {
  g_allocations.store(0, std::memory_order_relaxed);
  g_frees.store(0, std::memory_order_relaxed);
}

bool CountsMalloc() {
#if defined(HRISIM_SANITIZED)
  return kHooksInstalled != 0;
#else
  return true;
#endif
}

}  // namespace hrisim::test
