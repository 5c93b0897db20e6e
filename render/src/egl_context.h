// A headless OpenGL 3.3 core context through EGL (the surfaceless Mesa platform, else the device
// platform), with the GL entry points loaded through it. Belongs to the thread that uses it.
#pragma once

#include <memory>
#include <string>

#include "gl_loader.h"

namespace hrisim::render::detail {

class EglContext {
 public:
  /// Loads EGL, opens a display and a context and makes it current on this thread; nullptr with
  /// `*error` saying what is missing (library, driver, platform, GL version).
  static std::unique_ptr<EglContext> Create(std::string* error);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// Makes the context current on the calling thread when it is not.
  void MakeCurrent() const;
  /// The GL entry points of this context.
  const GlApi& gl() const { return gl_; }
  /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 ...".
  const std::string& description() const { return description_; }

 private:
  EglContext() = default;
  bool Open(std::string* error);

  const EglApi* egl_ = nullptr;
  GlApi gl_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string description_;
};

}  // namespace hrisim::render::detail
