// A lock-free pool of fixed-size blocks in size classes, for Bullet's allocations: the collision
// algorithms and pair caches Bullet makes when two bounding boxes begin to overlap come from
// here, so a step that meets a new pair takes no lock and calls no malloc. Any thread may
// allocate and free (each class is a Treiber stack with a tagged head; the links live beside the
// blocks, not in them). A request larger than the largest class, or one whose class is empty,
// falls back to std::malloc, and std::free takes back what the pool does not own.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace hrisim::physics::detail {

/// One size class: `count` blocks of `size` bytes (a multiple of 16).
struct BlockClass {
  std::size_t size = 0;
  std::uint32_t count = 0;
};

/// The pool's figures since it was made.
struct BlockPoolCounts {
  std::uint64_t pooled = 0;    ///< allocations served from a class
  std::uint64_t fallback = 0;  ///< allocations passed to std::malloc (too large, or class empty)
};

/// Blocks in size classes over one arena, allocated once at construction.
class BlockPool {
 public:
  /// Classes in increasing size; throws std::invalid_argument on an empty list, a size that is
  /// not a positive multiple of 16 or not increasing, or a count of 0.
  explicit BlockPool(const std::vector<BlockClass>& classes);
  BlockPool(const BlockPool&) = delete;
  BlockPool& operator=(const BlockPool&) = delete;

  /// `size` bytes aligned to 16, from the smallest class that holds it; never null but where
  /// std::malloc fails. Any thread; lock-free.
  void* Allocate(std::size_t size) noexcept;
  /// Takes back a block of Allocate (or, outside the arena, frees it with std::free). Any thread.
  void Free(void* block) noexcept;
  /// True when `block` lies in the arena.
  bool Owns(const void* block) const noexcept;
  /// The counts so far (relaxed reads).
  BlockPoolCounts counts() const noexcept;

 private:
  struct Class {
    std::size_t size = 0;
    std::uint32_t count = 0;
    std::byte* first = nullptr;                          // the class's blocks in the arena
    std::unique_ptr<std::atomic<std::uint32_t>[]> next;  // per block: the next free one + 1
    std::atomic<std::uint64_t> head{0};  // tag << 32 | (first free block + 1); 0: empty
  };
  std::unique_ptr<std::byte[]> arena_;
  std::byte* arena_end_ = nullptr;
  std::unique_ptr<Class[]> classes_;
  std::size_t class_count_ = 0;
  std::atomic<std::uint64_t> pooled_{0}, fallback_{0};
};

/// The size classes Bullet's allocations get: 32 B to 16 KiB (about 24 MiB of address space,
/// touched only as blocks are used).
std::vector<BlockClass> BulletBlockClasses();

/// Routes Bullet's allocations (btAlignedAlloc) through one process-wide BlockPool of
/// BulletBlockClasses(); the first call installs it, later calls return the same pool. Blocks
/// Bullet allocated before stay valid: the pool frees what it does not own with std::free.
BlockPool& InstallBulletBlockPool();

}  // namespace hrisim::physics::detail
