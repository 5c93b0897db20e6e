// The viewer server (README, "The viewer"): the page, the latest frame, an MJPEG stream, the
// status as JSON, pushes over HTTP and a WebSocket for the page. No Boost headers here (pimpl).
//
// WebSocket frame message (binary, little-endian), one per picture:
//   offset  0  char[4]  magic "HRF1"
//   offset  4  uint32   header size in bytes (32 for this version; the JPEG starts there)
//   offset  8  float64  sim_time, s
//   offset 16  float64  capture_time, wall clock, s since the Unix epoch
//   offset 24  uint64   frame sequence
//   offset 32  ...      the JPEG
// Text messages are JSON objects with a "type": "state" (as GET /api/state), "result" or "error".
// GET /api/history: the last `history_seconds` of the plotted state of the current run, sampled
// at the state rate, one array per field.
//
// With a token (ViewerOptions::token), every request other than GET and HEAD and every WebSocket
// command needs it (the Authorization header "token <t>" or "Bearer <t>", the query "?token=<t>",
// or the cookie the server sets for a page loaded with a valid ?token); without it they get 403
// and an error reply, and the connection stays view-only. Wrong tokens are limited per address.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/view/camera.h"

namespace hrisim::hri {
class LiveSession;
}

namespace hrisim::net {

/// One encoded picture of the scene.
struct EncodedFrame {
  std::vector<unsigned char> jpeg;
  double sim_time = 0.0;       ///< s, of the snapshot drawn
  double capture_time = 0.0;   ///< wall clock, s since the Unix epoch
  std::uint64_t sequence = 0;  ///< increases with every new frame
};

/// A point of the robot under a pixel.
/// The link name of a picked gizmo handle starts with this, then move_x, move_y, move_z,
/// turn_x, turn_y or turn_z (point_link is then the world point too).
inline constexpr const char* kGizmoPrefix = "gizmo:";

struct PickedPoint {
  std::string link;  ///< link_1..link_7 (or tool), or a gizmo handle (kGizmoPrefix)
  Eigen::Vector3d point_link = Eigen::Vector3d::Zero();   ///< m, link frame
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();  ///< m, world frame
};

/// The camera orbit the page moves (azimuth, elevation, distance); its defaults are the view the
/// pictures start from.
using CameraPose = view::Camera;

/// Where the pictures come from (the renderer, or a fake in tests). Called from server threads.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The newest frame, or nullptr when there is none yet.
  virtual std::shared_ptr<const EncodedFrame> Latest() const = 0;
  /// Moves the camera (see CameraPose for the convention; target in m, world).
  virtual void SetCamera(const CameraPose& /*camera*/) {}
  /// The size the page shows the pictures at, pixels (160x120 to 1920x1080): the frames to come
  /// are drawn at it.
  virtual void SetViewport(int /*width*/, int /*height*/) {}
  /// The robot point under image coordinates u, v in [0, 1] from the top-left corner (u right).
  virtual std::optional<PickedPoint> Pick(double /*u*/, double /*v*/) const { return std::nullopt; }
  /// Vertical field of view of the pictures, rad (maps drags on the picture to world motion).
  virtual double VerticalFov() const { return CameraPose{}.FovY(); }
};

/// s a stream (WebSocket, MJPEG) may stay blocked in one write before it is closed.
inline constexpr double kStreamWriteTimeout = 10.0;

/// Server settings.
struct ViewerOptions {
  std::string bind = "127.0.0.1";  ///< other addresses are served with a warning on stderr
  int port = 8080;                 ///< 0 picks a free port (see ViewerServer::port)
  std::string web_root;            ///< the web_viewer/ folder; nothing outside it is served
  /// The token that commands need (CheckViewerToken's form); "" lets anyone command, which Start
  /// allows on a loopback bind only.
  std::string token;
  /// Wrong tokens: once an address has sent auth_failures of them within auth_window s (from the
  /// first), its token attempts get 429 for auth_block s.
  std::size_t auth_failures = 10;
  double auth_window = 60.0;
  double auth_block = 60.0;
  /// Connections are counted per remote address (an IPv6 address by its /64) in two pools: streams
  /// (the page's WebSocket, /stream.mjpg) and requests (every other connection: a request being
  /// read or answered, or a keep-alive connection awaiting the next). A peer over its share of the
  /// request pool has its connection that has waited longest for a request closed (429 when all of
  /// its connections are being answered); over its share of streams it gets 429; anyone gets 503
  /// once a pool is full. The other peers keep their shares.
  std::size_t max_streams = 32;            ///< WebSocket and MJPEG clients, all peers; more get 503
  std::size_t max_streams_per_peer = 16;   ///< of those from one peer; more get 429
  std::size_t max_requests = 128;          ///< request connections, all peers; more get 503
  std::size_t max_requests_per_peer = 16;  ///< of those from one peer (see above)
  /// requests per peer (token bucket); more get 429. A page polls at 2 Hz; scripts and tests that
  /// poll the state every few milliseconds stay well within it.
  double requests_per_second = 1000.0;
  double request_burst = 1000.0;  ///< requests a peer may send at once (the bucket size)
  /// s from a request's first byte (a new connection's first request: from the accept) to the end
  /// of its header; past it the connection is closed, as past the two below.
  double header_timeout = 5.0;
  double body_timeout = 10.0;  ///< s from the header's end to the body's end
  double idle_timeout = 15.0;  ///< s a keep-alive connection may wait for its next request
  std::size_t max_request_bytes = 64 * 1024;     ///< larger requests get 413
  std::size_t max_ws_message_bytes = 16 * 1024;  ///< larger WebSocket messages close with 1009
  std::vector<std::string> scenario_names;       ///< offered to the page
  /// Loads a scenario by name for the page's scenario choice (nullopt: unknown name).
  std::function<std::optional<hri::Scenario>(const std::string&)> load_scenario;
  double drag_stiffness = 300.0;  ///< N/m of the spring between the dragged point and the pointer
  /// s of each drag push, renewed every 0.1 s while dragging: a page whose timer is held up by a
  /// busy machine keeps its pull, and one that dies lets go within this time (at once when its
  /// socket closes).
  double drag_push_duration = 0.5;
  /// s: the shortest fade of a released drag's force to zero (raised cosine); 0 lets go at once.
  double drag_release = 0.4;
  /// N/s: the fastest a released drag's force may fall (the fade's steepest slope): a 40 N pull
  /// fades over 2.5 s, 10 N over 0.63 s. A quick grab is close to a step, which the observer
  /// cannot follow either; a release this slow stays well below it on every link.
  double drag_release_rate = 100.0;
  double drag_release_max = 3.0;  ///< s: the longest fade of a released drag
  double history_seconds = 60.0;  ///< s of plot history kept for a new visitor (GET /api/history)
  double frame_rate = 30.0;       ///< most frames per second to each WebSocket/MJPEG client
  double state_rate = 20.0;       ///< most state messages per second to each WebSocket client
};

/// s over which a released drag's force of `force` N fades out (raised cosine): three times as
/// long as the drag took to build that force at `build_rate` (N/s, its fastest build-up), no
/// steeper than drag_release_rate, within [drag_release, drag_release_max]; 0 when drag_release is
/// 0. The observer follows a changing force with a lag, and the tool's error grows with that lag: a
/// force let go more slowly than it was built jolts the tool less than the drag did.
double DragReleaseDuration(const ViewerOptions& options, double force, double build_rate);

/// A fresh random token: 24 bytes (192 bits) from /dev/urandom as 48 hex digits (throws
/// std::runtime_error when /dev/urandom cannot be read).
std::string MakeViewerToken();

/// Why `token` is not a valid viewer token ("" when it is): 16 to 256 characters of A-Z, a-z,
/// 0-9, '_' and '-'.
std::string CheckViewerToken(const std::string& token);

/// Whether `bind` is a loopback address: 127.0.0.0/8, ::1 (also as ::ffff:127.x.y.z) or
/// "localhost".
bool IsLoopbackBind(const std::string& bind);

/// HTTP + WebSocket server on a small thread pool (2 threads); nothing it does blocks the session.
class ViewerServer {
 public:
  /// `session` must outlive the server; `frames` may be null (no pictures: 503 for them).
  ViewerServer(hri::LiveSession& session, FrameSource* frames, ViewerOptions options);
  ~ViewerServer();
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  /// Binds and starts serving (throws std::runtime_error when the address cannot be bound,
  /// std::invalid_argument naming the option and its range when an option is out of range, the
  /// token is malformed, or no token is set on an address that is not loopback).
  void Start();
  /// Closes every connection and joins the threads (idempotent).
  void Stop();
  /// The port actually bound (after Start).
  int port() const;
  /// Open client connections (HTTP, MJPEG and WebSocket).
  std::size_t client_count() const;
  /// Open WebSocket and MJPEG connections (the stream pool).
  std::size_t stream_count() const;
  /// Open connections of the request pool (requests being read or answered, keep-alive waits).
  std::size_t request_count() const;
  /// Open connections of `peer` (an address as text, e.g. "127.0.0.2"), both pools.
  std::size_t peer_count(const std::string& peer) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrisim::net
