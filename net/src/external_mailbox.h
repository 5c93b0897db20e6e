// Lock-free mailboxes of the external law: the newest state from the sim thread to the writer
// thread (a triple buffer), and the controller's recent commands from the DDS listener to the
// sim thread (a ring of sequence-locked slots). Neither side ever waits or allocates.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace hrisim::net::detail {

/// One writer and one reader hand over the newest value of a plain struct T: the writer fills
/// back() and publishes it, the reader takes the newest published one into front().
template <typename T>
class TripleBuffer {
 public:
  /// The writer's buffer.
  T& back() { return buffers_[back_]; }
  /// Makes back() the newest value (writer).
  void Publish() { back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex; }
  /// Takes the newest value into front() if one was published since the last take (reader).
  bool Take() {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  /// The reader's buffer.
  const T& front() const { return buffers_[front_]; }

 private:
  static constexpr int kIndex = 3, kFresh = 4;
  std::array<T, 3> buffers_{};
  std::atomic<int> middle_{1};
  int back_ = 0, front_ = 2;
};

/// A command as the sim thread reads it: the stamp of the state it answers (sim time, ns) and the
/// joint torques in URDF joint order (N m).
struct CommandSample {
  std::int64_t stamp_ns = 0;
  std::array<double, 7> tau{};
};

/// The last kSlots commands in arrival order, numbered from 0. One writer at a time (the caller
/// serialises writers); readers on any thread check that a slot still holds the number they ask
/// for and was not being written while they read it.
class CommandRing {
 public:
  static constexpr std::uint64_t kSlots = 16;

  /// Appends `c` as number head() (writer).
  void Push(const CommandSample& c) {
    const std::uint64_t i = head_.load(std::memory_order_relaxed);
    Slot& s = slots_[i % kSlots];
    const std::uint32_t seq = s.seq.load(std::memory_order_relaxed);
    s.seq.store(seq + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    s.index.store(i, std::memory_order_relaxed);
    s.stamp_ns.store(c.stamp_ns, std::memory_order_relaxed);
    for (int j = 0; j < 7; ++j) s.tau[j].store(c.tau[j], std::memory_order_relaxed);
    s.seq.store(seq + 2, std::memory_order_release);
    head_.store(i + 1, std::memory_order_release);
  }
  /// The number the next command will get (commands 0 .. head() - 1 have arrived).
  std::uint64_t head() const { return head_.load(std::memory_order_acquire); }
  /// Command number `i` into `out`; false when it was overwritten (or torn on every try).
  bool Read(std::uint64_t i, CommandSample& out) const {
    const Slot& s = slots_[i % kSlots];
    for (int attempt = 0; attempt < 4; ++attempt) {
      const std::uint32_t before = s.seq.load(std::memory_order_acquire);
      if (before & 1u) continue;
      const std::uint64_t index = s.index.load(std::memory_order_relaxed);
      out.stamp_ns = s.stamp_ns.load(std::memory_order_relaxed);
      for (int j = 0; j < 7; ++j) out.tau[j] = s.tau[j].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (s.seq.load(std::memory_order_relaxed) == before) return index == i;
    }
    return false;
  }

 private:
  struct Slot {
    std::atomic<std::uint32_t> seq{0};
    std::atomic<std::uint64_t> index{~std::uint64_t{0}};
    std::atomic<std::int64_t> stamp_ns{0};
    std::array<std::atomic<double>, 7> tau{};
  };
  std::array<Slot, kSlots> slots_{};
  std::atomic<std::uint64_t> head_{0};
};

}  // namespace hrisim::net::detail
