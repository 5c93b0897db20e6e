// The viewer server's logic without any networking: static files, the state JSON, pushes and the
// page's commands. The Beast transport (viewer_server.cpp) calls it from its threads.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <mutex>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/viewer_server.h"

namespace hrisim::net::detail {

/// A file to serve, or the status that refuses it.
struct StaticFile {
  int status = 404;          ///< 200 when `path` is a regular file inside the web root
  std::string path;          ///< canonical path of the file
  std::string content_type;  ///< from the extension
};

/// Maps a request target to a file inside `web_root`: `..`, encoded dots, `//`, backslashes and
/// NULs are 400; missing files and anything that resolves outside the root (symlinks) are 404.
StaticFile ResolveStatic(const std::string& web_root, std::string_view target);

/// The path part of a request target (no query string).
std::string_view TargetPath(std::string_view target);

/// POST /api/push's JSON body as a push (source "http", starting now; the client id is
/// `default_client` unless the body names one). Returns "" when it reads, else the reason (the
/// 400 answer's message). The arbiter validates and clamps what it reads.
std::string ParsePushRequest(std::string_view body, const std::string& default_client,
                             hri::Push& push);

/// An HTTP answer: status and JSON body.
struct Reply {
  int status = 200;
  std::string body;
};

/// What the server knows about one WebSocket connection.
struct ClientState {
  std::string id;  ///< client id of its pushes (its drags use id + "/drag")
  /// Whether its commands are taken: false for a connection opened without the server's token,
  /// whose commands get an error reply naming `view_only_reason` and change nothing.
  bool can_drive = true;
  std::string view_only_reason;  ///< no_token, wrong_token or rate_limited (when !can_drive)
  struct Drag {
    int link_index = 0;
    std::string link;
    Eigen::Vector3d point_link = Eigen::Vector3d::Zero();
    Eigen::Vector3d point_world = Eigen::Vector3d::Zero();  ///< where it was grabbed
    double u = 0.0, v = 0.0, aspect = 4.0 / 3.0;
    CameraPose camera;
    Eigen::Vector3d last_force = Eigen::Vector3d::Zero();  ///< N, world, of the last move
    std::chrono::steady_clock::time_point last_move{};     ///< when that push was sent
    std::chrono::steady_clock::time_point start{};         ///< when the drag began
    /// N/s: the fastest the drag built up its force, max over its pushes of |force| over the
    /// time since the start (at least 0.1 s, the page's renewal period).
    double build_rate = 0.0;
    /// A drag of the target gizmo instead of a link: the handle (0..2 move along world x, y, z,
    /// 3..5 turn about them, -1 for a link) and the target pose when it was grabbed.
    int gizmo = -1;
    Eigen::Vector3d gizmo_centre = Eigen::Vector3d::Zero();
    Eigen::Quaterniond gizmo_orientation = Eigen::Quaterniond::Identity();
  };
  std::optional<Drag> drag;
};

/// The refusal of a command without a valid token: the message (naming what to do) for `reason`
/// (no_token, wrong_token or rate_limited).
std::string ViewOnlyMessage(const std::string& reason);

/// The shared logic; thread-safe.
class ViewerCore {
 public:
  ViewerCore(hri::LiveSession& session, FrameSource* frames, const ViewerOptions& options);

  /// The status JSON (GET /api/state; with "type": "state" for the WebSocket).
  std::string StateJson(bool websocket, std::size_t clients, const std::string& client_id = "");
  /// GET /api/status: the session's health (sim time, real-time factor, tick lateness
  /// quantiles, whether the sim thread got SCHED_FIFO, renderer status, newest frame, clients);
  /// small, not cached.
  std::string StatusJson(std::size_t clients);
  /// POST /api/push: 202 with the id, or 400 with the reason.
  Reply PostPush(std::string_view body, const std::string& default_client);
  /// POST /api/target: a pose target (position, orientation or rpy, client_id): 202 with the id
  /// and any clip, 400 for bad input, 409 when another source owns the target or a reflex holds.
  Reply PostTarget(std::string_view body, const std::string& default_client);
  /// POST /api/command: one page command (pause, resume, reset, scenario, camera, push).
  Reply PostCommand(std::string_view body);
  /// One text message from the page; returns the JSON reply ("type": "result" or "error").
  std::string HandleText(std::string_view text, ClientState& client);
  /// Appends the newest snapshot to the plot history (the server calls it at the state rate);
  /// a new run (sim time going back, another scenario) starts the history afresh.
  void SampleHistory();
  /// GET /api/history: the last history_seconds of the current run, one array per field.
  std::string HistoryJson() const;
  /// Ends every push of a connection (socket closed).
  void EndClient(const ClientState& client);
  /// The camera the page set last.
  CameraPose camera() const;

 private:
  // One page command as its handler sees it (viewer_commands.h).
  struct CommandCall;
  Reply Command(std::string_view text, ClientState& client);
  // The handlers of the command table, one per "cmd" (pause and resume share one).
  Reply OnPauseOrResume(const CommandCall& call);
  Reply OnReset(const CommandCall& call);
  Reply OnScenario(const CommandCall& call);
  Reply OnCamera(const CommandCall& call);
  Reply OnPush(const CommandCall& call);
  Reply OnDrag(const CommandCall& call);
  Reply OnPick(const CommandCall& call);
  Reply OnViewport(const CommandCall& call);
  Reply OnTeleop(const CommandCall& call);  // take_control, target, twist
  Reply OnRelease(const CommandCall& call);
  // A drag that grabbed the target gizmo: takes control, then each move sets the target.
  Reply StartGizmoDrag(const CommandCall& call, ClientState::Drag drag, const PickedPoint& picked);
  Reply MoveGizmo(const CommandCall& call, const ClientState::Drag& d, double u, double v);
  // Ends a drag: its force fades to zero (DragReleaseDuration) instead of stopping at once.
  void ReleaseDrag(ClientState& client);
  int LinkIndex(const std::string& link) const;

  hri::LiveSession& session_;
  FrameSource* frames_;
  const ViewerOptions& options_;
  std::vector<std::string> link_names_;
  // The camera and the cached state. Lock order: a leaf (the session is called outside it).
  mutable std::mutex mutex_;
  CameraPose camera_;
  std::uint64_t cached_sequence_ = 0;
  std::size_t cached_clients_ = 0;
  std::uint64_t cached_frame_ = 0;
  std::string cached_state_;

  // The plot history (under history_mutex_).
  struct HistorySample {
    double t = 0.0;
    double position_error = 0.0, orientation_error = 0.0, joint_error_norm = 0.0;
    control::Vector7 gamma = control::Vector7::Zero(), tau_ext = control::Vector7::Zero();
    bool pushing = false;
  };
  mutable std::mutex history_mutex_;  // lock order: a leaf
  std::deque<HistorySample> history_;
  std::string history_scenario_;
  std::uint64_t history_restarts_ = 0;
  std::uint64_t history_sequence_ = 0;
};

}  // namespace hrisim::net::detail
