// The Boost.Beast transport of the viewer server (Beast only here and in viewer_streams.cpp): an
// acceptor and two io threads; per connection a strand; plain HTTP here, MJPEG and the WebSocket in
// viewer_streams.cpp, the shared state in viewer_transport.h. Every connection is counted in the
// peer table (peer_table.h) from its accept; one refused there is answered 429 or 503 without being
// read. Each request's token decides what it may do (viewer_auth.h): without a valid one, requests
// other than GET and HEAD get 403 and a WebSocket is view-only.
#include "hrisim/net/viewer_server.h"

// clang-format off
#include <utility>  // before Asio: Boost 1.74 uses std::exchange without including it
// clang-format on

#include <array>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "peer_table.h"
#include "viewer_auth.h"
#include "viewer_core.h"
#include "viewer_options.h"
#include "viewer_transport.h"

namespace hrisim::net {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

constexpr auto kRefusalTimeout = std::chrono::seconds(1);  // to answer a refused connection
constexpr int kMaxRefusing = 256;  // refused connections being answered; beyond, closed unanswered
constexpr std::size_t kReadChunk = 4096;

Clock::duration Duration(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// The peer table's key for a remote address: IPv4 as is (also when mapped into IPv6), IPv6 by its
// /64 prefix (one host usually holds a whole /64).
std::string PeerKey(const asio::ip::address& address) {
  if (address.is_v4()) return address.to_string();
  const asio::ip::address_v6 v6 = address.to_v6();
  if (v6.is_v4_mapped()) return asio::ip::make_address_v4(asio::ip::v4_mapped, v6).to_string();
  asio::ip::address_v6::bytes_type bytes = v6.to_bytes();
  for (std::size_t i = 8; i < bytes.size(); ++i) bytes[i] = 0;
  return asio::ip::address_v6(bytes).to_string() + "/64";
}

}  // namespace

struct ViewerServer::Impl : detail::ServerState {
  using ServerState::ServerState;
};

namespace {

using Impl = detail::ServerState;

using detail::Access;
using detail::CheckOptions;
using detail::kWriteTimeout;
using detail::Slot;

// Counts a connection of `peer` in `pool` (see PeerTable::Admit): the slot, or null with the
// refusal's status in `status`.
Slot AdmitPeer(Impl* impl, const std::string& peer, detail::PeerPool pool, int& status,
               bool evicted = false) {
  status = impl->peers.Admit(peer, pool, detail::PeerTable::Clock::now(), evicted);
  if (status != 0) return nullptr;
  return std::make_unique<detail::PeerSlot>(impl->peers, peer, pool);
}

using Response = http::response<http::string_body>;

Response Json(int status, std::string body, unsigned version, bool keep_alive) {
  Response res{static_cast<http::status>(status), version};
  res.set(http::field::server, "hrisim");
  res.set(http::field::content_type, "application/json");
  res.set(http::field::cache_control, "no-store");
  if (status == 429 || status == 503) res.set(http::field::retry_after, "1");
  res.keep_alive(keep_alive);
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

Response Error(int status, const std::string& message, unsigned version, bool keep_alive) {
  std::string escaped;
  for (char c : message) {
    if (c == '"' || c == '\\') escaped.push_back('\\');
    escaped.push_back(c);
  }
  return Json(status, "{\"error\":\"" + escaped + "\"}", version, keep_alive);
}

// Decides a request's access; a wrong token counts against its peer, and a blocked peer's token
// is not compared at all.
Access CheckAccess(Impl* impl, const std::string& peer,
                   const http::request<http::string_body>& req) {
  Access a;
  const std::string& token = impl->options.token;
  if (token.empty()) {
    a.can_drive = true;
    return a;
  }
  const auto view = [](beast::string_view v) { return std::string_view(v.data(), v.size()); };
  const std::optional<detail::PresentedToken> presented =
      detail::FindToken(view(req.target()), view(req[http::field::authorization]),
                        view(req[http::field::cookie]), impl->cookie);
  if (!presented) {
    a.reason = "no_token";
    return a;
  }
  if ((a.retry_after = impl->auth.BlockedFor(peer)) > 0) {
    a.reason = "rate_limited";
    return a;
  }
  if (detail::TokensEqual(token, presented->value)) {
    a.can_drive = true;
    a.set_cookie = presented->source == detail::TokenSource::kQuery;
    return a;
  }
  impl->auth.Fail(peer);
  a.reason = "wrong_token";
  a.clear_cookie = presented->source == detail::TokenSource::kCookie;
  return a;
}

// The answer to a request that needs the token and lacks it: 403 naming why, or 429 with the
// seconds to wait.
Response AccessRefusal(const Access& a, unsigned version, bool keep_alive) {
  std::string message;
  if (a.reason == "rate_limited") {
    message = "too many wrong tokens from this address: try again in " +
              std::to_string(a.retry_after) + " s";
  } else if (a.reason == "wrong_token") {
    message = "wrong token";
  } else {
    message =
        "this request changes the session and needs the token: send the header 'Authorization: "
        "token <token>' or the query ?token=<token> (hrisim demo prints it in its URL)";
  }
  Response res =
      Json(a.reason == "rate_limited" ? 429 : 403,
           "{\"error\":\"" + message + "\",\"reason\":\"" + a.reason + "\"}", version, keep_alive);
  if (a.retry_after > 0) res.set(http::field::retry_after, std::to_string(a.retry_after));
  return res;
}

// Sets or removes the token cookie on an answer, as the request's access asks. The cookie is for
// this server's page only: HttpOnly (scripts cannot read it), SameSite=Strict (other sites'
// pages do not send it).
void ApplyCookie(const Access& a, const Impl* impl, Response& res) {
  const std::string flags = "; Path=/; HttpOnly; SameSite=Strict";
  if (a.set_cookie) {
    res.set(http::field::set_cookie, impl->cookie + "=" + impl->options.token + flags);
  } else if (a.clear_cookie) {
    res.set(http::field::set_cookie, impl->cookie + "=" + flags + "; Max-Age=0");
  }
}

// A connection refused at its accept: answered 429 or 503 without reading it, then closed, all
// within kRefusalTimeout (what it sent is drained meanwhile, so that the answer is not lost to a
// reset).
class RefusedSession : public std::enable_shared_from_this<RefusedSession> {
 public:
  RefusedSession(tcp::socket socket, Impl* impl, int status)
      : stream_(std::move(socket)),
        impl_(impl),
        response_(
            Error(status,
                  status == 429 ? "too many connections from this address" : "too many connections",
                  11, false)) {
    ++impl_->refusing;
  }
  ~RefusedSession() { --impl_->refusing; }

  void Run() {
    asio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->Answer(); });
  }

 private:
  void Answer() {
    stream_.expires_after(kRefusalTimeout);
    http::async_write(stream_, response_,
                      [self = shared_from_this()](beast::error_code ec, std::size_t) {
                        if (ec) return;
                        beast::error_code ignored;
                        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                        self->Drain();
                      });
  }
  void Drain() {
    stream_.async_read_some(asio::buffer(scratch_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t) {
                              if (!ec) self->Drain();
                            });
  }

  beast::tcp_stream stream_;
  Impl* impl_;
  Response response_;
  std::array<char, 1024> scratch_{};
};

// Plain HTTP on one connection (keep-alive); hands over to MJPEG or WebSocket sessions. Each
// request's header must arrive within header_timeout of its first byte (the first request's: of
// the accept) and its body within body_timeout of the header's end; between requests the
// connection may wait idle_timeout for the next one's first byte.
class HttpSession : public std::enable_shared_from_this<HttpSession>, public detail::Waiting {
 public:
  HttpSession(tcp::socket socket, Impl* impl, Slot slot)
      : stream_(std::move(socket)),
        executor_(stream_.get_executor()),
        impl_(impl),
        slot_(std::move(slot)),
        peer_(slot_->peer()) {}
  ~HttpSession() override { StopWaiting(); }

  /// Starts reading; the connection waits for its first request from now on (called where it was
  /// accepted, so that the peer's connections wait in the order of their accepts).
  void Run() {
    wait_key_ = impl_->StartWaiting(peer_, weak_from_this());
    asio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->Read(); });
  }

  void Evict(std::uint64_t key) override {
    asio::post(executor_, [self = shared_from_this(), key] {
      if (self->wait_key_ != key) return;  // it has read its request meanwhile
      self->wait_key_ = 0;
      beast::error_code ec;
      self->stream_.socket().close(ec);
    });
  }

 private:
  void StopWaiting() {
    if (wait_key_ != 0) impl_->StopWaiting(peer_, wait_key_);
    wait_key_ = 0;
  }

  void Read() {
    if (wait_key_ == 0) wait_key_ = impl_->StartWaiting(peer_, weak_from_this());
    parser_.emplace();
    const std::size_t limit = impl_->options.max_request_bytes;
    parser_->header_limit(static_cast<std::uint32_t>(std::min<std::size_t>(limit, 1u << 30)));
    parser_->body_limit(limit);
    if (first_ || buffer_.size() > 0) {  // the first request, or one already under way
      first_ = false;
      stream_.expires_after(Duration(impl_->options.header_timeout));
      return ReadHeader();
    }
    stream_.expires_after(Duration(impl_->options.idle_timeout));
    stream_.async_read_some(buffer_.prepare(kReadChunk), [self = shared_from_this()](
                                                             beast::error_code ec, std::size_t n) {
      if (ec == asio::error::eof) {
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
        return;
      }
      if (ec) return;  // idle past idle_timeout, or gone
      self->buffer_.commit(n);
      self->stream_.expires_after(Duration(self->impl_->options.header_timeout));
      self->ReadHeader();
    });
  }

  void ReadHeader() {
    http::async_read_header(
        stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
          if (ec || self->parser_->is_done()) return self->OnRead(ec);
          self->stream_.expires_after(Duration(self->impl_->options.body_timeout));
          http::async_read(self->stream_, self->buffer_, *self->parser_,
                           [self](beast::error_code e, std::size_t) { self->OnRead(e); });
        });
  }

  void OnRead(beast::error_code ec) {
    StopWaiting();
    if (ec == http::error::end_of_stream) {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    if (ec == http::error::body_limit || ec == http::error::header_limit ||
        ec == http::error::buffer_overflow) {
      return Send(Error(
          413, "request larger than " + std::to_string(impl_->options.max_request_bytes) + " bytes",
          11, false));
    }
    if (ec == beast::error::timeout || ec == asio::error::operation_aborted) return;
    if (ec.category() == http::make_error_code(http::error::end_of_stream).category()) {
      return Send(Error(400, "malformed request", 11, false));
    }
    if (ec) return;
    http::request<http::string_body> req = parser_->release();
    if (!impl_->peers.TakeRequest(peer_)) {
      return Send(Error(429, "too many requests from this address", req.version(), false));
    }
    const std::string target(req.target());
    const std::string_view path = detail::TargetPath(target);
    const Access access = CheckAccess(impl_, peer_, req);
    const bool reads = req.method() == http::verb::get || req.method() == http::verb::head;
    if (!reads && !access.can_drive) {
      Response refusal = AccessRefusal(access, req.version(), req.keep_alive());
      ApplyCookie(access, impl_, refusal);
      return Send(std::move(refusal));
    }
    if (path == "/ws") {
      if (!websocket::is_upgrade(req)) {
        return Send(Error(400, "/ws needs a WebSocket upgrade", req.version(), req.keep_alive()));
      }
      int status = 0;
      Slot stream_slot = AdmitPeer(impl_, peer_, detail::PeerPool::kStream, status);
      if (!stream_slot) return Send(StreamRefusal(status, req));
      slot_.reset();  // the connection moves to the stream pool
      stream_.expires_never();
      detail::StartWebSocket(stream_.release_socket(), impl_, std::move(stream_slot), access,
                             std::move(req));
      return;
    }
    if (path == "/stream.mjpg" && req.method() == http::verb::get) {
      if (!impl_->frames || !impl_->frames->Latest()) {
        return Send(Error(503, "no frames (renderer off)", req.version(), req.keep_alive()));
      }
      int status = 0;
      Slot stream_slot = AdmitPeer(impl_, peer_, detail::PeerPool::kStream, status);
      if (!stream_slot) return Send(StreamRefusal(status, req));
      slot_.reset();
      stream_.expires_never();
      detail::StartMjpeg(std::move(stream_), impl_, std::move(stream_slot));
      return;
    }
    Response res = Handle(req, access);
    ApplyCookie(access, impl_, res);
    Send(std::move(res));
  }

  static Response StreamRefusal(int status, const http::request<http::string_body>& req) {
    return Error(status, status == 429 ? "too many viewers from this address" : "too many viewers",
                 req.version(), req.keep_alive());
  }

  Response Handle(const http::request<http::string_body>& req, const Access& access) {
    const unsigned version = req.version();
    const bool keep = req.keep_alive();
    const std::string target(req.target());
    const std::string path(detail::TargetPath(target));
    const bool get = req.method() == http::verb::get || req.method() == http::verb::head;
    if (path == "/api/state") {
      if (!get) return Error(405, "use GET", version, keep);
      return Json(200, impl_->core->StateJson(false, impl_->ClientCount()), version, keep);
    }
    if (path == "/api/auth") {  // what this request's token allows
      if (!get) return Error(405, "use GET", version, keep);
      if (access.reason == "rate_limited") return AccessRefusal(access, version, keep);
      std::string body = std::string("{\"token_required\":") +
                         (impl_->options.token.empty() ? "false" : "true") +
                         ",\"can_drive\":" + (access.can_drive ? "true" : "false");
      if (!access.can_drive) body += ",\"reason\":\"" + access.reason + "\"";
      return Json(200, body + "}", version, keep);
    }
    if (path == "/api/history") {
      if (!get) return Error(405, "use GET", version, keep);
      return Json(200, impl_->core->HistoryJson(), version, keep);
    }
    if (path == "/api/status") {
      if (!get) return Error(405, "use GET", version, keep);
      return Json(200, impl_->core->StatusJson(impl_->ClientCount()), version, keep);
    }
    if (path == "/api/target") {
      if (req.method() != http::verb::post) return Error(405, "use POST", version, keep);
      const detail::Reply reply = impl_->core->PostTarget(req.body(), "api");
      return Json(reply.status, reply.body, version, keep);
    }
    if (path == "/api/push" || path == "/api/command") {
      if (req.method() != http::verb::post) return Error(405, "use POST", version, keep);
      const detail::Reply reply = path == "/api/push" ? impl_->core->PostPush(req.body(), "http")
                                                      : impl_->core->PostCommand(req.body());
      return Json(reply.status, reply.body, version, keep);
    }
    if (path == "/frame.jpg") {
      if (!get) return Error(405, "use GET", version, keep);
      std::shared_ptr<const EncodedFrame> frame = impl_->frames ? impl_->frames->Latest() : nullptr;
      if (!frame) return Error(503, "no frame yet (renderer off or starting)", version, keep);
      Response res{http::status::ok, version};
      res.set(http::field::server, "hrisim");
      res.set(http::field::content_type, "image/jpeg");
      res.set(http::field::cache_control, "no-store");
      std::ostringstream t;
      t.precision(17);
      t << frame->sim_time;
      res.set("X-Sim-Time", t.str());
      t.str("");
      t << frame->capture_time;
      res.set("X-Capture-Time", t.str());
      res.set("X-Frame-Sequence", std::to_string(frame->sequence));
      res.keep_alive(keep);
      res.body().assign(frame->jpeg.begin(), frame->jpeg.end());
      res.prepare_payload();
      return res;
    }
    if (!get) return Error(405, "method not allowed", version, keep);
    const detail::StaticFile file = detail::ResolveStatic(impl_->options.web_root, target);
    if (file.status != 200) {
      return Error(file.status, file.status == 400 ? "bad path" : "not found", version, keep);
    }
    std::ifstream in(file.path, std::ios::binary);
    std::ostringstream content;
    content << in.rdbuf();
    Response res{http::status::ok, version};
    res.set(http::field::server, "hrisim");
    res.set(http::field::content_type, file.content_type);
    res.set(http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("Referrer-Policy", "no-referrer");  // a ?token in the address stays on this server
    res.keep_alive(keep);
    res.body() = content.str();
    res.prepare_payload();
    if (req.method() == http::verb::head) res.body().clear();
    return res;
  }

  void Send(Response res) {
    response_ = std::make_shared<Response>(std::move(res));
    stream_.expires_after(kWriteTimeout);
    http::async_write(stream_, *response_,
                      [self = shared_from_this()](beast::error_code ec, std::size_t) {
                        if (ec) return;
                        if (self->response_->need_eof()) return self->Linger();
                        self->response_.reset();
                        self->Read();
                      });
  }

  // Closes after the client has read the answer (drains what it still sends, for a while).
  void Linger() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.expires_after(std::chrono::seconds(2));
    stream_.async_read_some(asio::buffer(scratch_),
                            [self = shared_from_this()](beast::error_code e, std::size_t) {
                              if (!e) self->Linger();
                            });
  }

  beast::tcp_stream stream_;
  const asio::any_io_executor executor_;  // stream_'s, for Evict from other threads
  Impl* impl_;
  Slot slot_;
  std::string peer_;
  std::uint64_t wait_key_ = 0;  // while waiting for a request (touched on the strand only)
  bool first_ = true;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<Response> response_;
  std::array<char, 4096> scratch_{};
};

}  // namespace

void detail::ServerState::SampleHistory() {
  core->SampleHistory();
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / std::max(1.0, options.state_rate)));
  history_timer->expires_after(period);
  history_timer->async_wait([this](beast::error_code ec) {
    if (!ec && running) SampleHistory();
  });
}

void detail::ServerState::Accept() {
  acceptor->async_accept(asio::make_strand(*ioc), [this](beast::error_code ec, tcp::socket s) {
    if (ec) {
      if (ec == asio::error::operation_aborted || !running) return;
    } else {
      beast::error_code ignored;
      s.set_option(tcp::no_delay(true), ignored);
      const tcp::endpoint remote = s.remote_endpoint(ec);
      if (!ec) {  // else it is gone already
        const std::string peer = PeerKey(remote.address());
        int status = 0;
        Slot slot = AdmitPeer(this, peer, PeerPool::kRequest, status);
        if (!slot && status == 429 && EvictOldest(peer)) {  // room for the newcomer
          slot = AdmitPeer(this, peer, PeerPool::kRequest, status, true);
        }
        if (slot) {
          std::make_shared<HttpSession>(std::move(s), this, std::move(slot))->Run();
        } else if (refusing.load() < kMaxRefusing) {
          std::make_shared<RefusedSession>(std::move(s), this, status)->Run();
        }  // else s closes here, unanswered
      }
    }
    Accept();
  });
}

namespace {}  // namespace

ViewerServer::ViewerServer(hri::LiveSession& session, FrameSource* frames, ViewerOptions options)
    : impl_(std::make_unique<Impl>(session, frames, std::move(options))) {
  impl_->core = std::make_unique<detail::ViewerCore>(session, frames, impl_->options);
}

ViewerServer::~ViewerServer() { Stop(); }

void ViewerServer::Start() {
  Impl& im = *impl_;
  if (im.running) return;
  CheckOptions(im.options);
  beast::error_code ec;
  const std::string bind = im.options.bind == "localhost" ? "127.0.0.1" : im.options.bind;
  const asio::ip::address address = asio::ip::make_address(bind, ec);
  if (ec) throw std::runtime_error("viewer: bad bind address '" + im.options.bind + "'");
  if (!IsLoopbackBind(im.options.bind)) {
    std::cerr << "warning: the viewer listens on " << im.options.bind << ":" << im.options.port
              << ", reachable from other machines: anyone there can watch, and whoever has the "
                 "token can drive the robot\n";
  }
  im.ioc = std::make_unique<asio::io_context>(2);
  im.acceptor = std::make_unique<tcp::acceptor>(asio::make_strand(*im.ioc));
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(im.options.port));
  im.acceptor->open(endpoint.protocol(), ec);
  if (!ec) im.acceptor->set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) im.acceptor->bind(endpoint, ec);
  if (!ec) im.acceptor->listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    im.acceptor.reset();
    im.ioc.reset();
    throw std::runtime_error("viewer: cannot listen on " + im.options.bind + ":" +
                             std::to_string(im.options.port) + ": " + ec.message());
  }
  im.port = im.acceptor->local_endpoint().port();
  im.cookie = "hrisim_token_" + std::to_string(im.port);  // cookies are per host, not per port
  im.running = true;
  im.Accept();
  im.history_timer = std::make_unique<asio::steady_timer>(asio::make_strand(*im.ioc));
  im.SampleHistory();
  for (int i = 0; i < 2; ++i) im.threads.emplace_back([&im] { im.ioc->run(); });
}

void ViewerServer::Stop() {
  Impl& im = *impl_;
  if (!im.running.exchange(false)) return;
  asio::post(im.acceptor->get_executor(), [&im] {
    beast::error_code ec;
    im.acceptor->close(ec);
  });
  im.ioc->stop();
  for (std::thread& t : im.threads) t.join();
  im.threads.clear();
  im.acceptor.reset();
  im.history_timer.reset();
  im.ioc.reset();  // destroys the pending handlers and with them every connection
}

int ViewerServer::port() const { return impl_->port; }

std::size_t ViewerServer::client_count() const { return impl_->ClientCount(); }

std::size_t ViewerServer::stream_count() const {
  return impl_->peers.count(detail::PeerPool::kStream);
}

std::size_t ViewerServer::request_count() const {
  return impl_->peers.count(detail::PeerPool::kRequest);
}

std::size_t ViewerServer::peer_count(const std::string& peer) const {
  return impl_->peers.count(peer, detail::PeerPool::kRequest) +
         impl_->peers.count(peer, detail::PeerPool::kStream);
}

}  // namespace hrisim::net
