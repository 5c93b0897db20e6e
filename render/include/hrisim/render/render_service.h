// The renderer as a service of a live session: a thread of its own (the GL context lives there)
// draws the newest snapshot on a steady frame clock (frames due every 1 / frame_rate s; a slot
// missed while drawing is skipped, never made up with a burst), keeps only the newest JPEG, and
// answers picks from the last drawn picture. Every public function may be called from any thread;
// none of them waits on the sim thread.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/render/camera.h"
#include "hrisim/render/renderer.h"

namespace hrisim::render {

/// What RenderService sets up; fixed for its life.
struct RenderServiceOptions {
  RenderOptions render;       ///< initial picture size, URDF, JPEG quality, MSAA, shadows
  double frame_rate = 30.0;   ///< most frames per second, 1..120
  double pick_timeout = 0.2;  ///< s a pick waits for the render thread before giving up
};

class RenderService {
 public:
  /// Starts the render thread and creates the renderer on it; status() says "ok" or why the
  /// renderer is unavailable (then no thread runs and the session goes on without pictures).
  RenderService(hri::LiveSession& session, const RenderServiceOptions& options);
  /// Stops and joins the render thread.
  ~RenderService();
  RenderService(const RenderService&) = delete;
  RenderService& operator=(const RenderService&) = delete;

  /// True when the renderer runs.
  bool ok() const;
  /// "ok", or why the renderer is unavailable.
  const std::string& status() const;
  /// The newest frame, nullptr before the first.
  std::shared_ptr<const Frame> Latest() const;
  /// The camera of the frames to come.
  void SetCamera(const Camera& camera);
  /// The camera of the frames to come.
  Camera camera() const;
  /// The picture size of the frames to come, pixels (clamped by ClampRenderSize); the render
  /// thread resizes before its next frame. Never blocks.
  void SetSize(int width, int height);
  /// The picture size of the frames to come, pixels (width, height).
  std::pair<int, int> size() const;
  /// What lies under image coordinates u, v in [0, 1] (origin top-left, u right) of the last
  /// drawn picture; nullopt when the renderer is off or busy for longer than pick_timeout.
  std::optional<PickResult> Pick(double u, double v) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace hrisim::render
