#include "jpeg_encoder.h"

#include <turbojpeg.h>

namespace hrisim::render::detail {

std::unique_ptr<JpegEncoder> JpegEncoder::Create(std::string* error) {
  tjhandle handle = tjInitCompress();
  if (handle == nullptr) {
    *error = std::string("tjInitCompress failed: ") + tjGetErrorStr();
    return nullptr;
  }
  return std::unique_ptr<JpegEncoder>(new JpegEncoder(handle));
}

JpegEncoder::~JpegEncoder() { tjDestroy(handle_); }

std::vector<unsigned char> JpegEncoder::EncodeBottomUp(const unsigned char* rgba, int width,
                                                       int height, int quality) {
  std::vector<unsigned char> jpeg;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  if (tjCompress2(handle_, rgba, width, width * 4, height, TJPF_RGBX, &buffer, &size, TJSAMP_420,
                  quality, TJFLAG_BOTTOMUP | TJFLAG_FASTDCT) == 0) {
    jpeg.assign(buffer, buffer + size);
  }
  tjFree(buffer);
  return jpeg;
}

}  // namespace hrisim::render::detail
