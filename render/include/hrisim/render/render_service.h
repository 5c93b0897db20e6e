// The renderer as a service of a live session: a thread of its own (the GL context lives there)
// draws the newest scene of its source on a steady frame clock (frames due every 1 / frame_rate s;
// a slot missed while drawing is skipped, never made up with a burst; a scene whose sequence
// number was drawn already is drawn again only for a new camera or size), keeps only the newest
// JPEG, and answers picks from the last drawn picture. Every public function may be called from
// any thread; none of them waits on the source's producer.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "hrisim/render/renderer.h"
#include "hrisim/render/scene.h"
#include "hrisim/view/camera.h"

namespace hrisim::render {

/// The newest scene (nullptr: none yet), asked for on the render thread before each frame.
using SceneSource = std::function<std::shared_ptr<const Scene>()>;

/// What RenderService sets up; fixed for its life.
struct RenderServiceOptions {
  RenderOptions render;       ///< initial picture size, robot, JPEG quality, MSAA, shadows
  double frame_rate = 30.0;   ///< most frames per second, 1..120
  double pick_timeout = 0.2;  ///< s a pick waits for the render thread before giving up
  /// Run first on the render thread, before the GL context exists (e.g. to set its priority,
  /// which the rasteriser threads it starts inherit); may be empty.
  std::function<void()> thread_setup;
};

class RenderService {
 public:
  /// Starts the render thread and creates the renderer on it; status() says "ok" or why the
  /// renderer is unavailable (then no thread runs and the caller goes on without pictures).
  RenderService(SceneSource source, const RenderServiceOptions& options);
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
  void SetCamera(const view::Camera& camera);
  /// The camera of the frames to come.
  view::Camera camera() const;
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
