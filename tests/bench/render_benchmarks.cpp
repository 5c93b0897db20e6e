// Benchmarks of the headless renderer (EGL + llvmpipe here).
// Run: build/bin/hrisim_benchmarks --benchmark_filter=Render
// BM_RenderAndEncode/w:W/h:H/samples:S/shadows:D: W x H pixels, S MSAA samples, D = 1 with shadows;
// its CPU column is the whole process (this thread and llvmpipe's rasteriser).
#include <benchmark/benchmark.h>

#if __has_include("hrisim/render/renderer.h")
#include <memory>
#include <string>

#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/render/renderer.h"

namespace {

// The case-1 scene at the scenario's initial pose with one push; q1 sweeps so the trace grows.
struct RenderFixture {
  std::unique_ptr<hrisim::render::Renderer> renderer;
  std::string error;
  hrisim::control::RobotModel model =
      hrisim::control::RobotModel::FromUrdfFile(std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf");
  hrisim::control::ModelData data;
  hrisim::hri::Snapshot snapshot;
  hrisim::control::Vector7 q;
  int step = 0;

  explicit RenderFixture(const hrisim::render::RenderOptions& options = {}) {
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
  RenderFixture f(options);
  if (!f.renderer) {
    state.SkipWithError(("no renderer: " + f.error).c_str());
    return;
  }
  std::size_t bytes = 0;
  for (auto _ : state) {
    f.Next();
    f.renderer->Draw(f.snapshot, hrisim::render::Camera{});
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
    ->ArgNames({"w", "h", "samples", "shadows"})
    ->Args({640, 480, 4, 1})
    ->Args({640, 480, 1, 0})
    ->Args({1280, 720, 4, 1})
    ->Args({1280, 720, 1, 1})
    ->Args({1280, 720, 4, 0})
    ->Args({916, 407, 4, 1})
    ->Args({916, 407, 1, 1})
    ->Args({1280, 720, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()  // CPU: this thread and llvmpipe's rasteriser together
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
    f.renderer->Draw(f.snapshot, hrisim::render::Camera{});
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
  f.renderer->Draw(f.snapshot, hrisim::render::Camera{});
  const Eigen::Vector2d p =
      f.renderer->Project(f.data.link_pose_world[3].translation(), hrisim::render::Camera{});
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        f.renderer->Pick(static_cast<int>(p.x()), static_cast<int>(p.y())).link_index);
  }
}
BENCHMARK(BM_RenderPick)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
#endif
