// The block pool under Bullet's allocations: blocks of the right class, aligned and disjoint;
// the fallback to malloc when a class runs dry or a request is too large; many threads
// allocating and freeing at once (every block handed out once at a time, checked by writing a
// thread's mark into it and reading it back); and Bullet's own allocations landing in the pool.
#include "../../physics/src/block_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "hrisim/physics/bullet_world.h"

namespace hrisim::physics::detail {
namespace {

TEST(BlockPool, RefusesBadClasses) {
  EXPECT_THROW(BlockPool({}), std::invalid_argument);
  EXPECT_THROW(BlockPool({{24, 4}}), std::invalid_argument);           // not a multiple of 16
  EXPECT_THROW(BlockPool({{64, 4}, {32, 4}}), std::invalid_argument);  // not increasing
  EXPECT_THROW(BlockPool({{32, 0}}), std::invalid_argument);
}

TEST(BlockPool, ServesEachClassThenFallsBack) {
  BlockPool pool({{32, 3}, {128, 2}});
  std::set<void*> blocks;
  for (int i = 0; i < 3; ++i) {
    void* p = pool.Allocate(20);
    ASSERT_TRUE(pool.Owns(p));
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 16, 0u);
    blocks.insert(p);
  }
  EXPECT_EQ(blocks.size(), 3u);
  // The 32-byte class is dry: the next small request goes to malloc, not to a larger class.
  void* spilled = pool.Allocate(20);
  EXPECT_FALSE(pool.Owns(spilled));
  void* mid = pool.Allocate(100);
  EXPECT_TRUE(pool.Owns(mid));
  void* large = pool.Allocate(4096);
  EXPECT_FALSE(pool.Owns(large));
  EXPECT_EQ(pool.counts().pooled, 4u);
  EXPECT_EQ(pool.counts().fallback, 2u);
  pool.Free(spilled);
  pool.Free(large);
  pool.Free(nullptr);
  // A freed block is served again.
  void* first = *blocks.begin();
  pool.Free(first);
  EXPECT_EQ(pool.Allocate(32), first);
  for (void* p : blocks) pool.Free(p);
  pool.Free(mid);
}

TEST(BlockPool, ThreadsNeverShareABlock) {
  BlockPool pool({{64, 64}, {256, 16}});
  constexpr int kThreads = 4, kRounds = 20000;
  std::atomic<int> clashes{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      std::vector<void*> held;
      for (int r = 0; r < kRounds; ++r) {
        const std::size_t size = (r % 3 == 0) ? 200 : 48;
        void* p = pool.Allocate(size);
        std::memset(p, t + 1, size);
        held.push_back(p);
        if (held.size() > 8 || r % 5 == 0) {
          void* q = held.front();
          held.erase(held.begin());
          const unsigned char* bytes = static_cast<const unsigned char*>(q);
          if (bytes[0] != t + 1 || bytes[47] != t + 1) clashes.fetch_add(1);
          pool.Free(q);
        }
      }
      for (void* q : held) pool.Free(q);
    });
  }
  for (std::thread& th : threads) th.join();
  EXPECT_EQ(clashes.load(), 0);
  EXPECT_GT(pool.counts().pooled, 0u);
  // Every block is back: the whole class can be taken again.
  std::set<void*> all;
  for (int i = 0; i < 64; ++i) {
    void* p = pool.Allocate(64);
    EXPECT_TRUE(pool.Owns(p));
    all.insert(p);
  }
  EXPECT_EQ(all.size(), 64u);
  for (void* p : all) pool.Free(p);
}

TEST(BlockPool, ABulletWorldAllocatesFromTheInstalledPool) {
  BlockPool& pool = InstallBulletBlockPool();
  EXPECT_EQ(&pool, &InstallBulletBlockPool());
  const std::uint64_t before = pool.counts().pooled;
  WorldOptions options;
  options.urdf_path = HRISIM_ASSETS_DIR "/lwr4/lwr4.urdf";
  {
    BulletWorld world(options);
    for (int i = 0; i < 10; ++i) world.Step();
  }
  // Building the multibody, its colliders and the solver's arrays takes hundreds of blocks.
  EXPECT_GT(pool.counts().pooled, before + 100);
}

}  // namespace
}  // namespace hrisim::physics::detail
