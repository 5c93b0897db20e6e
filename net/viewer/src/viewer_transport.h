// What the viewer server's Beast transport shares between its units (viewer_server.cpp: the
// acceptor, plain HTTP and refusals; viewer_streams.cpp: MJPEG and the WebSocket): the state every
// connection sees (ServerState), the peer slot a connection holds, a request's access, and the
// start of a stream.
#pragma once

// clang-format off
#include <utility>  // before Asio: Boost 1.74 uses std::exchange without including it
// clang-format on

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/net/viewer_server.h"
#include "peer_table.h"
#include "viewer_auth.h"
#include "viewer_core.h"

namespace hrisim::net::detail {

namespace beast = boost::beast;
namespace http = beast::http;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

inline constexpr auto kWriteTimeout =
    std::chrono::milliseconds(static_cast<long>(kStreamWriteTimeout * 1000.0));

// A connection waiting for a request, which its peer's next connection may close (Evict).
struct Waiting {
  virtual ~Waiting() = default;
  /// Closes the connection if it is still waiting under `key` (on its own strand).
  virtual void Evict(std::uint64_t key) = 0;
};

// Everything the connections share.
struct ServerState {
  ServerState(hri::LiveSession& s, FrameSource* f, ViewerOptions o)
      : session(s),
        frames(f),
        options(std::move(o)),
        peers(options),
        auth(options.auth_failures, options.auth_window, options.auth_block) {}

  hri::LiveSession& session;
  FrameSource* frames;
  ViewerOptions options;
  PeerTable peers;     // outlives every connection (they are destroyed with ioc)
  AuthLimiter auth;    // wrong tokens per peer
  std::string cookie;  // the token cookie's name (hrisim_token_<port>), set before serving
  std::unique_ptr<detail::ViewerCore> core;
  std::unique_ptr<asio::io_context> ioc;
  std::unique_ptr<tcp::acceptor> acceptor;
  std::unique_ptr<asio::steady_timer> history_timer;  // samples the plot history
  std::vector<std::thread> threads;
  std::atomic<int> refusing{0};
  std::atomic<std::uint64_t> next_client{1};
  std::atomic<bool> running{false};
  int port = 0;

  // Connections waiting for a request (a keep-alive wait, or a request not yet read whole), by
  // peer and then in the order they began to wait. Lock order: a leaf (an evicted connection is
  // closed after it is released).
  std::mutex waiting_mutex;
  std::map<std::string, std::map<std::uint64_t, std::weak_ptr<Waiting>>> waiting;
  std::uint64_t next_wait = 1;

  /// Registers a wait: its key.
  std::uint64_t StartWaiting(const std::string& peer, std::weak_ptr<Waiting> connection) {
    std::lock_guard<std::mutex> lock(waiting_mutex);
    const std::uint64_t key = next_wait++;
    waiting[peer].emplace(key, std::move(connection));
    return key;
  }
  /// Ends a wait that StartWaiting registered.
  void StopWaiting(const std::string& peer, std::uint64_t key) {
    std::lock_guard<std::mutex> lock(waiting_mutex);
    const auto it = waiting.find(peer);
    if (it == waiting.end()) return;
    it->second.erase(key);
    if (it->second.empty()) waiting.erase(it);
  }
  /// Closes the peer's connection that has waited longest: false when it has none.
  bool EvictOldest(const std::string& peer) {
    std::shared_ptr<Waiting> connection;  // released after the lock: its destructor takes it
    std::uint64_t key = 0;
    {
      std::lock_guard<std::mutex> lock(waiting_mutex);
      const auto it = waiting.find(peer);
      if (it == waiting.end()) return false;
      while (!connection && !it->second.empty()) {
        const auto oldest = it->second.begin();
        connection = oldest->second.lock();
        key = oldest->first;
        it->second.erase(oldest);
      }
      if (it->second.empty()) waiting.erase(it);
    }
    if (!connection) return false;
    connection->Evict(key);
    return true;
  }

  void Accept();
  void SampleHistory();
  std::size_t ClientCount() const {
    return peers.count(PeerPool::kRequest) + peers.count(PeerPool::kStream);
  }
};

using Slot = std::unique_ptr<detail::PeerSlot>;

// What a request may do, from the token it carries (ViewerOptions::token).
struct Access {
  bool can_drive = false;     // a valid token, or none is needed
  std::string reason;         // otherwise: no_token, wrong_token or rate_limited
  int retry_after = 0;        // s, when rate_limited
  bool set_cookie = false;    // a valid ?token: the answer sets the cookie
  bool clear_cookie = false;  // a wrong token in the cookie: the answer removes it
};

/// Serves `stream` as MJPEG (GET /stream.mjpg) until the client goes; `slot` counts it.
void StartMjpeg(beast::tcp_stream stream, ServerState* impl, Slot slot);
/// Accepts the WebSocket upgrade `req` on `socket` and serves the page's socket; `slot` counts it,
/// `access` decides whether its commands are taken.
void StartWebSocket(tcp::socket socket, ServerState* impl, Slot slot, const Access& access,
                    http::request<http::string_body> req);

}  // namespace hrisim::net::detail
