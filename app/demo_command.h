// `hrisim demo [SCENARIO] [--port 8080] [--bind 127.0.0.1] [--token T | --no-token] [--domain 0]
// [--no-render] [--no-loop] [--idle-poll] [--size WxH] [--msaa N] [--jpeg-quality Q]
// [--twist-topic NAME] [--record BAG [--force]]`: a
// live, real-time session with the DDS bridge; the renderer and the viewer plug in through
// StartDemoServices (see below). Ctrl-C or SIGTERM stops it cleanly.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

namespace hrisim::hri {
class LiveSession;
}

namespace hrisim::app {

/// Options of `hrisim demo`.
struct DemoOptions {
  std::string scenario;  ///< default: assets/scenarios/case1.yaml, else ideal_tracking.yaml
  int port = 8080;       ///< viewer server port, [1, 65535]
  std::string bind = "127.0.0.1";  ///< viewer server address
  /// The viewer's token (net::CheckViewerToken's form); "" makes a random one, unless no_token.
  std::string token;
  bool no_token = false;         ///< anyone may drive through the viewer (a loopback bind only)
  int domain = -1;               ///< DDS domain; -1: ROS_DOMAIN_ID when set, else 0
  bool no_render = false;        ///< no renderer (the viewer shows state only)
  bool idle_poll = false;        ///< keep every CPU awake with a SCHED_IDLE spinner
  std::string size = "640x480";  ///< first picture size WIDTHxHEIGHT, 160x120 to 1920x1080
  int msaa = 1;                  ///< samples per pixel, 0 (no smoothing), 1 (FXAA pass) to 8
  int jpeg_quality = 85;         ///< 1..100
  bool no_loop = false;          ///< hold at the end of the scenario instead of restarting
  double joint_state_rate_hz = 100.0;
  double status_rate_hz = 20.0;
  std::string twist_topic;  ///< ROS 2 topic of unstamped twists ("" for none)
  std::string record;       ///< a ROS 2 bag folder to record the session into ("" for none)
  bool force = false;       ///< replace an existing bag folder
  /// The control law of every scenario the session runs (controller.type); "" keeps each one's.
  std::string controller;
};

/// Something that runs beside the live session during a demo (the renderer, the viewer server).
/// Created after the session and the DDS bridge exist (before the session starts); destroyed
/// after the session stops, in reverse order of creation.
class DemoService {
 public:
  virtual ~DemoService() = default;
  /// One line for the terminal, e.g. "viewer: http://127.0.0.1:8080/".
  virtual std::string Describe() const = 0;
};

/// The hook for the renderer and the viewer: builds the services of a demo. Until they exist it
/// returns none. Throws std::runtime_error when a service cannot start (the demo exits 1).
std::vector<std::unique_ptr<DemoService>> StartDemoServices(hri::LiveSession& session,
                                                            const DemoOptions& options);

/// The viewer token a demo uses: "" with --no-token, --token's, else a random one. Throws
/// ArgumentError naming the option for a malformed --token, or --no-token on an address that is
/// not loopback.
std::string DemoToken(const DemoOptions& options);

/// Parses "WIDTHxHEIGHT" (pixels, 160x120 to 1920x1080); false when malformed or out of range.
bool ParsePictureSize(const std::string& text, int& width, int& height);

/// Adds the `demo` subcommand to `app`.
CLI::App* AddDemoCommand(CLI::App& app, DemoOptions& options);

/// Runs the demo until SIGINT or SIGTERM; exit 0 after a clean stop, 1 when DDS or a service
/// fails, 2 for bad input.
int RunDemoCommand(const DemoOptions& options);

}  // namespace hrisim::app
