#include "video_output.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "hrisim/control/robot_description.h"
#include "hrisim/hri/simulation/session.h"
#include "hrisim/hri/simulation/snapshot.h"
#include "hrisim/render/video.h"
#include "hrisim/scene_adapter/render_scene.h"

namespace hrisim::app {

void AddVideoOptions(CLI::App* cmd, VideoArguments& arguments) {
  cmd->add_option("--video", arguments.path,
                  "also write an H.264 video of the run, drawn by the headless renderer")
      ->type_name("FILE.mp4");
  cmd->add_option("--fps", arguments.fps,
                  "video frames per second of sim time, 1 to 120 (default 30)")
      ->type_name("N");
  cmd->add_option("--size", arguments.size,
                  "video size, even numbers within 160x120 to 1920x1080 (default 1280x720)")
      ->type_name("WxH");
  cmd->add_option("--video-quality", arguments.quality,
                  "full (default: the page's picture, edges smoothed by a post-process pass and "
                  "planar shadows on the table), fast (1 sample a pixel, jagged edges, no shadow) "
                  "or msaa (4 samples a pixel and the shadow map: for a GPU, since on a CPU it "
                  "costs about 3 times full)")
      ->type_name("full|fast|msaa");
}

std::unique_ptr<VideoOutput> VideoOutput::Open(const VideoArguments& arguments, bool force,
                                               const hri::RobotSpec& robot, double duration,
                                               const std::string& command, int* exit_code) {
  if (arguments.path.empty()) return nullptr;
  *exit_code = 2;
  render::VideoOptions options;
  options.path = arguments.path;
  options.fps = arguments.fps;
  options.force = force;
  if (arguments.quality != "fast" && arguments.quality != "full" && arguments.quality != "msaa") {
    std::cerr << command << ": --video-quality: '" << arguments.quality
              << "' is not full, fast or msaa\n";
    return nullptr;
  }
  const bool msaa = arguments.quality == "msaa";
  options.samples = msaa ? 4 : 1;
  options.fxaa = arguments.quality == "full";
  options.shadows = arguments.quality != "fast";
  options.shadow_method = msaa ? render::RenderOptions::ShadowMethod::kMap
                               : render::RenderOptions::ShadowMethod::kPlanar;
  if (!render::ParseVideoSize(arguments.size, options.width, options.height)) {
    std::cerr << command << ": --size: '" << arguments.size
              << "' is not WIDTHxHEIGHT, even numbers within 160x120 to 1920x1080\n";
    return nullptr;
  }
  if (arguments.fps < render::kMinVideoFps || arguments.fps > render::kMaxVideoFps) {
    std::cerr << command << ": --fps: " << arguments.fps << " is not in " << render::kMinVideoFps
              << ".." << render::kMaxVideoFps << "\n";
    return nullptr;
  }
  try {
    options.robot = robot.description ? robot.description
                                      : std::make_shared<const control::RobotDescription>(
                                            control::RobotDescription::FromUrdfFile(robot.urdf));
  } catch (const control::ModelError& e) {
    std::cerr << command << ": --video: " << e.what() << "\n";
    return nullptr;
  }
  // Offline, the renderer has the machine to itself: two rasteriser threads (unless the
  // environment chose), while the encoder runs on a thread of its own.
  setenv("LP_NUM_THREADS", "2", /*overwrite=*/0);
  std::unique_ptr<VideoOutput> out(new VideoOutput());
  std::string error;
  try {
    out->recorder_ = render::VideoRecorder::Create(options, &error);
  } catch (const render::VideoError& e) {
    std::cerr << command << ": --video: " << e.what() << "\n";
    return nullptr;
  }
  if (!out->recorder_) {
    std::cerr << command << ": --video: no video can be made here: " << error << "\n";
    *exit_code = 1;
    return nullptr;
  }
  out->scenes_ = std::make_unique<scene_adapter::SceneBuilder>();
  out->path_ = arguments.path;
  out->command_ = command;
  out->fps_ = arguments.fps;
  out->size_ = arguments.size;
  out->quality_ = arguments.quality;
  out->total_ = std::lround(duration * arguments.fps);
  *exit_code = 0;
  return out;
}

VideoOutput::~VideoOutput() = default;

void VideoOutput::Offer(const hri::Session& session, double time_offset) {
  if (next_ >= total_) return;
  const double t = (session.ticks() == 0 ? 0.0 : session.last().t) + time_offset;
  // The frame due at k / fps is drawn from the first tick at or after it (within one period).
  const double half_tick = 0.5e-9;
  if (t + half_tick < static_cast<double>(next_) / fps_) return;
  const auto start = std::chrono::steady_clock::now();
  if (session_ != &session) {  // one scene a session: the renderer keeps its meshes
    session_ = &session;
    scene_ = std::make_shared<const hri::Scenario>(session.scenario());
  }
  const std::shared_ptr<hri::Snapshot> snapshot = hri::MakeSnapshot(session, scene_);
  while (next_ < total_ && t + half_tick >= static_cast<double>(next_) / fps_) {
    snapshot->sequence = static_cast<std::uint64_t>(next_ + 1);
    recorder_->AddFrame(scenes_->Build(*snapshot));
    ++next_;
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool VideoOutput::Close() {
  const auto start = std::chrono::steady_clock::now();
  try {
    recorder_->Close();
  } catch (const render::VideoError& e) {
    std::cerr << command_ << ": --video: " << e.what() << "\n";
    return false;
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

std::string VideoOutput::Summary() const {
  char line[512];
  std::snprintf(line, sizeof line,
                "video: %ld frames at %d fps (%s, %s) in %s, drawn and encoded in %.2f s (%.1f "
                "frames/s)",
                frames(), fps_, size_.c_str(), quality_.c_str(), path_.c_str(), seconds_,
                static_cast<double>(frames()) / std::max(seconds_, 1e-9));
  return line;
}

long VideoOutput::frames() const { return recorder_ ? recorder_->frames() : 0; }

}  // namespace hrisim::app
