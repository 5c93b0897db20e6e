// Which renderer failures may skip a test: only a machine without a usable EGL display (no
// libEGL, no EGL platform, no display that opens). A shader, framebuffer or mesh error is a bug and
// fails the test.
#pragma once

#include <string>

namespace hrisim::testing {

/// True when `error` (from Renderer::Create, VideoRecorder::Create or the demo's renderer status)
/// says this machine has no usable EGL display.
inline bool NoEglDisplay(const std::string& error) {
  for (const char* start :
       {"cannot load libEGL", "EGL offers no platforms", "no usable EGL display"}) {
    if (error.find(start) != std::string::npos) return true;
  }
  return false;
}

}  // namespace hrisim::testing
