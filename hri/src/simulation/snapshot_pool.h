// The snapshots of a live session, made once and used again (live_session.cpp): the sim thread
// fills a free one in place and shares it; the shared_ptr that readers get keeps its reference
// count in the pool's own storage (a control block placed there by an allocator of the pool), so
// neither sharing a snapshot nor dropping its last reference allocates or frees. A snapshot is
// free again once its last reference is gone, on whichever thread drops it (a release store,
// which the sim thread's Acquire reads with acquire). The pool outlives the live session while a
// reader still holds one of its snapshots.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <string>

#include "hrisim/hri/simulation/snapshot.h"

namespace hrisim::hri::detail {

class SnapshotPool {
 public:
  /// One snapshot of the pool.
  struct Entry {
    Snapshot snapshot;
    std::string spare_reflex_name;  // the reflex's name while the snapshot shows none
    std::atomic<bool> free{true};
    alignas(std::max_align_t) unsigned char block[128];  // the shared_ptr's control block
  };
  /// The entries, shared by the pool and every snapshot out (snapshot.cpp).
  struct Storage;

  /// `size` snapshots, each with room for `pushes` push views and for texts (the scenario's name,
  /// the teleoperation message, a reflex's name) of `text` characters.
  SnapshotPool(std::size_t size, std::size_t pushes, std::size_t text);

  /// A free snapshot to fill in place (one thread: the sim thread), or nullptr while readers hold
  /// every one.
  Entry* Acquire();
  /// The snapshot of `entry` (from Acquire, filled) shared; free again once the last reference
  /// is gone.
  std::shared_ptr<const Snapshot> Share(Entry& entry);
  /// Snapshots in the pool.
  std::size_t size() const;

 private:
  std::shared_ptr<Storage> storage_;
  std::size_t next_ = 0;  // where Acquire looks first
};

}  // namespace hrisim::hri::detail
