// Offline H.264 videos of the headless renderer: an MP4 file (yuv420p, BT.709 limited range,
// libx264 when FFmpeg has it, the moov atom in front (+faststart) so that browsers play it while
// it loads). VideoWriter encodes RGB pictures; VideoRecorder draws scenes with a Renderer and
// hands them to a VideoWriter. The RGB -> YUV conversion (libswscale) and the encoding
// (libavcodec, libavformat) run on a thread of the writer's own while the caller draws the next
// picture; a bounded queue of pictures between them blocks the caller when the encoder is behind,
// so memory stays bounded. FFmpeg's headers stay out of this one. The first writer sets FFmpeg's
// log level to errors only when it is still the default (libx264 logs its banner otherwise).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "hrisim/control/error.h"
#include "hrisim/render/renderer.h"
#include "hrisim/render/scene.h"

namespace hrisim::control {
class RobotDescription;
}

namespace hrisim::render {

/// A video that cannot be written: names the file (or the option) and the reason.
class VideoError : public hrisim::Error {
 public:
  using hrisim::Error::Error;
};

/// The frame rates a video may have, frames per second.
inline constexpr int kMinVideoFps = 1, kMaxVideoFps = 120;

/// What VideoRecorder::Create sets up.
struct VideoOptions {
  std::string path;    ///< the MP4 file to write
  int fps = 30;        ///< frames per second of the video, kMinVideoFps..kMaxVideoFps
  int width = 1280;    ///< pixels, even, 160..1920 (the picture sizes of view/camera.h)
  int height = 720;    ///< pixels, even, 120..1080
  bool force = false;  ///< overwrite an existing file
  /// The robot whose visuals are drawn (required).
  std::shared_ptr<const control::RobotDescription> robot;
  int samples = 1;      ///< MSAA samples per pixel, 1 = off
  bool fxaa = true;     ///< with 1 sample: the FXAA pass (RenderOptions::fxaa)
  bool shadows = true;  ///< shadow of the light
  /// How the shadow is drawn (RenderOptions::shadow_method).
  RenderOptions::ShadowMethod shadow_method = RenderOptions::ShadowMethod::kPlanar;
};

/// Parses "WxH" (e.g. 1280x720, pixels) within 160x120..1920x1080, even numbers; false otherwise.
bool ParseVideoSize(const std::string& text, int& width, int& height);

/// Checks a video's size (pixels) and frame rate (frames per second); throws VideoError naming the
/// field and the allowed range.
void ValidateVideoFormat(int width, int height, int fps);

/// Name of the H.264 encoder FFmpeg offers ("libx264" preferred), or "" when it has none.
std::string H264EncoderName();

/// Writes RGB pictures as an H.264 video in an MP4 file. One thread calls its functions; the
/// encoding runs on a thread of its own.
class VideoWriter {
 public:
  /// Opens `path` for `width` x `height` pixels at `fps` frames per second and writes the header;
  /// throws VideoError naming the path (or the field) and the reason: a bad size or rate, an
  /// existing file without `force`, no H.264 encoder, a file that cannot be created.
  VideoWriter(const std::string& path, int width, int height, int fps, bool force);
  /// Closes the video as Close does, ignoring errors, unless Close was called.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Queues one picture, width * height * 3 bytes of RGB, rows from the top; waits while the
  /// queue is full. Throws VideoError for a wrong size, after Close, or when encoding failed.
  void AddRgbFrame(const std::vector<unsigned char>& rgb);
  /// Encodes what is queued, flushes the encoder and writes the trailer (the moov atom in front);
  /// throws VideoError naming the path and the reason (e.g. a full disk), after removing the
  /// incomplete file (a regular file; a device stays). Idempotent.
  void Close();
  /// Pictures accepted by AddRgbFrame so far.
  long frames() const;
  /// Bytes written to the file so far (all of them after Close).
  long long bytes() const;
  /// The encoder in use, e.g. "libx264".
  const std::string& encoder() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class Renderer;

/// Draws scenes with a Renderer (the default camera of view/camera.h) into a VideoWriter. The
/// renderer's GL context belongs to one thread: create, use and destroy a recorder on one thread.
class VideoRecorder {
 public:
  /// Validates the options and creates the renderer and the writer; nullptr with `*error` set when
  /// EGL or the H.264 encoder is unavailable. Throws VideoError for bad options (naming the field
  /// and the allowed range), an existing file without `force`, or a file that cannot be created.
  static std::unique_ptr<VideoRecorder> Create(const VideoOptions& options, std::string* error);
  ~VideoRecorder();
  VideoRecorder(const VideoRecorder&) = delete;
  VideoRecorder& operator=(const VideoRecorder&) = delete;

  /// Draws the scene and queues its picture as the next frame (1 / fps s after the last one).
  void AddFrame(const Scene& scene);
  /// Closes the video (VideoWriter::Close); throws VideoError.
  void Close();
  /// Frames added so far.
  long frames() const;
  /// Bytes written to the file so far (all of them after Close).
  long long bytes() const;
  /// The renderer's GL description, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 ...".
  const std::string& gl_description() const;

 private:
  VideoRecorder(std::unique_ptr<Renderer> renderer, std::unique_ptr<VideoWriter> writer);
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<VideoWriter> writer_;
  std::vector<unsigned char> rgb_;
};

}  // namespace hrisim::render
