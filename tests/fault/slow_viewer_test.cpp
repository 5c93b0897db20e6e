// Viewer clients that stop reading (an MJPEG stream and a WebSocket with a 4 KiB receive buffer,
// never read): the session runs on, paced to the wall clock, and the other viewers keep getting
// frames. Behaviour only: the frame rates and the speed against the wall clock are printed.
#include <sys/ioctl.h>

#include <atomic>
#include <cstdio>
#include <cstring>

#include "demo_util.h"
#include "render_skip.h"

namespace hrisim::fault {
namespace {

constexpr int kDomain = 72;

// Reads /stream.mjpg until `stop`, counting the frames (one multipart boundary each).
class MjpegReader {
 public:
  explicit MjpegReader(int port) {
    thread_ = std::thread([this, port] {
      net::testing::Socket socket(port, 2.0);
      if (!socket.ok() || !socket.Send("GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")) {
        return;
      }
      std::string head;
      if (!socket.ReadUntil("\r\n\r\n", head) || head.find(" 200 ") == std::string::npos) return;
      std::string part;
      while (!stop_ && socket.ReadUntil("--hrisimframe", part)) frames_.fetch_add(1);
    });
  }
  ~MjpegReader() {
    stop_ = true;
    thread_.join();
  }
  long frames() const { return frames_.load(); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<long> frames_{0};
  std::thread thread_;
};

// Reads /ws until `stop`, counting the distinct pictures (binary "HRF1" messages).
class WsReader {
 public:
  explicit WsReader(int port) {
    thread_ = std::thread([this, port] {
      net::testing::WsClient ws(port, 2.0);
      ok_ = ws.ok();
      std::uint64_t last_sequence = 0;
      while (!stop_) {
        const std::optional<net::testing::WsMessage> m = ws.Read();
        if (!m) break;
        if (m->opcode != 2 || m->payload.size() <= 32 || m->payload.compare(0, 4, "HRF1") != 0) {
          continue;
        }
        std::uint64_t sequence = 0;
        std::memcpy(&sequence, m->payload.data() + 24, 8);
        if (sequence != last_sequence) frames_.fetch_add(1);
        last_sequence = sequence;
      }
    });
  }
  ~WsReader() {
    stop_ = true;
    thread_.join();
  }
  bool ok() const { return ok_.load(); }
  long frames() const { return frames_.load(); }

 private:
  std::atomic<bool> stop_{false}, ok_{false};
  std::atomic<long> frames_{0};
  std::thread thread_;
};

// Bytes the kernel holds for a socket, unread.
int Unread(int fd) {
  int n = 0;
  return ::ioctl(fd, FIONREAD, &n) == 0 ? n : 0;
}

// What two /api/status samples and the readers' counts say about the window between them.
struct Window {
  double wall = 0.0, sim = 0.0;  // s
  long mjpeg = 0, ws = 0;        // frames
  std::string Describe() const {
    char text[200];
    std::snprintf(text, sizeof text,
                  "%.3f s of sim time in %.3f s (speed %.4f); MJPEG reader %ld frames (%.1f fps), "
                  "WebSocket %ld (%.1f fps)",
                  sim, wall, sim / wall, mjpeg, mjpeg / wall, ws, ws / wall);
    return text;
  }
};

TEST(SlowViewerTest, StalledClientsLeaveTheSessionAndOtherViewersAlone) {
  const auto spawned = Clock::now();  // the demo's sim time can never be ahead of this
  Demo demo(kDomain, {});
  ASSERT_TRUE(demo.started()) << demo.Output();
  const std::optional<json> first = demo.Status();
  ASSERT_TRUE(first);
  if ((*first)["renderer_status"] != "ok") {
    const std::string status = (*first)["renderer_status"].dump();
    if (!hrisim::testing::NoEglDisplay(status)) FAIL() << "the renderer failed: " << status;
    GTEST_SKIP() << "no EGL display here: " << status;
  }
  // /stream.mjpg answers 503 until the first frame exists.
  const auto t0 = Clock::now();
  while (Seconds(t0) < 10.0) {
    const std::optional<json> s = demo.Status();
    if (s && (*s)["frame"]["available"].get<bool>()) break;
    Sleep(0.05);
  }
  MjpegReader reader(demo.port());
  WsReader ws(demo.port());
  // The readers are under way once each has its first frame (a frame at 30 fps: up to 10 s).
  const auto readers = Clock::now();
  while ((reader.frames() < 1 || ws.frames() < 1) && Seconds(readers) < 10.0) Sleep(0.01);
  ASSERT_TRUE(ws.ok());
  ASSERT_GE(reader.frames(), 1);
  ASSERT_GE(ws.frames(), 1);

  // The stalled clients: a 4 KiB receive buffer each, requests sent, never a byte read. Stalled
  // once the server is writing to them (a frame is tens of kB: more than both buffers hold).
  net::testing::Socket stalled_mjpeg(demo.port(), 2.0, 4096);
  ASSERT_TRUE(stalled_mjpeg.Send("GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"));
  net::testing::Socket stalled_ws(demo.port(), 2.0, 4096);
  ASSERT_TRUE(stalled_ws.Send(
      "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"));
  const auto stalling = Clock::now();
  while ((Unread(stalled_mjpeg.fd()) == 0 || Unread(stalled_ws.fd()) == 0) &&
         Seconds(stalling) < 10.0) {
    Sleep(0.01);
  }
  ASSERT_GT(Unread(stalled_mjpeg.fd()), 0);
  ASSERT_GT(Unread(stalled_ws.fd()), 0);
  const std::optional<json> during = demo.Status();
  ASSERT_TRUE(during);
  EXPECT_GE((*during)["clients"].get<int>(), 4) << "the stalled clients are still connected";

  // With them stalled: each reader gets 60 new frames (2 s at 30 fps) and the session simulates
  // 2 s, within 20 s, ten times as long. A sim thread or a frame writer held up by a stalled
  // socket would get neither.
  const std::optional<json> a = demo.Status();
  ASSERT_TRUE(a);
  const double sim0 = (*a)["sim_time"].get<double>();
  const long mjpeg0 = reader.frames(), ws0 = ws.frames();
  const auto w0 = Clock::now();
  double sim = sim0;
  while ((reader.frames() < mjpeg0 + 60 || ws.frames() < ws0 + 60 || sim < sim0 + 2.0) &&
         Seconds(w0) < 20.0) {
    Sleep(0.05);
    if (const std::optional<json> s = demo.Status()) sim = (*s)["sim_time"].get<double>();
  }
  Window after;
  after.wall = Seconds(w0);
  after.sim = sim - sim0;
  after.mjpeg = reader.frames() - mjpeg0;
  after.ws = ws.frames() - ws0;
  const std::optional<json> end = demo.Status();
  ASSERT_TRUE(end);
  const double since_spawn = Seconds(spawned);
  std::printf(
      "with two stalled clients: %s; real-time factor %.4f; lateness p99 %.3f ms, p99.9 "
      "%.3f ms, max %.3f ms\n",
      after.Describe().c_str(), (*end)["realtime_factor"].get<double>(),
      1e3 * (*end)["lateness"]["p99"].get<double>(), 1e3 * (*end)["lateness"]["p999"].get<double>(),
      1e3 * (*end)["lateness"]["max"].get<double>());
  EXPECT_GE(after.mjpeg, 60);
  EXPECT_GE(after.ws, 60);
  EXPECT_GE(after.sim, 2.0);
  // Paced to the wall clock: the session's sim time is never ahead of the time since the demo
  // was started (a sim thread that ran free would be far ahead).
  EXPECT_LE((*end)["sim_time"].get<double>(), since_spawn);
  EXPECT_EQ((*end)["mode"], "running");
  EXPECT_EQ(demo.Stop(), 0) << demo.Output();
}

}  // namespace
}  // namespace hrisim::fault
