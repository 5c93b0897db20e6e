#include "peer_table.h"

#include <algorithm>

namespace hrisim::net::detail {
namespace {

int Index(PeerPool pool) { return pool == PeerPool::kRequest ? 0 : 1; }

}  // namespace

PeerTable::PeerTable(const ViewerOptions& options)
    : max_{options.max_requests, options.max_streams},
      max_per_peer_{options.max_requests_per_peer, options.max_streams_per_peer},
      rate_(options.requests_per_second),
      burst_(options.request_burst) {}

PeerTable::Peer& PeerTable::Find(const std::string& peer, Clock::time_point now) {
  auto it = peers_.find(peer);
  if (it == peers_.end()) {
    if (peers_.size() >= sweep_above_) Sweep(now);
    it = peers_.emplace(peer, Peer{}).first;
    it->second.tokens = burst_;
    it->second.refilled = now;
  }
  return it->second;
}

void PeerTable::Refill(Peer& p, Clock::time_point now) const {
  if (now <= p.refilled) return;
  p.tokens =
      std::min(burst_, p.tokens + rate_ * std::chrono::duration<double>(now - p.refilled).count());
  p.refilled = now;
}

// Forgets the peers without connections whose bucket is full again (they are as new); the next
// sweep waits until the table has doubled, so sweeps cost O(1) per admission on average.
void PeerTable::Sweep(Clock::time_point now) {
  for (auto it = peers_.begin(); it != peers_.end();) {
    Peer& p = it->second;
    Refill(p, now);
    if (p.requests == 0 && p.streams == 0 && p.tokens >= burst_) {
      it = peers_.erase(it);
    } else {
      ++it;
    }
  }
  sweep_above_ = std::max<std::size_t>(1024, 2 * peers_.size());
}

int PeerTable::Admit(const std::string& peer, PeerPool pool, Clock::time_point now, bool evicted) {
  const int i = Index(pool);
  std::lock_guard<std::mutex> lock(mutex_);
  Peer& p = Find(peer, now);
  std::size_t& held = i == 0 ? p.requests : p.streams;
  if (held >= (evicted ? 2 : 1) * max_per_peer_[i]) return 429;
  if (total_[i] >= max_[i]) return 503;
  ++held;
  ++total_[i];
  return 0;
}

void PeerTable::Release(const std::string& peer, PeerPool pool) {
  const int i = Index(pool);
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = peers_.find(peer);
  if (it == peers_.end()) return;
  std::size_t& held = i == 0 ? it->second.requests : it->second.streams;
  if (held == 0) return;
  --held;
  --total_[i];
}

bool PeerTable::TakeRequest(const std::string& peer, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  Peer& p = Find(peer, now);
  Refill(p, now);
  if (p.tokens < 1.0) return false;
  p.tokens -= 1.0;
  return true;
}

std::size_t PeerTable::count(PeerPool pool) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return total_[Index(pool)];
}

std::size_t PeerTable::count(const std::string& peer, PeerPool pool) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = peers_.find(peer);
  if (it == peers_.end()) return 0;
  return pool == PeerPool::kRequest ? it->second.requests : it->second.streams;
}

std::size_t PeerTable::peers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return peers_.size();
}

}  // namespace hrisim::net::detail
