// libFuzzer: the viewer server's HTTP side end to end. Each input is the byte stream of one
// client connection (any number of requests, pipelined) sent to a real ViewerServer over
// loopback TCP; the client then half-closes and reads until the server closes. So the input goes
// through Beast's request parser with the server's header and body limits, the router, the static
// files, the JSON API and the WebSocket and MJPEG upgrades, as a browser reaches them.
// Checked: the server answers within the time limit and closes (no hang), every answer starts with
// an HTTP status line, and nothing outside the web root is ever served: the web root is a scratch
// copy of web_viewer/ holding a symlink to a file outside it, next to a sibling folder whose name
// extends the root's; both outside files hold a canary that must never appear in an answer
// (unless the request itself carried it: an error may quote the request).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "hrisim/net/viewer_server.h"

namespace {

namespace fs = std::filesystem;
constexpr std::string_view kCanary = "HRISIM-FUZZ-CANARY-outside-the-web-root";
constexpr int kReadTimeoutMs = 8000;  // below libFuzzer's -timeout=10

[[noreturn]] void Fail(const char* what, std::string_view detail = {}) {
  std::fprintf(stderr, "fuzz_http: %s\n%.*s\n", what,
               static_cast<int>(std::min<std::size_t>(detail.size(), 2000)), detail.data());
  std::abort();
}

void WriteFile(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

struct Env {
  Env() {
    char pattern[] = "/tmp/hrisim-fuzz-http-XXXXXX";
    if (!mkdtemp(pattern)) Fail("mkdtemp");
    scratch = pattern;
    const fs::path root = scratch / "web";
    fs::create_directories(root);
    for (const auto& entry : fs::directory_iterator(HRISIM_WEB_ROOT)) {
      if (entry.is_regular_file()) fs::copy_file(entry.path(), root / entry.path().filename());
    }
    WriteFile(scratch / "secret.txt", kCanary);
    fs::create_directories(scratch / "web-private");
    WriteFile(scratch / "web-private" / "secret.txt", kCanary);
    fs::create_symlink(scratch / "secret.txt", root / "leak.txt");
    fs::create_directories(root / "sub");
    fs::create_symlink(scratch / "web-private", root / "sub" / "private");

    hrisim::net::ViewerOptions options;
    // Every input comes from 127.0.0.1 at the fuzzer's pace: no request rate limit, so each one
    // reaches the router instead of a 429.
    options.requests_per_second = 1e6;
    options.request_burst = 1e6;
    options.port = 0;
    options.web_root = root.string();
    options.scenario_names = {"fuzz"};
    server = std::make_unique<hrisim::net::ViewerServer>(session, &frames, options);
    server->Start();
    port = server->port();
  }
  ~Env() {
    server->Stop();
    std::error_code ec;
    fs::remove_all(scratch, ec);
  }
  fs::path scratch;
  hrisim::hri::LiveSession session{hrisim::fuzz::TinyScenario()};
  hrisim::fuzz::StubFrames frames;
  std::unique_ptr<hrisim::net::ViewerServer> server;
  int port = 0;
};

Env* g_env = nullptr;

void StopServer() {
  delete g_env;  // joins the server threads before exit, removes the scratch folder
  g_env = nullptr;
}

// Sends `request` on a fresh connection, half-closes, reads the answer until the server closes.
std::string Exchange(int port, std::string_view request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) Fail("socket");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  // Closed with a reset, not into TIME_WAIT: thousands of connections a second would use up the
  // loopback's ephemeral ports within a minute.
  const linger reset{1, 0};
  setsockopt(fd, SOL_SOCKET, SO_LINGER, &reset, sizeof reset);
  // A burst of connections can fill the loopback's queues for a moment: retry for up to 2 s.
  for (int attempt = 0; connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0;) {
    if (++attempt == 200) Fail("connect", std::strerror(errno));
    usleep(10000);
  }
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  std::string answer;
  char buffer[16384];
  std::size_t sent = 0;
  bool open = true;
  if (request.empty()) shutdown(fd, SHUT_WR);  // nothing to send: half-close at once
  // Write and read together: the server may answer (and stop reading) before the input ends.
  while (open) {
    pollfd p{fd, POLLIN, 0};
    if (sent < request.size()) p.events |= POLLOUT;
    const int ready = poll(&p, 1, kReadTimeoutMs);
    if (ready == 0) Fail("the server neither answered nor closed in time", answer);
    if (ready < 0) {
      if (errno == EINTR) continue;  // libFuzzer's timers
      Fail("poll");
    }
    if (p.revents & POLLOUT) {
      const ssize_t n = send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
      if (n < 0) {
        sent = request.size();  // the server closed its side; read what it said
      } else {
        sent += static_cast<std::size_t>(n);
      }
      if (sent == request.size()) shutdown(fd, SHUT_WR);
    }
    if (p.revents & (POLLIN | POLLHUP | POLLERR)) {
      const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
      if (n <= 0) {
        open = false;
      } else {
        answer.append(buffer, static_cast<std::size_t>(n));
      }
    }
  }
  if (sent < request.size()) shutdown(fd, SHUT_WR);
  close(fd);
  return answer;
}

// How many times `needle` occurs in `text` (overlaps included).
std::size_t Occurrences(std::string_view text, std::string_view needle) {
  std::size_t count = 0;
  for (std::size_t at = text.find(needle); at != std::string_view::npos;
       at = text.find(needle, at + 1)) {
    ++count;
  }
  return count;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_env = new Env;
  std::atexit(StopServer);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view request(reinterpret_cast<const char*>(data), size);
  const std::string answer = Exchange(g_env->port, request);
  // An error may quote the request (an unknown field's name), and the fuzzer learns the canary
  // from this very comparison: only a canary the request did not carry is a served file.
  if (Occurrences(answer, kCanary) > Occurrences(request, kCanary)) {
    Fail("served a file outside the web root", answer);
  }
  if (!answer.empty() && answer.rfind("HTTP/1.", 0) != 0) Fail("not an HTTP answer", answer);
  return 0;
}
