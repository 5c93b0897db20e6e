// The H.264 encoder behind VideoWriter (internal to render/). FFmpeg's libraries, and the hundred
// and more libraries they bring, live in the module hrisim_h264.so, loaded with dlopen the first
// time a video is made: every other command starts without them.
#pragma once

#include <memory>
#include <string>

namespace hrisim::render::detail {

/// Encodes RGB pictures as H.264 in an MP4 file. Used by one thread at a time.
class H264Encoder {
 public:
  virtual ~H264Encoder() = default;
  /// Creates `path` for `width` x `height` pixels at `fps` frames/s and writes the header; "" or
  /// why it cannot (the file is left for the caller to remove).
  virtual std::string Open(const std::string& path, int width, int height, int fps) = 0;
  /// Encodes one picture of width * height * 3 bytes of RGB, rows from the top; "" or the error.
  virtual std::string EncodeRgb(const unsigned char* rgb) = 0;
  /// With `complete`: flushes the encoder and writes the trailer; then (or at once after a
  /// failure) closes the file; "" or the first error. Idempotent.
  virtual std::string Finish(bool complete) = 0;
  /// Bytes written so far.
  virtual long long bytes() const = 0;
  /// The encoder in use, e.g. "libx264".
  virtual const std::string& name() const = 0;
};

/// The module's functions: an encoder (nullptr when FFmpeg has no H.264 encoder), and the name
/// of the encoder FFmpeg offers ("" when none).
struct H264Module {
  H264Encoder* (*make)() = nullptr;
  const char* (*encoder_name)() = nullptr;
};

/// Loads hrisim_h264.so once per process (beside the executable, else where the build put it);
/// nullptr with `*error` saying why when it cannot.
const H264Module* LoadH264Module(std::string* error);

}  // namespace hrisim::render::detail

/// The module's entry point (C linkage, looked up by name): fills `module`.
extern "C" void hrisim_h264_module(hrisim::render::detail::H264Module* module);
