// The viewer server against unfriendly clients: half-open requests, a slowloris trickle, slow
// bodies, idle keep-alive connections, a request flood, too many streams from one address, and 30
// stalled stream readers. Each client binds a loopback source address of its own (127.0.0.x are
// all loopback on Linux), so that the tests have several peers; every connection goes to
// 127.0.0.1 only, and every loop is bounded in count and time.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "fake_frame_source.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/viewer_server.h"
#include "peer_table.h"

namespace hrisim::net {
namespace {

using Clock = std::chrono::steady_clock;
using testing::FakeFrameSource;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// Polls `condition` every 20 ms for up to `timeout_s`.
template <typename F>
bool WaitFor(F condition, double timeout_s) {
  const auto t0 = Clock::now();
  while (Since(t0) < timeout_s) {
    if (condition()) return true;
    Sleep(0.02);
  }
  return condition();
}

// A TCP connection to 127.0.0.1:port from the loopback address `source` (e.g. "127.0.0.2").
class Peer {
 public:
  Peer(const std::string& source, int port, double timeout_s = 5.0, int receive_buffer = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) return;
    if (receive_buffer > 0) {
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
    }
    timeval tv{};
    tv.tv_sec = static_cast<long>(timeout_s);
    tv.tv_usec = static_cast<long>((timeout_s - static_cast<double>(tv.tv_sec)) * 1e6);
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    sockaddr_in local{};
    local.sin_family = AF_INET;
    sockaddr_in remote{};
    remote.sin_family = AF_INET;
    remote.sin_port = htons(static_cast<std::uint16_t>(port));
    remote.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::inet_pton(AF_INET, source.c_str(), &local.sin_addr) != 1 ||
        (ntohl(local.sin_addr.s_addr) >> 24) != 127 ||  // loopback sources only
        ::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0 ||
        ::connect(fd_, reinterpret_cast<sockaddr*>(&remote), sizeof remote) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~Peer() {
    if (fd_ >= 0) ::close(fd_);
  }
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;

  bool ok() const { return fd_ >= 0; }
  bool Send(const std::string& data) {
    std::size_t sent = 0;
    while (sent < data.size()) {
      const ssize_t n = ::send(fd_, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  // Waits up to `timeout_s` for the server: 1 when bytes came (kept in pending()), 0 when it
  // closed the connection (end of stream or reset), -1 when nothing happened.
  int Poll(double timeout_s) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout_s * 1000)) <= 0) return -1;
    char buffer[65536];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n <= 0) return 0;
    pending_.append(buffer, static_cast<std::size_t>(n));
    return 1;
  }
  // Reads up to and including `delimiter` (false on error, timeout or end of stream).
  bool ReadUntil(const std::string& delimiter, std::string& out) {
    std::size_t pos;
    while ((pos = pending_.find(delimiter)) == std::string::npos) {
      if (!Fill()) return false;
    }
    out = pending_.substr(0, pos + delimiter.size());
    pending_.erase(0, pos + delimiter.size());
    return true;
  }
  // Reads exactly n bytes (false on error, timeout or end of stream).
  bool ReadExact(std::size_t n, std::string& out) {
    while (pending_.size() < n) {
      if (!Fill()) return false;
    }
    out = pending_.substr(0, n);
    pending_.erase(0, n);
    return true;
  }
  // Bytes the kernel holds for this socket, unread.
  int Unread() const {
    int n = 0;
    ::ioctl(fd_, FIONREAD, &n);
    return n;
  }
  const std::string& pending() const { return pending_; }

 private:
  bool Fill() {
    char buffer[65536];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n <= 0) return false;
    pending_.append(buffer, static_cast<std::size_t>(n));
    return true;
  }
  int fd_ = -1;
  std::string pending_;
};

// The status code of an answer's first line (0 when there is none).
int StatusOf(const std::string& head) {
  if (head.rfind("HTTP/1.1 ", 0) != 0 || head.size() < 12) return 0;
  return std::atoi(head.c_str() + 9);
}

struct Answer {
  int status = 0;
  std::string head, body;
};

// Reads one answer (head and a Content-Length body) from `peer`.
Answer ReadAnswer(Peer& peer) {
  Answer a;
  if (!peer.ReadUntil("\r\n\r\n", a.head)) return a;
  a.status = StatusOf(a.head);
  const std::size_t at = a.head.find("Content-Length: ");
  if (at != std::string::npos) peer.ReadExact(std::stoul(a.head.substr(at + 16)), a.body);
  return a;
}

// GET `target` over a connection of its own from `source`: the answer.
Answer Get(const std::string& source, int port, const std::string& target) {
  Peer peer(source, port);
  if (!peer.ok() ||
      !peer.Send("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")) {
    return {};
  }
  return ReadAnswer(peer);
}

constexpr const char* kUpgrade =
    "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";

// Opens the page's WebSocket from `source`: the status of the upgrade's answer (101 when open).
int OpenWebSocket(Peer& peer) {
  std::string head;
  if (!peer.ok() || !peer.Send(kUpgrade) || !peer.ReadUntil("\r\n\r\n", head)) return 0;
  return StatusOf(head);
}

// Reads WebSocket messages until a binary frame message: its sequence (nullopt on error); pings
// are answered.
std::optional<std::uint64_t> NextFrame(Peer& ws, int max_messages = 1000) {
  for (int i = 0; i < max_messages; ++i) {
    std::string head, ext, payload;
    if (!ws.ReadExact(2, head)) return std::nullopt;
    const int opcode = static_cast<unsigned char>(head[0]) & 0x0f;
    std::uint64_t length = static_cast<unsigned char>(head[1]) & 0x7f;
    if (length == 126) {
      if (!ws.ReadExact(2, ext)) return std::nullopt;
      length = (static_cast<unsigned char>(ext[0]) << 8) | static_cast<unsigned char>(ext[1]);
    } else if (length == 127) {
      if (!ws.ReadExact(8, ext)) return std::nullopt;
      length = 0;
      for (int k = 0; k < 8; ++k) length = (length << 8) | static_cast<unsigned char>(ext[k]);
    }
    if (!ws.ReadExact(length, payload)) return std::nullopt;
    if (opcode == 8) return std::nullopt;
    if (opcode == 9) {  // a ping: a masked pong with its payload (under 126 bytes)
      std::string pong{static_cast<char>(0x8A), static_cast<char>(0x80 | payload.size())};
      pong.append(4, '\0');  // a zero mask leaves the payload as is
      ws.Send(pong + payload);
      continue;
    }
    if (opcode == 2 && payload.size() > 32 && payload.compare(0, 4, "HRF1") == 0) {
      std::uint64_t sequence = 0;
      std::memcpy(&sequence, payload.data() + 24, 8);
      return sequence;
    }
  }
  return std::nullopt;
}

class ViewerLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    hri::Scenario scenario =
        hri::LoadScenarioFile(hri::ResolveAssetPath("scenarios/ideal_tracking.yaml"));
    scenario.duration = 60.0;  // sim time advances through every test
    session_ = std::make_unique<hri::LiveSession>(scenario);
    session_->Start(true);
  }
  void TearDown() override {
    if (server_) server_->Stop();
    session_->Stop();
  }
  static ViewerOptions Options() {
    ViewerOptions o;
    o.port = 0;
    o.web_root = HRISIM_WEB_ROOT;
    return o;
  }
  int StartServer(ViewerOptions o, int width = 320, int height = 240, bool noise = false) {
    frames_ = std::make_unique<FakeFrameSource>(session_.get(), width, height, noise);
    server_ = std::make_unique<ViewerServer>(*session_, frames_.get(), std::move(o));
    server_->Start();
    return server_->port();
  }
  double SimTime() const { return session_->Latest() ? session_->Latest()->sim_time : 0.0; }

  std::unique_ptr<hri::LiveSession> session_;
  std::unique_ptr<FakeFrameSource> frames_;
  std::unique_ptr<ViewerServer> server_;
};

// 100 connections from one address that each send a request line and a header, then nothing:
// each one over the address's share of the request pool (16) closes the one of that address that
// has waited longest, so the newest 16 are held and the oldest 84 closed unanswered; a client at
// another address polls the state, loads the page and opens the WebSocket meanwhile, and one at
// the attacker's own address is served too. The pool (64 here) is smaller than the attack, so
// that without the per-peer share it would fill.
TEST_F(ViewerLimitsTest, HundredHalfOpenRequestsFromOneAddressLeaveTheOthersServed) {
  ViewerOptions o = Options();
  o.max_requests = 64;
  o.header_timeout = 120.0;  // the half-open requests stay for the whole test
  const int port = StartServer(o);
  const std::size_t share = o.max_requests_per_peer;
  std::vector<std::unique_ptr<Peer>> attack;
  for (int i = 0; i < 100; ++i) {
    attack.push_back(std::make_unique<Peer>("127.0.0.1", port));
    ASSERT_TRUE(attack.back()->ok());
    ASSERT_TRUE(attack.back()->Send("GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\n"));
  }
  std::vector<int> state(attack.size(), -1);  // -1 open, 0 closed unanswered, 1 answered
  std::size_t ended = 0;
  ASSERT_TRUE(WaitFor(
      [&] {
        for (std::size_t i = 0; i < attack.size(); ++i) {
          if (state[i] == -1) {
            state[i] = attack[i]->Poll(0.0);
            ended += state[i] != -1;
          }
        }
        return ended + server_->peer_count("127.0.0.1") == attack.size();
      },
      20.0))
      << ended << " ended, " << server_->peer_count("127.0.0.1") << " held";
  std::size_t oldest_closed = 0, newest_open = 0;
  for (std::size_t i = 0; i < attack.size(); ++i) {
    if (i < attack.size() - share) {
      oldest_closed += state[i] == 0;
    } else {
      newest_open += state[i] == -1;
    }
  }
  EXPECT_EQ(oldest_closed, attack.size() - share);
  EXPECT_EQ(newest_open, share);
  EXPECT_EQ(server_->peer_count("127.0.0.1"), share);

  // The other client: 50 polls of the state, the page and the WebSocket.
  int served = 0;
  for (int i = 0; i < 50; ++i) served += Get("127.0.0.2", port, "/api/state").status == 200;
  EXPECT_EQ(served, 50);
  EXPECT_EQ(Get("127.0.0.2", port, "/").status, 200);
  Peer ws("127.0.0.2", port);
  EXPECT_EQ(OpenWebSocket(ws), 101);
  EXPECT_TRUE(NextFrame(ws).has_value());
  // A client at the attacker's address: served, in place of the attacker's oldest connection.
  const int same_address = Get("127.0.0.1", port, "/api/state").status;
  EXPECT_EQ(same_address, 200);
  EXPECT_TRUE(WaitFor([&] { return server_->peer_count("127.0.0.1") == share - 1; }, 10.0));
  std::cout << "100 half-open requests from 127.0.0.1: " << newest_open << " held, "
            << oldest_closed << " closed; 127.0.0.2: " << served
            << " of 50 state polls served; another client at 127.0.0.1: " << same_address << "\n";
  attack.clear();
  ASSERT_TRUE(WaitFor([&] { return server_->peer_count("127.0.0.1") == 0; }, 10.0));
}

// An address whose connections are all being answered has none to give up: its next connection
// gets 429, and another address is served. Here 4 connections (the share) each ask for 20
// pictures of about 1 MB at once and read nothing: the server is blocked writing their answers.
TEST_F(ViewerLimitsTest, AnAddressWhoseConnectionsAreAllBusyGets429) {
  ViewerOptions o = Options();
  o.max_requests_per_peer = 4;
  const int port = StartServer(o, 1280, 960, true);
  ASSERT_TRUE(WaitFor([&] { return frames_->Latest() != nullptr; }, 10.0));
  std::string requests;
  for (int i = 0; i < 20; ++i) requests += "GET /frame.jpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  std::vector<std::unique_ptr<Peer>> busy;
  for (int i = 0; i < 4; ++i) {
    busy.push_back(std::make_unique<Peer>("127.0.0.9", port, 5.0, 4096));
    ASSERT_TRUE(busy.back()->ok());
    ASSERT_TRUE(busy.back()->Send(requests));
  }
  ASSERT_TRUE(WaitFor(
      [&] {
        for (auto& peer : busy) {
          if (peer->Unread() == 0) return false;  // its answers have not begun
        }
        return true;
      },
      10.0));
  Sleep(1.0);  // the socket buffers fill (in milliseconds); the write timeout is 10 s
  const Answer refused = Get("127.0.0.9", port, "/api/state");
  EXPECT_EQ(refused.status, 429) << refused.head;
  EXPECT_NE(refused.head.find("Retry-After: 1"), std::string::npos);
  EXPECT_NE(refused.body.find("too many connections from this address"), std::string::npos);
  EXPECT_EQ(Get("127.0.0.2", port, "/api/state").status, 200);
  EXPECT_EQ(server_->peer_count("127.0.0.9"), 4u);
}

// 32 clients at 32 addresses that never finish a request: the page, the state and the WebSocket
// stay served, and the 32 are dropped at the header deadline (1 s here).
TEST_F(ViewerLimitsTest, ThirtyTwoUnfinishedRequestsLockNobodyOutAndAreDroppedAtTheDeadline) {
  ViewerOptions o = Options();
  o.header_timeout = 1.0;
  const int port = StartServer(o);
  std::vector<std::unique_ptr<Peer>> stalled;
  for (int i = 0; i < 32; ++i) {
    stalled.push_back(std::make_unique<Peer>("127.0.0." + std::to_string(10 + i), port));
    ASSERT_TRUE(stalled.back()->ok());
    ASSERT_TRUE(stalled.back()->Send("GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\n"));
  }
  EXPECT_EQ(Get("127.0.0.2", port, "/").status, 200);
  EXPECT_EQ(Get("127.0.0.2", port, "/api/state").status, 200);
  Peer ws("127.0.0.2", port);
  EXPECT_EQ(OpenWebSocket(ws), 101);
  // Dropped: each of them sees its connection closed, with no answer.
  const auto t0 = Clock::now();
  for (auto& peer : stalled) {
    int state = -1;
    while (state != 0 && Since(t0) < 10 * o.header_timeout) state = peer->Poll(0.1);
    EXPECT_EQ(state, 0) << "still open after " << Since(t0) << " s";
    EXPECT_EQ(peer->pending(), "");
  }
  std::cout << "32 unfinished requests dropped " << Since(t0)
            << " s after the page was served (header deadline " << o.header_timeout << " s)\n";
  EXPECT_TRUE(WaitFor([&] { return server_->request_count() == 0; }, 10.0));
  EXPECT_EQ(server_->stream_count(), 1u);
}

// Sends `request` one byte a second (at most `max_bytes` of it) until the server closes the
// connection: the bytes sent by then, or max_bytes when it stayed open.
std::size_t Trickle(Peer& peer, const std::string& request, std::size_t max_bytes) {
  for (std::size_t sent = 0; sent < std::min(max_bytes, request.size()); ++sent) {
    if (!peer.Send(request.substr(sent, 1))) return sent;
    if (peer.Poll(1.0) == 0) return sent + 1;
  }
  return max_bytes;
}

// A slowloris: a request's header one byte a second. It is dropped at the header deadline (the
// default, 5 s), long before its header is complete; meanwhile another client is served.
TEST_F(ViewerLimitsTest, ASlowlorisTrickleIsDroppedAtTheHeaderDeadline) {
  const ViewerOptions o = Options();
  const int port = StartServer(o);
  const std::string request =
      "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + std::string(100, 'a') + "\r\n\r\n";
  const std::size_t max_bytes = static_cast<std::size_t>(10 * o.header_timeout);  // 1 a second
  const auto t0 = Clock::now();  // before the accept, which starts the deadline
  Peer slow("127.0.0.3", port);
  ASSERT_TRUE(slow.ok());
  std::size_t sent = 0;
  std::thread trickle([&] { sent = Trickle(slow, request, max_bytes); });
  EXPECT_EQ(Get("127.0.0.2", port, "/api/state").status, 200);
  trickle.join();
  const double dropped_after = Since(t0);
  std::cout << "slowloris dropped after " << sent << " bytes, " << dropped_after
            << " s (header deadline " << o.header_timeout << " s)\n";
  EXPECT_LT(sent, max_bytes) << "the trickle was never dropped";
  EXPECT_GE(dropped_after, o.header_timeout);  // not before its deadline
  EXPECT_EQ(slow.pending(), "");               // dropped unanswered
}

// A body one byte a second after a whole header: dropped at the body deadline (2 s here).
TEST_F(ViewerLimitsTest, ASlowBodyIsDroppedAtTheBodyDeadline) {
  ViewerOptions o = Options();
  o.body_timeout = 2.0;
  const int port = StartServer(o);
  const std::string body(200, ' ');
  const std::size_t max_bytes = static_cast<std::size_t>(10 * o.body_timeout);
  Peer slow("127.0.0.3", port);
  ASSERT_TRUE(slow.ok());
  const auto t0 = Clock::now();  // before the header's end, which starts the deadline
  ASSERT_TRUE(slow.Send("POST /api/command HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: " +
                        std::to_string(body.size()) + "\r\n\r\n"));
  const std::size_t sent = Trickle(slow, body, max_bytes);
  std::cout << "slow body dropped after " << sent << " bytes, " << Since(t0) << " s (body deadline "
            << o.body_timeout << " s)\n";
  EXPECT_LT(sent, max_bytes) << "the body was never dropped";
  EXPECT_GE(Since(t0), o.body_timeout);
}

// Keep-alive: a connection may wait between requests longer than the header deadline (1 s here)
// and is served again; one idle past the idle deadline (3 s here) is closed.
TEST_F(ViewerLimitsTest, KeepAliveConnectionsWaitUpToTheIdleDeadline) {
  ViewerOptions o = Options();
  o.header_timeout = 0.3;
  o.idle_timeout = 3.0;
  const int port = StartServer(o);
  const std::string request = "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  Peer peer("127.0.0.4", port);
  ASSERT_TRUE(peer.ok());
  ASSERT_TRUE(peer.Send(request));
  EXPECT_EQ(ReadAnswer(peer).status, 200);
  Sleep(1.0);                    // over three header deadlines, a third of the idle one
  const auto t0 = Clock::now();  // before the answer, after which the idle deadline starts
  ASSERT_TRUE(peer.Send(request));
  EXPECT_EQ(ReadAnswer(peer).status, 200);
  int state = -1;
  for (int k = 0; k < 300 && state != 0; ++k) state = peer.Poll(0.1);  // up to 30 s
  EXPECT_EQ(state, 0) << "still open";
  std::cout << "an idle keep-alive connection " << (state == 0 ? "closed" : "still open")
            << " after " << Since(t0) << " s (idle deadline " << o.idle_timeout << " s)\n";
  EXPECT_GE(Since(t0), o.idle_timeout);
}

// A flood of requests from one address gets 429 once its bucket (20 requests, 5 a second here) is
// empty, while another address is served; the flooder is served again once its bucket refills.
TEST_F(ViewerLimitsTest, ARequestFloodGets429WhileOthersAreServed) {
  ViewerOptions o = Options();
  o.requests_per_second = 5.0;
  o.request_burst = 20.0;
  const int port = StartServer(o);
  int served = 0;
  Answer refusal;
  for (int i = 0; i < 500 && refusal.status == 0; ++i) {
    const Answer a = Get("127.0.0.5", port, "/api/state");
    if (a.status == 200) {
      ++served;
    } else {
      refusal = a;
    }
  }
  std::cout << "a request flood: " << served << " served before " << refusal.status << "\n";
  EXPECT_EQ(refusal.status, 429);
  EXPECT_NE(refusal.head.find("Retry-After: 1"), std::string::npos);
  EXPECT_GE(served, 20);
  EXPECT_EQ(Get("127.0.0.2", port, "/api/state").status, 200);
  EXPECT_TRUE(WaitFor([&] { return Get("127.0.0.5", port, "/api/state").status == 200; }, 10.0));
}

// Streams are counted apart from requests, per address: an address with its share of streams (2
// here) gets 429 for another, while its requests and other addresses' streams are served; a full
// stream pool (3 here) gives 503.
TEST_F(ViewerLimitsTest, StreamsHaveAPoolOfTheirOwnWithAShareForEachAddress) {
  ViewerOptions o = Options();
  o.max_streams = 3;
  o.max_streams_per_peer = 2;
  const int port = StartServer(o);
  Peer a1("127.0.0.6", port), a2("127.0.0.6", port), a3("127.0.0.6", port);
  EXPECT_EQ(OpenWebSocket(a1), 101);
  EXPECT_EQ(OpenWebSocket(a2), 101);
  EXPECT_EQ(OpenWebSocket(a3), 429);
  EXPECT_EQ(Get("127.0.0.6", port, "/stream.mjpg").status, 429);
  EXPECT_EQ(Get("127.0.0.6", port, "/api/state").status, 200);
  Peer b1("127.0.0.7", port);
  EXPECT_EQ(OpenWebSocket(b1), 101);
  EXPECT_TRUE(NextFrame(b1).has_value());
  Peer c1("127.0.0.8", port);
  EXPECT_EQ(OpenWebSocket(c1), 503);
  EXPECT_EQ(Get("127.0.0.8", port, "/api/state").status, 200);
  EXPECT_EQ(server_->stream_count(), 3u);
}

// The defaults themselves (README, "Limits": 32 viewer streams in all, 503 beyond; 16 per
// address, 429 beyond): 16 streams from one address, the 17th refused with 429; 16 more from a
// second address; the 33rd, from a third address, refused with 503, as a WebSocket and as MJPEG,
// while that address is still served its requests.
TEST_F(ViewerLimitsTest, TheDefaultsAreThirtyTwoStreamsSixteenPerAddress) {
  const ViewerOptions o = Options();
  EXPECT_EQ(o.max_streams, 32u);
  EXPECT_EQ(o.max_streams_per_peer, 16u);
  const int port = StartServer(o);
  std::vector<std::unique_ptr<Peer>> open;
  for (int i = 0; i < 16; ++i) {
    open.push_back(std::make_unique<Peer>("127.0.0.21", port));
    ASSERT_EQ(OpenWebSocket(*open.back()), 101) << "stream " << i + 1 << " of 127.0.0.21";
  }
  Peer seventeenth("127.0.0.21", port);
  EXPECT_EQ(OpenWebSocket(seventeenth), 429);
  EXPECT_EQ(Get("127.0.0.21", port, "/stream.mjpg").status, 429);
  for (int i = 0; i < 16; ++i) {
    open.push_back(std::make_unique<Peer>("127.0.0.22", port));
    Peer& peer = *open.back();
    if (i % 2 == 0) {
      ASSERT_EQ(OpenWebSocket(peer), 101) << "stream " << i + 1 << " of 127.0.0.22";
    } else {
      std::string head;
      ASSERT_TRUE(peer.Send("GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"));
      ASSERT_TRUE(peer.ReadUntil("\r\n\r\n", head));
      ASSERT_EQ(StatusOf(head), 200) << "stream " << i + 1 << " of 127.0.0.22";
    }
  }
  EXPECT_EQ(server_->stream_count(), 32u);
  Peer thirty_third("127.0.0.23", port);
  EXPECT_EQ(OpenWebSocket(thirty_third), 503);
  const Answer mjpeg = Get("127.0.0.23", port, "/stream.mjpg");
  EXPECT_EQ(mjpeg.status, 503);
  EXPECT_NE(mjpeg.head.find("Retry-After"), std::string::npos) << mjpeg.head;
  EXPECT_EQ(Get("127.0.0.23", port, "/api/state").status, 200);
  EXPECT_EQ(server_->stream_count(), 32u);
  // One stream let go makes room for the next.
  open.pop_back();
  ASSERT_TRUE(WaitFor([&] { return server_->stream_count() == 31u; }, 10.0));
  Peer next("127.0.0.23", port);
  EXPECT_EQ(OpenWebSocket(next), 101);
}

// 30 clients (15 WebSocket, 15 MJPEG, at two addresses) that stop reading, with 4 KiB receive
// buffers and frames of about 300 kB: they hold their streams, and still the sim time advances
// and another viewer keeps getting new frames.
TEST_F(ViewerLimitsTest, ThirtyStalledReadersCostNeitherSimTimeNorOtherViewersFrames) {
  const int port = StartServer(Options(), 640, 480, true);
  ASSERT_TRUE(WaitFor([&] { return frames_->Latest() != nullptr; }, 10.0));
  std::vector<std::unique_ptr<Peer>> stalled;
  for (int i = 0; i < 30; ++i) {
    const std::string source = i % 2 == 0 ? "127.0.0.11" : "127.0.0.12";
    stalled.push_back(std::make_unique<Peer>(source, port, 5.0, 4096));
    Peer& peer = *stalled.back();
    ASSERT_TRUE(peer.ok());
    if (i < 15) {
      ASSERT_EQ(OpenWebSocket(peer), 101) << i;
    } else {
      ASSERT_TRUE(peer.Send("GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"));
    }
  }
  ASSERT_TRUE(WaitFor([&] { return server_->stream_count() == 30; }, 10.0));
  // Stalled: the server has sent each of them more than it reads.
  ASSERT_TRUE(WaitFor(
      [&] {
        for (auto& peer : stalled) {
          if (peer->Unread() == 0) return false;
        }
        return true;
      },
      10.0));
  const double sim_start = SimTime();
  Peer viewer("127.0.0.2", port);
  ASSERT_EQ(OpenWebSocket(viewer), 101);
  int frames = 0;
  std::uint64_t last = 0;
  const auto t0 = Clock::now();
  // 60 new frames (2 s at 30 fps) and 2 s of sim time, within a window of 30 s.
  while ((frames < 60 || SimTime() < sim_start + 2.0) && Since(t0) < 30.0) {
    const std::optional<std::uint64_t> sequence = NextFrame(viewer);
    ASSERT_TRUE(sequence.has_value()) << "after " << frames << " frames";
    EXPECT_GT(*sequence, last);  // the newest each time, never an old one again
    last = *sequence;
    ++frames;
  }
  const double wall = Since(t0), sim = SimTime() - sim_start;
  std::cout << "with 30 stalled readers: " << frames << " frames to another viewer and " << sim
            << " s of sim time in " << wall << " s; " << server_->stream_count()
            << " streams open at the end (stalled ones are let go after 10 s of a blocked write)\n";
  EXPECT_GE(frames, 60);
  EXPECT_GE(sim, 2.0);
}

// The peer table on a clock of its own: shares, pools, the token bucket and forgetting.
TEST(PeerTable, SharesPoolsAndTheBucket) {
  using detail::PeerPool;
  ViewerOptions o;
  o.max_requests = 3;
  o.max_requests_per_peer = 2;
  o.max_streams = 1;
  o.max_streams_per_peer = 1;
  o.requests_per_second = 5.0;
  o.request_burst = 20.0;
  detail::PeerTable table(o);
  const auto t = detail::PeerTable::Clock::time_point{} + std::chrono::hours(1);
  EXPECT_EQ(table.Admit("a", PeerPool::kRequest, t), 0);
  EXPECT_EQ(table.Admit("a", PeerPool::kRequest, t), 0);
  EXPECT_EQ(table.Admit("a", PeerPool::kRequest, t), 429);  // a's share
  EXPECT_EQ(table.Admit("b", PeerPool::kRequest, t), 0);
  EXPECT_EQ(table.Admit("c", PeerPool::kRequest, t), 503);  // the pool
  EXPECT_EQ(table.Admit("c", PeerPool::kStream, t), 0);     // apart from the requests
  EXPECT_EQ(table.Admit("b", PeerPool::kStream, t), 503);
  EXPECT_EQ(table.count(PeerPool::kRequest), 3u);
  EXPECT_EQ(table.count("a", PeerPool::kRequest), 2u);
  table.Release("a", PeerPool::kRequest);
  EXPECT_EQ(table.Admit("c", PeerPool::kRequest, t), 0);
  // 20 at once, then 5 a second.
  int taken = 0;
  for (int i = 0; i < 100; ++i) taken += table.TakeRequest("a", t);
  EXPECT_EQ(taken, 20);
  EXPECT_FALSE(table.TakeRequest("a", t + std::chrono::milliseconds(100)));
  EXPECT_TRUE(table.TakeRequest("a", t + std::chrono::milliseconds(250)));
  EXPECT_FALSE(table.TakeRequest("a", t + std::chrono::milliseconds(300)));
  EXPECT_TRUE(table.TakeRequest("b", t));  // b's bucket is its own

  // While one of its connections is being closed for it, a peer may go over its share, to twice.
  o.max_requests = 10;
  detail::PeerTable roomy(o);
  EXPECT_EQ(roomy.Admit("a", PeerPool::kRequest, t), 0);
  EXPECT_EQ(roomy.Admit("a", PeerPool::kRequest, t), 0);
  EXPECT_EQ(roomy.Admit("a", PeerPool::kRequest, t), 429);
  EXPECT_EQ(roomy.Admit("a", PeerPool::kRequest, t, true), 0);
  EXPECT_EQ(roomy.Admit("a", PeerPool::kRequest, t, true), 0);
  EXPECT_EQ(roomy.Admit("a", PeerPool::kRequest, t, true), 429);
}

TEST(PeerTable, ForgetsPeersThatHoldNothing) {
  using detail::PeerPool;
  ViewerOptions o;
  o.requests_per_second = 5.0;
  o.request_burst = 10.0;  // a request takes 0.2 s to refill
  detail::PeerTable table(o);
  auto t = detail::PeerTable::Clock::time_point{} + std::chrono::hours(1);
  // 10000 addresses, one connection and one request each, 1 ms apart: the table forgets those
  // whose bucket has refilled once it holds 1024, and keeps the 200 or so still refilling.
  for (int i = 0; i < 10000; ++i) {
    const std::string peer = "10.0." + std::to_string(i / 256) + "." + std::to_string(i % 256);
    t += std::chrono::milliseconds(1);
    ASSERT_EQ(table.Admit(peer, PeerPool::kRequest, t), 0);
    ASSERT_TRUE(table.TakeRequest(peer, t));
    table.Release(peer, PeerPool::kRequest);
  }
  EXPECT_LE(table.peers(), 1024u);
  EXPECT_GE(table.peers(), 200u);
  // A peer with a connection is never forgotten.
  ASSERT_EQ(table.Admit("held", PeerPool::kStream, t), 0);
  for (int i = 0; i < 10000; ++i) {
    t += std::chrono::milliseconds(1);
    const std::string peer = "10.1." + std::to_string(i / 256) + "." + std::to_string(i % 256);
    ASSERT_EQ(table.Admit(peer, PeerPool::kRequest, t), 0);
    table.Release(peer, PeerPool::kRequest);
  }
  EXPECT_EQ(table.count("held", PeerPool::kStream), 1u);
  EXPECT_EQ(table.count(PeerPool::kRequest), 0u);
}

// Options out of range are refused at Start, naming the option and its range.
TEST_F(ViewerLimitsTest, OptionsOutOfRangeAreRefusedByName) {
  const auto refusal = [this](ViewerOptions o) -> std::string {
    ViewerServer server(*session_, nullptr, std::move(o));
    try {
      server.Start();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  ViewerOptions o = Options();
  o.max_requests_per_peer = 0;
  EXPECT_EQ(refusal(o), "viewer: max_requests_per_peer must be in [1, 100000], got 0");
  o = Options();
  o.header_timeout = -1.0;
  EXPECT_EQ(refusal(o), "viewer: header_timeout must be in (0, 3600] s, got -1");
  o = Options();
  o.idle_timeout = std::nan("");
  EXPECT_NE(refusal(o).find("idle_timeout must be in (0, 3600] s"), std::string::npos);
  o = Options();
  o.request_burst = 0.5;
  EXPECT_EQ(refusal(o), "viewer: request_burst must be in [1, 1e+06] requests, got 0.5");
}

}  // namespace
}  // namespace hrisim::net
