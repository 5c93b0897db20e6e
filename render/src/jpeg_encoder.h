// JPEG encoding of RGBA pictures with libturbojpeg (4:2:0 subsampling, fast DCT).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace hrisim::render::detail {

class JpegEncoder {
 public:
  /// A compressor; nullptr with `*error` when libturbojpeg cannot make one.
  static std::unique_ptr<JpegEncoder> Create(std::string* error);
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  /// JPEG of `width` x `height` RGBA pixels (alpha ignored) stored bottom row first (as OpenGL
  /// reads them), at `quality` 1..100; empty when encoding fails.
  std::vector<unsigned char> EncodeBottomUp(const unsigned char* rgba, int width, int height,
                                            int quality);

 private:
  explicit JpegEncoder(void* handle) : handle_(handle) {}
  void* handle_;  // tjhandle
};

}  // namespace hrisim::render::detail
