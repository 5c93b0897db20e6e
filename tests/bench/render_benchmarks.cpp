// Benchmarks of the headless renderer (EGL + llvmpipe here).
// Run: build/bin/hrisim_benchmarks --benchmark_filter=Render
// BM_RenderAndEncode/w:W/h:H/samples:S/shadows:D/fxaa:F/cache:C: W x H pixels, S MSAA samples,
// D = 0 no shadow, 1 the shadow map, 2 planar shadows; F = 1 the FXAA pass (with 1 sample); C = 1
// the static part cached per camera pose; its CPU column is the whole process (this thread and
// llvmpipe's rasteriser). The cases of one size run side by side: compare them within one run.
// BM_VideoFrame/samples:S/shadows:D/fxaa:F: 1280 x 720 frames drawn and H.264-encoded
// (VideoRecorder: the encoder thread works while the next frame is drawn); fps counts until the
// file is closed. BM_VideoEncode: the encoder thread alone (VideoWriter fed with pictures drawn
// beforehand).
#include <benchmark/benchmark.h>

#if __has_include("hrisim/render/renderer.h")
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "hrisim/control/robot_description.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/render/renderer.h"
#include "hrisim/render/video.h"
#include "hrisim/scene_adapter/render_scene.h"

namespace {

// The shipped arm's description.
std::shared_ptr<const hrisim::control::RobotDescription> Lwr4() {
  static const auto robot = std::make_shared<const hrisim::control::RobotDescription>(
      hrisim::control::RobotDescription::FromUrdfFile(std::string(HRISIM_ASSETS_DIR) +
                                                      "/lwr4/lwr4.urdf"));
  return robot;
}

// The case-1 scene at the scenario's initial pose with one push; q1 sweeps so the path grows.
// Snapshots become scenes as in `hrisim demo` (scene_adapter).
struct RenderFixture {
  std::unique_ptr<hrisim::render::Renderer> renderer;
  std::string error;
  hrisim::control::RobotModel model = hrisim::control::RobotModel::FromDescription(*Lwr4());
  hrisim::control::ModelData data;
  hrisim::hri::Snapshot snapshot;
  hrisim::scene_adapter::SceneBuilder scenes;
  hrisim::render::Scene scene;
  hrisim::control::Vector7 q;
  int step = 0;

  explicit RenderFixture(hrisim::render::RenderOptions options = {}) {
    options.robot = Lwr4();
    renderer = hrisim::render::Renderer::Create(options, &error);
    q << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0;
    auto scenario = std::make_shared<hrisim::hri::Scenario>();
    hrisim::physics::ObstacleDesc box;
    box.shape = hrisim::physics::ObstacleShape::kBox;
    box.size = Eigen::Vector3d(0.08, 0.08, 0.16);
    box.position = Eigen::Vector3d(0.5, 0.0, 0.08);
    hrisim::physics::ObstacleDesc cylinder;
    cylinder.shape = hrisim::physics::ObstacleShape::kCylinder;
    cylinder.radius = 0.04;
    cylinder.length = 0.2;
    cylinder.position = Eigen::Vector3d(0.5, 0.25, 0.1);
    scenario->scene.obstacles = {box, cylinder};
    snapshot.scene = scenario;
  }
  void Next() {
    hrisim::control::Vector7 qk = q;
    qk[0] = 0.3 * std::sin(0.01 * step);
    hrisim::control::ForwardKinematics(model, data, qk);
    snapshot.sim_time = 0.033 * step;
    snapshot.sequence = static_cast<std::uint64_t>(step);
    snapshot.link_poses = data.link_pose_world;
    snapshot.tool_pose = data.tip_pose_world;
    snapshot.desired_position = data.tip_pose_world.translation() + Eigen::Vector3d(0, 0.03, 0);
    snapshot.desired_orientation = Eigen::Quaterniond(data.tip_pose_world.linear());
    hrisim::hri::PushView push;
    push.point_world = data.link_pose_world[3].translation() + Eigen::Vector3d(0, 0, 0.06);
    push.force_world = Eigen::Vector3d(0, 0, -20);
    snapshot.pushes = {push};
    scene = scenes.Build(snapshot);
    ++step;
  }
};

// Draw + JPEG (q80, 4:2:0) of a frame, the demo's per-frame cost (target <= 25 ms for 30 fps with
// room to spare): size, MSAA samples and shadows from the arguments; grid, frames, ghost, trace
// and a push arrow drawn.
void BM_RenderAndEncode(benchmark::State& state) {
  hrisim::render::RenderOptions options;
  options.width = static_cast<int>(state.range(0));
  options.height = static_cast<int>(state.range(1));
  options.samples = static_cast<int>(state.range(2));
  options.shadows = state.range(3) != 0;
  options.shadow_method = state.range(3) == 1
                              ? hrisim::render::RenderOptions::ShadowMethod::kMap
                              : hrisim::render::RenderOptions::ShadowMethod::kPlanar;
  options.fxaa = state.range(4) != 0;
  options.cache_static = state.range(5) != 0;
  RenderFixture f(options);
  if (!f.renderer) {
    state.SkipWithError(("no renderer: " + f.error).c_str());
    return;
  }
  std::size_t bytes = 0;
  for (auto _ : state) {
    f.Next();
    f.renderer->Draw(f.scene, hrisim::view::Camera{});
    const hrisim::render::Frame frame = f.renderer->EncodeJpeg();
    bytes = frame.jpeg.size();
    benchmark::DoNotOptimize(frame.jpeg.data());
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["jpeg_bytes"] = static_cast<double>(bytes);
  state.counters["triangles"] = f.renderer->last_triangle_count();
  state.counters["samples"] = f.renderer->samples();
}
BENCHMARK(BM_RenderAndEncode)
    ->ArgNames({"w", "h", "samples", "shadows", "fxaa", "cache"})
    // 1280 x 720: the plain frame, 4 samples + shadow map (--msaa 4), each method alone, the
    // cheap combination (FXAA, planar shadows, the static part cached: the default).
    ->Args({1280, 720, 1, 0, 0, 0})
    ->Args({1280, 720, 4, 1, 0, 0})
    ->Args({1280, 720, 4, 0, 0, 0})
    ->Args({1280, 720, 1, 1, 0, 0})
    ->Args({1280, 720, 1, 2, 0, 0})
    ->Args({1280, 720, 1, 0, 1, 0})
    ->Args({1280, 720, 1, 0, 0, 1})
    ->Args({1280, 720, 1, 1, 1, 0})
    ->Args({1280, 720, 1, 2, 1, 0})
    ->Args({1280, 720, 1, 2, 1, 1})
    // 1920 x 1080 and 640 x 480: plain, 4 samples + shadow map, default.
    ->Args({1920, 1080, 1, 0, 0, 0})
    ->Args({1920, 1080, 4, 1, 0, 0})
    ->Args({1920, 1080, 1, 2, 1, 1})
    ->Args({640, 480, 1, 0, 0, 0})
    ->Args({640, 480, 4, 1, 0, 0})
    ->Args({640, 480, 1, 2, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()  // CPU: this thread and llvmpipe's rasteriser together
    ->UseRealTime();

// The default picture (FXAA, planar shadows, the static cache) at 1280 x 720 while the camera
// orbits (0.01 rad a frame): the static part is drawn and smoothed again every frame; against
// BM_RenderAndEncode's cases, whose camera rests.
void BM_RenderAndEncodeOrbiting(benchmark::State& state) {
  hrisim::render::RenderOptions options;
  options.width = 1280;
  options.height = 720;
  RenderFixture f(options);
  if (!f.renderer) {
    state.SkipWithError(("no renderer: " + f.error).c_str());
    return;
  }
  hrisim::view::Camera camera;
  for (auto _ : state) {
    f.Next();
    camera.azimuth += 0.01;
    f.renderer->Draw(f.scene, camera);
    const hrisim::render::Frame frame = f.renderer->EncodeJpeg();
    benchmark::DoNotOptimize(frame.jpeg.data());
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderAndEncodeOrbiting)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Draw + RGB readback only (no JPEG).
void BM_RenderReadback(benchmark::State& state) {
  RenderFixture f;
  if (!f.renderer) {
    state.SkipWithError(("no renderer: " + f.error).c_str());
    return;
  }
  std::vector<unsigned char> rgb;
  for (auto _ : state) {
    f.Next();
    f.renderer->Draw(f.scene, hrisim::view::Camera{});
    f.renderer->ReadRgb(rgb);
    benchmark::DoNotOptimize(rgb.data());
  }
}
BENCHMARK(BM_RenderReadback)->Unit(benchmark::kMillisecond)->UseRealTime();

// One pick (ID + depth readback of a pixel) after a draw.
void BM_RenderPick(benchmark::State& state) {
  RenderFixture f;
  if (!f.renderer) {
    state.SkipWithError(("no renderer: " + f.error).c_str());
    return;
  }
  f.Next();
  f.renderer->Draw(f.scene, hrisim::view::Camera{});
  const Eigen::Vector2d p =
      f.renderer->Project(f.data.link_pose_world[3].translation(), hrisim::view::Camera{});
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        f.renderer->Pick(static_cast<int>(p.x()), static_cast<int>(p.y())).link_index);
  }
}
BENCHMARK(BM_RenderPick)->Unit(benchmark::kMicrosecond)->UseRealTime();

// A scratch MP4 in the temporary folder, removed afterwards.
struct ScratchVideo {
  std::string path = (std::filesystem::temp_directory_path() / "hrisim_bench_video.mp4").string();
  ~ScratchVideo() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

// Draw + readback + H.264 (libx264 veryfast, CRF 23) of 1280 x 720 frames of the case-1 scene,
// pipelined: the encoder thread encodes frame n while frame n + 1 is drawn. fps: frames over the
// wall time from the first frame to the closed file (the queued frames' encoding included).
void BM_VideoFrame(benchmark::State& state) {
  ScratchVideo scratch;
  hrisim::render::VideoOptions options;
  options.path = scratch.path;
  options.force = true;
  options.width = 1280;
  options.height = 720;
  options.samples = static_cast<int>(state.range(0));
  options.shadows = state.range(1) != 0;
  options.shadow_method = state.range(1) == 1
                              ? hrisim::render::RenderOptions::ShadowMethod::kMap
                              : hrisim::render::RenderOptions::ShadowMethod::kPlanar;
  options.fxaa = state.range(2) != 0;
  options.robot = Lwr4();
  std::string error;
  std::unique_ptr<hrisim::render::VideoRecorder> recorder;
  try {
    recorder = hrisim::render::VideoRecorder::Create(options, &error);
  } catch (const hrisim::render::VideoError& e) {
    error = e.what();
  }
  if (!recorder) {
    state.SkipWithError(("no video: " + error).c_str());
    return;
  }
  RenderFixture f;  // the scene and its motion only (its own renderer is not used)
  f.renderer.reset();
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    f.Next();
    recorder->AddFrame(f.scene);
  }
  recorder->Close();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state.counters["fps"] = static_cast<double>(recorder->frames()) / wall;
  state.counters["bytes_per_frame"] =
      static_cast<double>(recorder->bytes()) / static_cast<double>(recorder->frames());
}
BENCHMARK(BM_VideoFrame)
    ->ArgNames({"samples", "shadows", "fxaa"})
    ->Args({4, 1, 0})  // --video-quality msaa
    ->Args({1, 2, 1})  // full (the default)
    ->Args({1, 0, 0})  // fast
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()  // CPU: drawing, llvmpipe and the encoder thread together
    ->UseRealTime();

// The encoder alone: 30 pictures drawn beforehand (1280 x 720, MSAA 4, shadows), cycled.
void BM_VideoEncode(benchmark::State& state) {
  hrisim::render::RenderOptions render_options;
  render_options.width = 1280;
  render_options.height = 720;
  RenderFixture f(render_options);
  if (!f.renderer) {
    state.SkipWithError(("no renderer: " + f.error).c_str());
    return;
  }
  std::vector<std::vector<unsigned char>> pictures(30);
  for (auto& rgb : pictures) {
    f.Next();
    f.renderer->Draw(f.scene, hrisim::view::Camera{});
    f.renderer->ReadRgb(rgb);
  }
  ScratchVideo scratch;
  hrisim::render::VideoWriter writer(scratch.path, 1280, 720, 30, /*force=*/true);
  std::size_t k = 0;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) writer.AddRgbFrame(pictures[k++ % pictures.size()]);
  writer.Close();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state.counters["fps"] = static_cast<double>(writer.frames()) / wall;
}
BENCHMARK(BM_VideoEncode)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
#endif
