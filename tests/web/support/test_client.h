// Minimal blocking HTTP and WebSocket clients over POSIX sockets, for the viewer server tests.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <thread>

namespace hrisim::net::testing {

/// Sleeps `s` seconds of wall time.
inline void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// Polls `condition` every 20 ms for up to `timeout_s` s of wall time; whether it held.
template <typename F>
bool WaitFor(F condition, double timeout_s = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    Sleep(0.02);
  }
  return condition();
}

/// A connected TCP socket to 127.0.0.1 (closed on destruction).
class Socket {
 public:
  /// Connects; `receive_buffer` > 0 shrinks SO_RCVBUF first (for a slow client); `source`, a
  /// loopback address such as "127.0.0.2", is the address to connect from ("": any).
  explicit Socket(int port, double timeout_s = 5.0, int receive_buffer = 0,
                  const std::string& source = "");
  ~Socket();
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  bool ok() const { return fd_ >= 0; }
  /// Sends everything (false on error).
  bool Send(const std::string& data);
  /// Reads exactly n bytes into out (false on error, timeout or EOF).
  bool ReadExact(std::size_t n, std::string& out);
  /// Reads up to and including `delimiter` (false on error, timeout or EOF).
  bool ReadUntil(const std::string& delimiter, std::string& out);
  /// Reads until EOF (or timeout).
  std::string ReadAll();
  int fd() const { return fd_; }

 private:
  bool Fill();
  int fd_ = -1;
  std::string pending_;
};

struct HttpResponse {
  int status = 0;                              ///< 0 when no answer came
  std::map<std::string, std::string> headers;  ///< lower-case names
  std::string body;
};

/// Sends a raw request (should carry "Connection: close") from `source` (see Socket) and reads
/// the whole answer.
HttpResponse RawRequest(int port, const std::string& request, const std::string& source = "");
/// GET `target` (sent verbatim); `headers`: more header lines, each ending in "\r\n".
HttpResponse Get(int port, const std::string& target, const std::string& headers = "");
/// POST `body` as JSON; `headers` as for Get.
HttpResponse Post(int port, const std::string& target, const std::string& body,
                  const std::string& headers = "", const std::string& source = "");
/// Parses the status line and headers of `head` (up to the blank line).
HttpResponse ParseHead(const std::string& head);

/// A WebSocket message.
struct WsMessage {
  int opcode = 0;  ///< 1 text, 2 binary, 8 close
  std::string payload;
};

/// A WebSocket client of /ws.
class WsClient {
 public:
  /// Upgrades `target` (/ws, perhaps with a query); `headers`: more header lines, each ending in
  /// "\r\n".
  explicit WsClient(int port, double timeout_s = 5.0, int receive_buffer = 0,
                    const std::string& target = "/ws", const std::string& headers = "");
  /// True when the upgrade answer was 101.
  bool ok() const { return upgraded_; }
  /// Sends a masked text (or binary) message.
  bool SendText(const std::string& text, int opcode = 1);
  /// Reads the next message, its fragments joined (pings are answered and skipped); nullopt on
  /// error or timeout.
  std::optional<WsMessage> Read();
  /// Reads messages until a text message of this "type" (skipping frames and states).
  std::optional<std::string> ReadType(const std::string& type, int max_messages = 2000);
  Socket& socket() { return socket_; }

 private:
  Socket socket_;
  bool upgraded_ = false;
};

}  // namespace hrisim::net::testing
