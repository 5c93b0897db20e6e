// What each remote address holds of the viewer server: its connections still reading, answering or
// awaiting a request (the request pool), its WebSocket and MJPEG streams (the stream pool), and a
// token bucket of its requests. Each pool is capped per address and in all, so that one address
// cannot take the server from the others. Thread-safe: one mutex, taken once per connection and
// once per request. No Boost here: addresses come in as text (see PeerKey in viewer_server.cpp).
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <utility>

#include "hrisim/net/viewer_server.h"

namespace hrisim::net::detail {

enum class PeerPool { kRequest, kStream };

class PeerTable {
 public:
  using Clock = std::chrono::steady_clock;

  /// Takes the caps and the request rate from `options`.
  explicit PeerTable(const ViewerOptions& options);
  PeerTable(const PeerTable&) = delete;
  PeerTable& operator=(const PeerTable&) = delete;

  /// Counts a connection of `peer` in `pool`: 0 when admitted, 429 when that peer holds its share
  /// of the pool already, 503 when the pool is full. `evicted`: one of the peer's connections is
  /// being closed to make room, so it may go over its share until then (to twice its share).
  int Admit(const std::string& peer, PeerPool pool, Clock::time_point now = Clock::now(),
            bool evicted = false);
  /// Uncounts a connection that Admit admitted.
  void Release(const std::string& peer, PeerPool pool);
  /// Takes one request out of the peer's bucket: false when it is empty (the request gets 429).
  bool TakeRequest(const std::string& peer, Clock::time_point now = Clock::now());
  /// Connections counted in `pool`, all peers.
  std::size_t count(PeerPool pool) const;
  /// Connections of `peer` counted in `pool`.
  std::size_t count(const std::string& peer, PeerPool pool) const;
  /// Addresses the table remembers (with connections, or with a bucket still refilling).
  std::size_t peers() const;

 private:
  struct Peer {
    std::size_t requests = 0, streams = 0;
    double tokens = 0.0;
    Clock::time_point refilled{};
  };
  Peer& Find(const std::string& peer, Clock::time_point now);
  void Refill(Peer& p, Clock::time_point now) const;
  void Sweep(Clock::time_point now);

  const std::size_t max_[2], max_per_peer_[2];
  const double rate_, burst_;
  mutable std::mutex mutex_;  // lock order: a leaf (nothing is taken under it)
  std::map<std::string, Peer> peers_;
  std::size_t total_[2] = {0, 0};
  std::size_t sweep_above_ = 1024;
};

/// One admitted connection of a peer, uncounted when destroyed.
class PeerSlot {
 public:
  PeerSlot(PeerTable& table, std::string peer, PeerPool pool)
      : table_(table), peer_(std::move(peer)), pool_(pool) {}
  ~PeerSlot() { table_.Release(peer_, pool_); }
  PeerSlot(const PeerSlot&) = delete;
  PeerSlot& operator=(const PeerSlot&) = delete;
  /// The peer's address as the table knows it.
  const std::string& peer() const { return peer_; }

 private:
  PeerTable& table_;
  std::string peer_;
  PeerPool pool_;
};

}  // namespace hrisim::net::detail
