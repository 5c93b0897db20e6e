// The viewer server's streams on Beast: MJPEG (GET /stream.mjpg) and the page's WebSocket (/ws).
// Each sends the newest frame when its previous write is done (a one-slot mailbox: older frames
// are dropped, never queued), so a slow client only slows itself.
#include <algorithm>
#include <array>
#include <boost/beast/websocket.hpp>
#include <cstring>
#include <deque>
#include <sstream>

#include "viewer_transport.h"

namespace hrisim::net::detail {
namespace {

namespace websocket = beast::websocket;
using Impl = ServerState;

constexpr auto kPollPeriod = std::chrono::milliseconds(10);
constexpr std::size_t kMaxReplies = 64;
constexpr const char* kBoundary = "hrisimframe";

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Sends the newest frame as an MJPEG part whenever the previous part has been written.
class MjpegSession : public std::enable_shared_from_this<MjpegSession> {
 public:
  MjpegSession(beast::tcp_stream stream, Impl* impl, Slot slot)
      : stream_(std::move(stream)),
        timer_(stream_.get_executor()),
        impl_(impl),
        slot_(std::move(slot)) {}

  void Run() {
    head_ = std::string("HTTP/1.1 200 OK\r\nServer: hrisim\r\nCache-Control: no-store\r\n") +
            "Connection: close\r\nContent-Type: multipart/x-mixed-replace; boundary=" + kBoundary +
            "\r\n\r\n";
    stream_.expires_after(kWriteTimeout);
    asio::async_write(stream_, asio::buffer(head_),
                      [self = shared_from_this()](beast::error_code ec, std::size_t) {
                        if (ec) return self->Close();
                        self->Watch();
                        self->Pump();
                      });
  }

 private:
  // Reads (and ignores) anything the client sends, to notice when it goes away.
  void Watch() {
    stream_.socket().async_read_some(
        asio::buffer(scratch_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
          if (ec) return self->Close();
          self->Watch();
        });
  }
  void Close() {
    if (closed_) return;
    closed_ = true;
    timer_.cancel();
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.socket().close(ec);
  }
  void Wait() {
    if (closed_) return;
    timer_.expires_after(kPollPeriod);
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->Pump();
    });
  }
  void Pump() {
    if (closed_) return;
    const double period = 1.0 / std::max(1.0, impl_->options.frame_rate);
    std::shared_ptr<const EncodedFrame> frame = impl_->frames->Latest();
    const auto now = Clock::now();
    if (!frame || (sent_any_ && frame->sequence == last_sequence_) ||
        (sent_any_ && Seconds(now - last_send_) < 0.9 * period)) {
      return Wait();
    }
    frame_ = std::move(frame);
    last_send_ = now;
    std::ostringstream part;
    part.precision(17);
    part << "--" << kBoundary
         << "\r\nContent-Type: image/jpeg\r\nContent-Length: " << frame_->jpeg.size()
         << "\r\nX-Sim-Time: " << frame_->sim_time << "\r\nX-Capture-Time: " << frame_->capture_time
         << "\r\nX-Frame-Sequence: " << frame_->sequence << "\r\n\r\n";
    part_head_ = part.str();
    const std::array<asio::const_buffer, 3> buffers{
        asio::buffer(part_head_), asio::buffer(frame_->jpeg), asio::buffer("\r\n", 2)};
    stream_.expires_after(kWriteTimeout);
    asio::async_write(stream_, buffers,
                      [self = shared_from_this()](beast::error_code ec, std::size_t) {
                        if (ec) return self->Close();
                        self->sent_any_ = true;
                        self->last_sequence_ = self->frame_->sequence;
                        self->frame_.reset();
                        self->Wait();
                      });
  }

  beast::tcp_stream stream_;
  asio::steady_timer timer_;
  Impl* impl_;
  Slot slot_;
  std::string head_, part_head_;
  std::shared_ptr<const EncodedFrame> frame_;
  std::array<char, 512> scratch_{};
  std::uint64_t last_sequence_ = 0;
  bool sent_any_ = false;
  bool closed_ = false;
  Clock::time_point last_send_{};
};

// The page's WebSocket: replies, state (JSON) and frames (binary, see viewer_server.h) out,
// one write at a time; commands in.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, Impl* impl, Slot slot, const Access& access)
      : ws_(std::move(socket)), timer_(ws_.get_executor()), impl_(impl), slot_(std::move(slot)) {
    client_.id = "browser-" + std::to_string(impl_->next_client++);
    client_.can_drive = access.can_drive;
    client_.view_only_reason = access.reason;
  }
  ~WsSession() { impl_->core->EndClient(client_); }

  void Run(http::request<http::string_body> req) {
    websocket::stream_base::timeout timeout{};
    timeout.handshake_timeout = std::chrono::seconds(10);
    timeout.idle_timeout = std::chrono::seconds(20);
    timeout.keep_alive_pings = true;
    ws_.set_option(timeout);
    ws_.read_message_max(impl_->options.max_ws_message_bytes);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "hrisim"); }));
    req_ = std::move(req);
    ws_.async_accept(req_, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->replies_.push_back(self->Hello());
      self->Read();
      self->Tick();
    });
  }

 private:
  // The first message: the connection's client id and whether its commands are taken.
  std::string Hello() const {
    std::string hello =
        "{\"type\":\"hello\",\"client_id\":\"" + client_.id +
        "\",\"token_required\":" + (impl_->options.token.empty() ? "false" : "true") +
        ",\"can_drive\":" + (client_.can_drive ? "true" : "false");
    if (!client_.can_drive) hello += ",\"reason\":\"" + client_.view_only_reason + "\"";
    return hello + "}";
  }
  void Read() {
    ws_.async_read(read_buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->closed_ = true;
        self->timer_.cancel();
        return;
      }
      std::string reply;
      if (self->ws_.got_text()) {
        const std::string text = beast::buffers_to_string(self->read_buffer_.data());
        reply = self->impl_->core->HandleText(text, self->client_);
      } else {
        reply = "{\"type\":\"error\",\"message\":\"binary messages are not commands\"}";
      }
      self->read_buffer_.consume(self->read_buffer_.size());
      if (self->replies_.size() < kMaxReplies) self->replies_.push_back(std::move(reply));
      self->Pump();
      self->Read();
    });
  }
  void Tick() {
    if (closed_) return;
    Pump();
    timer_.expires_after(kPollPeriod);
    timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->Tick();
    });
  }
  void Pump() {
    if (writing_ || closed_) return;
    const auto now = Clock::now();
    if (!replies_.empty()) {
      text_ = std::move(replies_.front());
      replies_.pop_front();
      return WriteText();
    }
    const double state_period = 1.0 / std::max(1.0, impl_->options.state_rate);
    if (!sent_state_ || Seconds(now - last_state_) >= 0.95 * state_period) {
      last_state_ = now;
      sent_state_ = true;
      text_ = impl_->core->StateJson(true, impl_->ClientCount(), client_.id);
      return WriteText();
    }
    if (!impl_->frames) return;
    const double frame_period = 1.0 / std::max(1.0, impl_->options.frame_rate);
    std::shared_ptr<const EncodedFrame> frame = impl_->frames->Latest();
    if (!frame || (sent_frame_ && frame->sequence == last_sequence_) ||
        (sent_frame_ && Seconds(now - last_frame_) < 0.9 * frame_period)) {
      return;
    }
    last_frame_ = now;
    frame_ = std::move(frame);
    std::memcpy(header_.data(), "HRF1", 4);
    const std::uint32_t size = 32;
    std::memcpy(header_.data() + 4, &size, 4);  // x86-64 and ARM are little-endian
    std::memcpy(header_.data() + 8, &frame_->sim_time, 8);
    std::memcpy(header_.data() + 16, &frame_->capture_time, 8);
    std::memcpy(header_.data() + 24, &frame_->sequence, 8);
    const std::array<asio::const_buffer, 2> buffers{asio::buffer(header_),
                                                    asio::buffer(frame_->jpeg)};
    writing_ = true;
    ws_.binary(true);
    ws_.async_write(buffers, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) {
        self->closed_ = true;
        self->timer_.cancel();
        return;
      }
      self->sent_frame_ = true;
      self->last_sequence_ = self->frame_->sequence;
      self->frame_.reset();
      self->Pump();
    });
  }
  void WriteText() {
    writing_ = true;
    ws_.text(true);
    ws_.async_write(asio::buffer(text_),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (ec) {
                        self->closed_ = true;
                        self->timer_.cancel();
                        return;
                      }
                      self->Pump();
                    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  asio::steady_timer timer_;
  Impl* impl_;
  Slot slot_;
  detail::ClientState client_;
  http::request<http::string_body> req_;
  beast::flat_buffer read_buffer_;
  std::deque<std::string> replies_;
  std::string text_;
  std::array<unsigned char, 32> header_{};
  std::shared_ptr<const EncodedFrame> frame_;
  bool writing_ = false, closed_ = false, sent_state_ = false, sent_frame_ = false;
  std::uint64_t last_sequence_ = 0;
  Clock::time_point last_state_{}, last_frame_{};
};

}  // namespace

void StartMjpeg(beast::tcp_stream stream, ServerState* impl, Slot slot) {
  std::make_shared<MjpegSession>(std::move(stream), impl, std::move(slot))->Run();
}

void StartWebSocket(tcp::socket socket, ServerState* impl, Slot slot, const Access& access,
                    http::request<http::string_body> req) {
  std::make_shared<WsSession>(std::move(socket), impl, std::move(slot), access)
      ->Run(std::move(req));
}

}  // namespace hrisim::net::detail
