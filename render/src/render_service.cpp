#include "hrisim/render/render_service.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "projection.h"

namespace hrisim::render {
namespace {

using Clock = std::chrono::steady_clock;

// A picture size packed into one word (width high, height low), for a lock-free request.
std::uint64_t PackSize(int width, int height) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(width)) << 32) |
         static_cast<std::uint32_t>(height);
}
std::pair<int, int> UnpackSize(std::uint64_t packed) {
  return {static_cast<int>(packed >> 32), static_cast<int>(packed & 0xffffffffu)};
}

bool SameView(const view::Camera& a, const view::Camera& b) {
  return a.target == b.target && a.azimuth == b.azimuth && a.elevation == b.elevation &&
         a.distance == b.distance && a.fov_y_deg == b.fov_y_deg;
}

struct PickRequest {
  double u = 0.0, v = 0.0;
  std::promise<std::optional<PickResult>> result;
};

}  // namespace

// Shared by the render thread and the callers; `mutex` guards everything below it.
struct RenderService::State {
  SceneSource source;
  RenderServiceOptions options;
  std::string status;
  std::atomic<std::uint64_t> size;  // PackSize of the frames to come
  mutable std::mutex mutex;
  mutable std::condition_variable wake;
  bool running = true;
  view::Camera camera;
  std::shared_ptr<const Frame> frame;
  mutable std::vector<std::shared_ptr<PickRequest>> picks;
  std::thread thread;

  State(SceneSource s, const RenderServiceOptions& o)
      : source(std::move(s)), options(o), size(PackSize(o.render.width, o.render.height)) {}

  // The render loop: picks as they come, a frame in each slot of the steady frame clock when the
  // scene, the camera or the size is new.
  void Loop(Renderer& renderer) {
    const double rate = std::clamp(options.frame_rate, 1.0, 120.0);
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
    auto next = Clock::now();
    std::uint64_t drawn = 0;
    view::Camera drawn_view;
    bool any = false;
    while (true) {
      std::vector<std::shared_ptr<PickRequest>> pending;
      view::Camera view;
      {
        std::unique_lock<std::mutex> lock(mutex);
        wake.wait_until(lock, next, [this] { return !running || !picks.empty(); });
        if (!running) break;
        pending.swap(picks);
        view = camera;
      }
      for (const auto& p : pending) {
        const PickResult hit = renderer.Pick(static_cast<int>(p->u * renderer.width()),
                                             static_cast<int>(p->v * renderer.height()));
        p->result.set_value(hit);
      }
      if (Clock::now() < next) continue;  // woken for a pick only
      next = detail::NextFrameDue(next, Clock::now(), period);
      const auto [width, height] = UnpackSize(size.load());
      const bool resized = width != renderer.width() || height != renderer.height();
      if (resized) renderer.Resize(width, height);
      const std::shared_ptr<const Scene> scene = source ? source() : nullptr;
      if (!scene) continue;
      if (any && scene->sequence == drawn && !resized && SameView(view, drawn_view)) continue;
      drawn = scene->sequence;
      drawn_view = view;
      any = true;
      renderer.Draw(*scene, view);
      auto encoded = std::make_shared<Frame>(renderer.EncodeJpeg());
      encoded->capture_time =
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
              .count();
      std::lock_guard<std::mutex> lock(mutex);
      frame = std::move(encoded);
    }
  }
};

RenderService::RenderService(SceneSource source, const RenderServiceOptions& options)
    : state_(std::make_unique<State>(std::move(source), options)) {
  std::promise<std::string> started;
  std::future<std::string> status = started.get_future();
  State* state = state_.get();
  state->thread = std::thread([state, promise = std::move(started)]() mutable {
    std::string error;
    // Before the context exists: llvmpipe's rasteriser threads start from this one and inherit
    // what it sets.
    if (state->options.thread_setup) state->options.thread_setup();
    std::unique_ptr<Renderer> renderer = Renderer::Create(state->options.render, &error);
    promise.set_value(renderer ? "ok" : error);
    if (renderer) state->Loop(*renderer);
  });
  state->status = status.get();
  if (state->status != "ok") {
    state->running = false;
    state->thread.join();
  }
}

RenderService::~RenderService() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->running = false;
  }
  state_->wake.notify_all();
  if (state_->thread.joinable()) state_->thread.join();
}

bool RenderService::ok() const { return state_->status == "ok"; }

const std::string& RenderService::status() const { return state_->status; }

std::shared_ptr<const Frame> RenderService::Latest() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->frame;
}

void RenderService::SetCamera(const view::Camera& camera) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->camera = camera;
}

view::Camera RenderService::camera() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->camera;
}

void RenderService::SetSize(int width, int height) {
  const auto [w, h] = ClampRenderSize(width, height);
  state_->size.store(PackSize(w, h));
}

std::pair<int, int> RenderService::size() const { return UnpackSize(state_->size.load()); }

std::optional<PickResult> RenderService::Pick(double u, double v) const {
  if (!ok()) return std::nullopt;
  auto request = std::make_shared<PickRequest>();
  request->u = u;
  request->v = v;
  std::future<std::optional<PickResult>> answer = request->result.get_future();
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->picks.push_back(request);
  }
  state_->wake.notify_all();
  const auto timeout = std::chrono::duration<double>(std::max(0.0, state_->options.pick_timeout));
  if (answer.wait_for(timeout) != std::future_status::ready) {
    return std::nullopt;  // the renderer is busy: no pick rather than a stalled caller
  }
  return answer.get();
}

}  // namespace hrisim::render
