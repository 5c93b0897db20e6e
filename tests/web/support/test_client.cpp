#include "test_client.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <random>

namespace hrisim::net::testing {

Socket::Socket(int port, double timeout_s, int receive_buffer, const std::string& source) {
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
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  const bool bound =
      source.empty() || (::inet_pton(AF_INET, source.c_str(), &local.sin_addr) == 1 &&
                         (ntohl(local.sin_addr.s_addr) >> 24) == 127 &&  // loopback sources only
                         ::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local) == 0);
  if (!bound || ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

Socket::~Socket() {
  if (fd_ >= 0) ::close(fd_);
}

bool Socket::Send(const std::string& data) {
  std::size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd_, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

bool Socket::Fill() {
  char buffer[65536];
  const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
  if (n <= 0) return false;
  pending_.append(buffer, static_cast<std::size_t>(n));
  return true;
}

bool Socket::ReadExact(std::size_t n, std::string& out) {
  while (pending_.size() < n) {
    if (!Fill()) return false;
  }
  out = pending_.substr(0, n);
  pending_.erase(0, n);
  return true;
}

bool Socket::ReadUntil(const std::string& delimiter, std::string& out) {
  std::size_t pos;
  while ((pos = pending_.find(delimiter)) == std::string::npos) {
    if (!Fill()) return false;
  }
  out = pending_.substr(0, pos + delimiter.size());
  pending_.erase(0, pos + delimiter.size());
  return true;
}

std::string Socket::ReadAll() {
  while (Fill()) {
  }
  std::string out;
  out.swap(pending_);
  return out;
}

HttpResponse ParseHead(const std::string& head) {
  HttpResponse r;
  const std::size_t line_end = head.find("\r\n");
  const std::string status_line = head.substr(0, line_end);
  if (status_line.rfind("HTTP/1.", 0) != 0 || status_line.size() < 12) return r;
  r.status = std::atoi(status_line.c_str() + 9);
  std::size_t pos = line_end + 2;
  while (pos < head.size()) {
    const std::size_t end = head.find("\r\n", pos);
    if (end == std::string::npos || end == pos) break;
    const std::string line = head.substr(pos, end - pos);
    const std::size_t colon = line.find(':');
    if (colon != std::string::npos) {
      std::string name = line.substr(0, colon);
      std::transform(name.begin(), name.end(), name.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      std::string value = line.substr(colon + 1);
      while (!value.empty() && value.front() == ' ') value.erase(0, 1);
      r.headers[name] = value;
    }
    pos = end + 2;
  }
  return r;
}

HttpResponse RawRequest(int port, const std::string& request, const std::string& source) {
  Socket socket(port, 5.0, 0, source);
  if (!socket.ok() || !socket.Send(request)) return {};
  const std::string all = socket.ReadAll();
  const std::size_t split = all.find("\r\n\r\n");
  if (split == std::string::npos) return {};
  HttpResponse r = ParseHead(all.substr(0, split + 2));
  r.body = all.substr(split + 4);
  return r;
}

HttpResponse Get(int port, const std::string& target, const std::string& headers) {
  return RawRequest(
      port,
      "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" + headers + "\r\n");
}

HttpResponse Post(int port, const std::string& target, const std::string& body,
                  const std::string& headers, const std::string& source) {
  return RawRequest(port,
                    "POST " + target +
                        " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n"
                        "Content-Type: application/json\r\nContent-Length: " +
                        std::to_string(body.size()) + "\r\n" + headers + "\r\n" + body,
                    source);
}

WsClient::WsClient(int port, double timeout_s, int receive_buffer, const std::string& target,
                   const std::string& headers)
    : socket_(port, timeout_s, receive_buffer) {
  if (!socket_.ok()) return;
  const std::string request =
      "GET " + target +
      " HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n" +
      headers + "\r\n";
  std::string head;
  if (!socket_.Send(request) || !socket_.ReadUntil("\r\n\r\n", head)) return;
  upgraded_ = ParseHead(head).status == 101;
}

bool WsClient::SendText(const std::string& text, int opcode) {
  std::string frame;
  frame.push_back(static_cast<char>(0x80 | opcode));
  const std::size_t n = text.size();
  if (n < 126) {
    frame.push_back(static_cast<char>(0x80 | n));
  } else if (n < 65536) {
    frame.push_back(static_cast<char>(0x80 | 126));
    frame.push_back(static_cast<char>((n >> 8) & 0xff));
    frame.push_back(static_cast<char>(n & 0xff));
  } else {
    frame.push_back(static_cast<char>(0x80 | 127));
    for (int i = 7; i >= 0; --i) frame.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  }
  const unsigned char mask[4] = {0x12, 0x34, 0x56, 0x78};
  frame.append(reinterpret_cast<const char*>(mask), 4);
  for (std::size_t i = 0; i < n; ++i) frame.push_back(static_cast<char>(text[i] ^ mask[i % 4]));
  return socket_.Send(frame);
}

std::optional<WsMessage> WsClient::Read() {
  WsMessage whole;  // a fragmented message: its first frame's opcode and every frame's payload
  bool fragmented = false;
  for (;;) {
    std::string head;
    if (!socket_.ReadExact(2, head)) return std::nullopt;
    const bool fin = (static_cast<unsigned char>(head[0]) & 0x80) != 0;
    const int opcode = static_cast<unsigned char>(head[0]) & 0x0f;
    std::uint64_t length = static_cast<unsigned char>(head[1]) & 0x7f;
    std::string ext;
    if (length == 126) {
      if (!socket_.ReadExact(2, ext)) return std::nullopt;
      length = (static_cast<unsigned char>(ext[0]) << 8) | static_cast<unsigned char>(ext[1]);
    } else if (length == 127) {
      if (!socket_.ReadExact(8, ext)) return std::nullopt;
      length = 0;
      for (int i = 0; i < 8; ++i) length = (length << 8) | static_cast<unsigned char>(ext[i]);
    }
    WsMessage message;
    message.opcode = opcode;
    if (!socket_.ReadExact(length, message.payload)) return std::nullopt;
    if (opcode == 9) {  // ping: answer and go on (control frames may come between fragments)
      SendText(message.payload, 10);
      continue;
    }
    if (opcode == 0 && fragmented) {  // a continuation (RFC 6455, 5.4)
      whole.payload += message.payload;
      if (!fin) continue;
      return whole;
    }
    if (!fin && opcode < 8) {  // the first frame of a fragmented message
      whole = std::move(message);
      fragmented = true;
      continue;
    }
    return message;
  }
}

std::optional<std::string> WsClient::ReadType(const std::string& type, int max_messages) {
  const std::string tag = "\"type\":\"" + type + "\"";
  for (int i = 0; i < max_messages; ++i) {
    std::optional<WsMessage> m = Read();
    if (!m) return std::nullopt;
    if (m->opcode == 1 && m->payload.find(tag) != std::string::npos) return m->payload;
    if (m->opcode == 8) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace hrisim::net::testing
