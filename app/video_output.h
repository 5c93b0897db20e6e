// `--video FILE.mp4 [--fps N] [--size WxH]` of `hrisim run` and `hrisim replay`: frames drawn by
// the headless renderer at fixed sim times (frame k at k / fps s) and encoded as H.264.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

namespace hrisim::hri {
struct RobotSpec;
struct Scenario;
class Session;
}  // namespace hrisim::hri

namespace hrisim::render {
class VideoRecorder;
}

namespace hrisim::scene_adapter {
class SceneBuilder;
}

namespace hrisim::app {

/// The video options of a command.
struct VideoArguments {
  std::string path;  ///< "" for no video
  int fps = 30;
  std::string size = "1280x720";
  std::string quality =
      "full";  ///< full: FXAA, planar shadows; fast: neither; msaa: 4 samples, map
};

/// Adds --video, --fps, --size and --video-quality to `cmd`.
void AddVideoOptions(CLI::App* cmd, VideoArguments& arguments);

/// A video being made; frames are drawn on the thread that calls Offer.
class VideoOutput {
 public:
  /// Opens the video (nullptr for no --video); prints what is wrong after `command` and sets
  /// `*exit_code` (2 for a bad argument or an existing file without `force`, 1 when EGL or the
  /// encoder is missing) when it cannot. `duration` (s) fixes the frame count: duration x fps.
  /// The robot drawn is the scenario's description as parsed (its URDF is read only when the
  /// spec carries none).
  static std::unique_ptr<VideoOutput> Open(const VideoArguments& arguments, bool force,
                                           const hri::RobotSpec& robot, double duration,
                                           const std::string& command, int* exit_code);
  ~VideoOutput();
  /// Draws the frames due at the session's last tick (sim time + `time_offset`, s).
  void Offer(const hri::Session& session, double time_offset = 0.0);
  /// Finishes the file; false with the reason printed when it cannot be written.
  bool Close();
  long frames() const;
  /// One line: frames, rate, size, file, and the drawing and encoding speed.
  std::string Summary() const;
  /// Wall seconds spent drawing and encoding (Offer and Close).
  double seconds() const { return seconds_; }
  const std::string& path() const { return path_; }

 private:
  VideoOutput() = default;
  std::unique_ptr<render::VideoRecorder> recorder_;
  std::unique_ptr<scene_adapter::SceneBuilder> scenes_;  // snapshots to scenes, the tool's path
  const hri::Session* session_ = nullptr;                // the session scene_ is of
  std::shared_ptr<const hri::Scenario> scene_;
  std::string path_, command_, size_, quality_;
  int fps_ = 30;
  long total_ = 0;  // frames the video gets
  long next_ = 0;   // the next frame's index
  double seconds_ = 0.0;
};

}  // namespace hrisim::app
