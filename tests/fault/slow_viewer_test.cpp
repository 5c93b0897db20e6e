// Viewer clients that stop reading (an MJPEG stream and a WebSocket with a 4 KiB receive buffer,
// never read): the session stays in real time and the other viewers keep getting frames.
#include <atomic>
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

struct Window {
  double speed = 0.0;       // sim time / wall time
  double late_share = 0.0;  // ticks late by more than a period / ticks
  double reader_fps = 0.0;
  double ws_fps = 0.0;
};

// Sim-time speed, the share of late ticks and the frame rates of the readers over `seconds`.
Window Measure(Demo& demo, const MjpegReader& mjpeg, const WsReader& ws, double seconds) {
  Window w;
  const std::optional<json> a = demo.Status();
  const long mjpeg0 = mjpeg.frames(), ws0 = ws.frames();
  const auto t0 = Clock::now();
  Sleep(seconds);
  const double wall = Seconds(t0);
  const long mjpeg1 = mjpeg.frames(), ws1 = ws.frames();
  const std::optional<json> b = demo.Status();
  if (!a || !b) return w;
  w.speed = ((*b)["sim_time"].get<double>() - (*a)["sim_time"].get<double>()) / wall;
  const double ticks =
      (*b)["lateness"]["ticks"].get<double>() - (*a)["lateness"]["ticks"].get<double>();
  const double late = (*b)["lateness"]["late_over_period"].get<double>() -
                      (*a)["lateness"]["late_over_period"].get<double>();
  w.late_share = ticks > 0 ? late / ticks : 1.0;
  w.reader_fps = static_cast<double>(mjpeg1 - mjpeg0) / wall;
  w.ws_fps = static_cast<double>(ws1 - ws0) / wall;
  return w;
}

TEST(SlowViewerTest, StalledClientsLeaveTheSessionAndOtherViewersAlone) {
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
  Sleep(1.0);  // the readers are under way
  ASSERT_TRUE(ws.ok());
  const Window before = Measure(demo, reader, ws, 4.0);

  // The stalled clients: a 4 KiB receive buffer each, requests sent, never a byte read.
  net::testing::Socket stalled_mjpeg(demo.port(), 2.0, 4096);
  ASSERT_TRUE(stalled_mjpeg.Send("GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"));
  net::testing::Socket stalled_ws(demo.port(), 2.0, 4096);
  ASSERT_TRUE(stalled_ws.Send(
      "GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"));
  Sleep(2.0);  // their socket buffers fill (a frame is tens of kB)
  const std::optional<json> during = demo.Status();
  ASSERT_TRUE(during);
  EXPECT_GE((*during)["clients"].get<int>(), 4) << "the stalled clients are still connected";
  const Window after = Measure(demo, reader, ws, 6.0);
  const std::optional<json> end = demo.Status();
  ASSERT_TRUE(end);

  std::printf(
      "before: speed %.4f, late ticks %.2f %%, MJPEG reader %.1f fps, WebSocket %.1f fps\n"
      "with two stalled clients: speed %.4f, late ticks %.2f %%, MJPEG reader %.1f fps, "
      "WebSocket %.1f fps; real-time factor %.4f; lateness p99 %.3f ms, p99.9 %.3f ms, max %.3f "
      "ms\n",
      before.speed, 100 * before.late_share, before.reader_fps, before.ws_fps, after.speed,
      100 * after.late_share, after.reader_fps, after.ws_fps,
      (*end)["realtime_factor"].get<double>(), 1e3 * (*end)["lateness"]["p99"].get<double>(),
      1e3 * (*end)["lateness"]["p999"].get<double>(),
      1e3 * (*end)["lateness"]["max"].get<double>());

  // Real time: the sim thread catches up late ticks, so sim time keeps the wall clock's pace to
  // the status requests' delays (3 % over 6 s is 180 ms); a sim thread held up by a stalled
  // socket would fall behind by the whole stall. The share of late ticks depends on the machine
  // (its idle CPUs wake late) and is a figure for the docs, not an assertion.
  EXPECT_NEAR(after.speed, 1.0, 0.03);
  EXPECT_NEAR((*end)["realtime_factor"].get<double>(), 1.0, 0.03);
  // The other viewers: each client gets the newest frame when its previous write is done, so a
  // stalled client takes nothing from the others, whose rate stays at its value before the stall
  // within the renderer thread's share of a loaded machine (a blocked writer would give 0 fps).
  // Measured: 28 fps against 30 before. The bounds sit at a fifth and a tenth of those, where a
  // loaded machine's renderer share cannot reach them and a blocked writer (0 fps) does.
  EXPECT_GT(after.reader_fps, 0.2 * before.reader_fps);
  EXPECT_GT(after.ws_fps, 0.2 * before.ws_fps);
  EXPECT_GT(after.reader_fps, 3.0);
  EXPECT_GT(after.ws_fps, 3.0);
  EXPECT_EQ(demo.Stop(), 0) << demo.Output();
}

}  // namespace
}  // namespace hrisim::fault
