#include "block_pool.h"

#include <LinearMath/btAlignedAllocator.h>

#include <cstdlib>
#include <stdexcept>

namespace hrisim::physics::detail {

namespace {

constexpr std::uint64_t kIndexMask = 0xffffffffull;

}  // namespace

BlockPool::BlockPool(const std::vector<BlockClass>& classes) {
  if (classes.empty()) throw std::invalid_argument("BlockPool: no size class");
  std::size_t total = 0;
  for (std::size_t c = 0; c < classes.size(); ++c) {
    const BlockClass& k = classes[c];
    if (k.size == 0 || k.size % 16 != 0 || (c > 0 && k.size <= classes[c - 1].size)) {
      throw std::invalid_argument("BlockPool: class sizes must be increasing multiples of 16");
    }
    if (k.count == 0 || k.count == 0xffffffffu) {
      throw std::invalid_argument("BlockPool: a class needs 1 to 2^32 - 2 blocks");
    }
    total += k.size * k.count;
  }
  arena_.reset(new std::byte[total]);  // not zeroed: a page is touched when a block on it is used
  arena_end_ = arena_.get() + total;
  class_count_ = classes.size();
  classes_ = std::make_unique<Class[]>(class_count_);
  std::byte* at = arena_.get();
  for (std::size_t c = 0; c < class_count_; ++c) {
    Class& k = classes_[c];
    k.size = classes[c].size;
    k.count = classes[c].count;
    k.first = at;
    at += k.size * k.count;
    k.next = std::make_unique<std::atomic<std::uint32_t>[]>(k.count);
    for (std::uint32_t i = 0; i < k.count; ++i) {
      k.next[i].store(i + 1 < k.count ? i + 2 : 0, std::memory_order_relaxed);
    }
    k.head.store(1, std::memory_order_release);
  }
}

void* BlockPool::Allocate(std::size_t size) noexcept {
  for (std::size_t c = 0; c < class_count_; ++c) {
    Class& k = classes_[c];
    if (size > k.size) continue;
    std::uint64_t head = k.head.load(std::memory_order_acquire);
    while ((head & kIndexMask) != 0) {
      const std::uint32_t index = static_cast<std::uint32_t>(head & kIndexMask) - 1;
      // A stale read (the block taken meanwhile) is harmless: the tag makes the exchange fail.
      const std::uint64_t next = k.next[index].load(std::memory_order_relaxed);
      const std::uint64_t taken = (((head >> 32) + 1) << 32) | next;
      if (k.head.compare_exchange_weak(head, taken, std::memory_order_acq_rel,
                                       std::memory_order_acquire)) {
        pooled_.fetch_add(1, std::memory_order_relaxed);
        return k.first + static_cast<std::size_t>(index) * k.size;
      }
    }
    break;  // the class is empty: std::malloc rather than a larger class's block
  }
  fallback_.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}

void BlockPool::Free(void* block) noexcept {
  if (block == nullptr) return;
  if (!Owns(block)) {
    std::free(block);
    return;
  }
  std::byte* p = static_cast<std::byte*>(block);
  for (std::size_t c = class_count_; c-- > 0;) {
    Class& k = classes_[c];
    if (p < k.first) continue;
    const std::uint32_t index = static_cast<std::uint32_t>((p - k.first) / k.size);
    std::uint64_t head = k.head.load(std::memory_order_relaxed);
    for (;;) {
      k.next[index].store(static_cast<std::uint32_t>(head & kIndexMask), std::memory_order_relaxed);
      const std::uint64_t pushed = (((head >> 32) + 1) << 32) | (index + 1);
      if (k.head.compare_exchange_weak(head, pushed, std::memory_order_release,
                                       std::memory_order_relaxed)) {
        return;
      }
    }
  }
}

bool BlockPool::Owns(const void* block) const noexcept {
  const std::byte* p = static_cast<const std::byte*>(block);
  return p >= arena_.get() && p < arena_end_;
}

BlockPoolCounts BlockPool::counts() const noexcept {
  return BlockPoolCounts{pooled_.load(std::memory_order_relaxed),
                         fallback_.load(std::memory_order_relaxed)};
}

std::vector<BlockClass> BulletBlockClasses() {
  std::vector<BlockClass> classes;
  for (std::size_t size = 32; size <= 16384; size *= 2) {
    classes.push_back(BlockClass{size, size <= 1024 ? 4096u : 512u});
  }
  return classes;
}

namespace {

// The one pool Bullet's allocator functions reach (they are plain function pointers). It is
// never destroyed: Bullet objects freed during the process's exit still find it.
BlockPool& BulletPool() {
  static BlockPool* const pool = new BlockPool(BulletBlockClasses());
  return *pool;
}

void* BulletAllocate(std::size_t size) { return BulletPool().Allocate(size); }
void BulletFree(void* block) { BulletPool().Free(block); }

}  // namespace

BlockPool& InstallBulletBlockPool() {
  static const bool installed = [] {
    BulletPool();
    btAlignedAllocSetCustom(&BulletAllocate, &BulletFree);
    return true;
  }();
  (void)installed;
  return BulletPool();
}

}  // namespace hrisim::physics::detail
