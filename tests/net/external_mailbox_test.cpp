// The external law's lock-free mailboxes (net/src/external_mailbox.h), without DDS: a reader on
// another thread never sees a torn value, always the newest published one, and a ring slot that
// was overwritten is reported as gone.
#include "external_mailbox.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace hrisim::net::detail {
namespace {

struct Value {
  std::int64_t n = 0;
  std::array<double, 16> copies{};  // each equal to n
};

TEST(TripleBuffer, TheReaderTakesTheNewestWholeValue) {
  TripleBuffer<Value> box;
  EXPECT_FALSE(box.Take());
  constexpr std::int64_t kValues = 200000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::int64_t n = 1; n <= kValues; ++n) {
      Value& v = box.back();
      v.n = n;
      v.copies.fill(static_cast<double>(n));
      box.Publish();
    }
    done = true;
  });
  std::int64_t last = 0, takes = 0;
  bool whole = true, increasing = true;
  for (;;) {
    const bool finished = done.load();  // read before the take: nothing is published after it
    if (box.Take()) {
      const Value& v = box.front();
      for (const double c : v.copies) whole = whole && c == static_cast<double>(v.n);
      increasing = increasing && v.n > last;
      last = v.n;
      ++takes;
    } else if (finished) {
      break;
    }
  }
  writer.join();
  EXPECT_TRUE(whole);
  EXPECT_TRUE(increasing);
  EXPECT_EQ(last, kValues);  // the last value published is the last one taken
  EXPECT_GT(takes, 0);
}

TEST(CommandRing, ReadsAreWholeAndOverwrittenSlotsAreGone) {
  CommandRing ring;
  CommandSample c;
  EXPECT_EQ(ring.head(), 0u);
  EXPECT_FALSE(ring.Read(0, c));
  // The writer goes on until the reader has read 1000 commands while it wrote (or a cap).
  constexpr std::uint64_t kMaxCommands = 50000000;
  std::atomic<std::uint64_t> reads{0}, pushed{0};
  std::atomic<bool> done{false};
  std::thread writer([&] {
    std::uint64_t i = 0;
    for (; i < kMaxCommands && (i < 1000 || reads.load(std::memory_order_relaxed) < 1000); ++i) {
      CommandSample s;
      s.stamp_ns = static_cast<std::int64_t>(i) * 2000000;
      s.tau.fill(static_cast<double>(i));
      ring.Push(s);
    }
    pushed = i;
    done = true;
  });
  bool whole = true;
  while (!done) {
    const std::uint64_t head = ring.head();
    if (head == 0) continue;
    if (ring.Read(head - 1, c)) {
      reads.fetch_add(1, std::memory_order_relaxed);
      whole = whole && c.stamp_ns == static_cast<std::int64_t>(head - 1) * 2000000;
      for (const double t : c.tau) whole = whole && t == static_cast<double>(head - 1);
    }
  }
  writer.join();
  const std::uint64_t commands = pushed;
  EXPECT_TRUE(whole);
  EXPECT_GE(reads.load(), 1000u);
  EXPECT_EQ(ring.head(), commands);
  ASSERT_TRUE(ring.Read(commands - 1, c));
  EXPECT_EQ(c.tau[6], static_cast<double>(commands - 1));
  ASSERT_TRUE(ring.Read(commands - CommandRing::kSlots, c));       // the oldest still held
  EXPECT_FALSE(ring.Read(commands - CommandRing::kSlots - 1, c));  // overwritten
}

}  // namespace
}  // namespace hrisim::net::detail
