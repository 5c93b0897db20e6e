// The services of `hrisim demo` beside the live session, wired together: the render service (a
// FrameSource for the viewer) and the viewer server.
#include <algorithm>
#include <filesystem>
#include <mutex>
#include <optional>

#include "demo_command.h"
#include "hrisim/control/robot_description.h"
#include "hrisim/hri/realtime/realtime.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/viewer_server.h"
#include "hrisim/render/render_service.h"
#include "hrisim/scene_adapter/render_scene.h"

namespace hrisim::app {
namespace {

// The render service as the viewer's frame source: it draws the session's snapshots as scenes
// (scene_adapter), its JPEGs become net::EncodedFrame and its picks get link names.
class RenderFrames final : public DemoService, public net::FrameSource {
 public:
  RenderFrames(hri::LiveSession& session, const render::RenderServiceOptions& options)
      : session_(session), service_(scene_adapter::LiveSceneSource(session), options) {
    session_.SetRendererStatus(service_.status());
  }

  bool ok() const { return service_.ok(); }
  std::string Describe() const override {
    return ok() ? "renderer: EGL headless, JPEG at up to 30 fps, at the page's size"
                : "renderer: off (" + service_.status() + "); the session runs without pictures";
  }

  std::shared_ptr<const net::EncodedFrame> Latest() const override {
    const std::shared_ptr<const render::Frame> frame = service_.Latest();
    std::lock_guard<std::mutex> lock(mutex_);
    if (frame && frame != source_) {  // a new picture: wrap it once for every reader
      auto encoded = std::make_shared<net::EncodedFrame>();
      encoded->jpeg = frame->jpeg;
      encoded->sim_time = frame->sim_time;
      encoded->capture_time = frame->capture_time;
      encoded->sequence = ++frames_;
      source_ = frame;
      latest_ = std::move(encoded);
    }
    return latest_;
  }
  void SetCamera(const net::CameraPose& camera) override { service_.SetCamera(camera); }
  void SetViewport(int width, int height) override { service_.SetSize(width, height); }
  std::optional<net::PickedPoint> Pick(double u, double v) const override {
    const std::optional<render::PickResult> hit = service_.Pick(u, v);
    if (!hit || !hit->hit) return std::nullopt;
    net::PickedPoint point;
    if (hit->gizmo >= 0) {  // a handle of the target gizmo
      static const char* kHandles[] = {"move_x", "move_y", "move_z", "turn_x", "turn_y", "turn_z"};
      point.link = std::string(net::kGizmoPrefix) + kHandles[hit->gizmo];
      point.point_world = hit->point_world;
      point.point_link = hit->point_world;
      return point;
    }
    if (hit->link_index < 0) return std::nullopt;
    point.link = session_.model()->joints()[hit->link_index].link_name;
    point.point_link = hit->point_link;
    point.point_world = hit->point_world;
    return point;
  }
  double VerticalFov() const override { return service_.camera().FovY(); }

 private:
  hri::LiveSession& session_;
  render::RenderService service_;
  mutable std::mutex mutex_;  // lock order: a leaf (the render service is asked before it)
  mutable std::shared_ptr<const render::Frame> source_;
  mutable std::shared_ptr<const net::EncodedFrame> latest_;
  mutable std::uint64_t frames_ = 0;
};

class ViewerService final : public DemoService {
 public:
  ViewerService(hri::LiveSession& session, net::FrameSource* frames, const DemoOptions& demo)
      : bind_(demo.bind), token_(demo.token) {
    net::ViewerOptions options;
    options.bind = demo.bind;
    options.port = demo.port;
    options.token = demo.token;
    options.web_root = HRISIM_WEB_ROOT;
    const std::filesystem::path folder = hri::ResolveAssetPath("scenarios");
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
      if (entry.path().extension() == ".yaml") {
        options.scenario_names.push_back(entry.path().stem().string());
      }
    }
    std::sort(options.scenario_names.begin(), options.scenario_names.end());
    options.load_scenario =
        [folder, law = demo.controller](const std::string& name) -> std::optional<hri::Scenario> {
      const std::filesystem::path path = folder / (name + ".yaml");
      if (name.find('/') != std::string::npos || !std::filesystem::exists(path)) {
        return std::nullopt;
      }
      hri::Scenario scenario = hri::LoadScenarioFile(path.string());
      if (!law.empty()) scenario.controller.type = law;  // hrisim demo --controller
      return scenario;
    };
    server_ = std::make_unique<net::ViewerServer>(session, frames, options);
    server_->Start();
  }
  ~ViewerService() override { server_->Stop(); }
  std::string Describe() const override {
    std::string host = bind_ == "0.0.0.0" ? "127.0.0.1" : bind_ == "::" ? "::1" : bind_;
    if (host.find(':') != std::string::npos) host = "[" + host + "]";  // an IPv6 address
    const std::string url = "http://" + host + ":" + std::to_string(server_->port()) + "/";
    if (token_.empty()) return "viewer: " + url + " (no token: whoever reaches it may drive)";
    return "viewer: " + url + "?token=" + token_ + " (without the token: view only)";
  }

 private:
  std::string bind_, token_;
  std::unique_ptr<net::ViewerServer> server_;
};

}  // namespace

std::vector<std::unique_ptr<DemoService>> StartDemoServices(hri::LiveSession& session,
                                                            const DemoOptions& options) {
  std::vector<std::unique_ptr<DemoService>> services;
  RenderFrames* frames = nullptr;
  if (!options.no_render) {
    render::RenderServiceOptions render;
    render.thread_setup = [] { hri::TryThreadNice(hri::kRenderThreadNice); };
    try {
      const std::shared_ptr<const hri::Scenario> scenario = session.scenario();
      render.render.robot =
          scenario && scenario->robot.description
              ? scenario->robot.description
              : std::make_shared<const control::RobotDescription>(
                    control::RobotDescription::FromUrdfFile(session.model_urdf()));
    } catch (const control::ModelError&) {
      render.render.robot = nullptr;  // the renderer then says it has no robot to draw
    }
    ParsePictureSize(options.size, render.render.width, render.render.height);
    render.render.samples = std::max(1, options.msaa);
    render.render.fxaa = options.msaa == 1;
    if (options.msaa > 1) render.render.shadow_method = render::RenderOptions::ShadowMethod::kMap;
    render.render.jpeg_quality = options.jpeg_quality;
    auto renderer = std::make_unique<RenderFrames>(session, render);
    if (renderer->ok()) frames = renderer.get();
    services.push_back(std::move(renderer));
  }
  services.push_back(std::make_unique<ViewerService>(session, frames, options));
  return services;
}

}  // namespace hrisim::app
