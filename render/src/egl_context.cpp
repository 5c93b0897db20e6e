#include "egl_context.h"

#include <cstdlib>
#include <cstring>

namespace hrisim::render::detail {
namespace {

// True when the space-separated extension list contains `token`.
bool HasToken(const char* list, const char* token) {
  if (list == nullptr) return false;
  const size_t n = std::strlen(token);
  for (const char* p = list; (p = std::strstr(p, token)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

}  // namespace

std::unique_ptr<EglContext> EglContext::Create(std::string* error) {
  std::unique_ptr<EglContext> context(new EglContext());
  if (!context->Open(error)) return nullptr;
  return context;
}

EglContext::~EglContext() {
  if (context_ != EGL_NO_CONTEXT) {
    egl_->MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    egl_->DestroyContext(display_, context_);
    // No eglTerminate: the display is shared by every context of the process.
  }
}

void EglContext::MakeCurrent() const {
  if (egl_->GetCurrentContext() != context_) {
    egl_->MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_);
  }
}

bool EglContext::Open(std::string* error) {
  egl_ = LoadEgl(error);
  if (egl_ == nullptr) return false;
  // llvmpipe reads this when the screen is created: one thread is faster for small scenes on
  // 2 cores and competes less with the physics thread.
  setenv("LP_NUM_THREADS", "1", /*overwrite=*/0);

  const char* client = egl_->QueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (egl_->GetPlatformDisplayEXT == nullptr || !HasToken(client, "EGL_EXT_platform_base")) {
    *error = "EGL offers no platforms (client extensions: \"" +
             std::string(client != nullptr ? client : "") +
             "\"): no EGL vendor library? install libegl-mesa0";
    return false;
  }
  std::string reasons;
  bool driver_hint = false;
  auto try_display = [&](EGLenum platform, void* native, const char* label) {
    EGLDisplay d = egl_->GetPlatformDisplayEXT(platform, native, nullptr);
    if (d == EGL_NO_DISPLAY) {
      reasons += std::string(label) + ": no display (" + EglErrorName(egl_->GetError()) + "); ";
      return false;
    }
    EGLint major = 0, minor = 0;
    if (egl_->Initialize(d, &major, &minor) != EGL_TRUE) {
      const EGLint code = egl_->GetError();
      reasons += std::string(label) + ": eglInitialize failed (" + EglErrorName(code) + "); ";
      driver_hint = driver_hint || code == EGL_NOT_INITIALIZED || code == EGL_BAD_DISPLAY;
      return false;
    }
    display_ = d;
    return true;
  };
  bool ok = false;
  if (HasToken(client, "EGL_MESA_platform_surfaceless")) {
    ok = try_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "surfaceless");
  } else {
    reasons += "surfaceless: not offered; ";
  }
  if (!ok && egl_->QueryDevicesEXT != nullptr && HasToken(client, "EGL_EXT_platform_device")) {
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (egl_->QueryDevicesEXT(16, devices, &count) == EGL_TRUE) {
      for (EGLint i = 0; i < count && !ok; ++i) {
        ok = try_display(EGL_PLATFORM_DEVICE_EXT, devices[i], "device");
      }
    }
    if (count == 0) reasons += "device: no EGL device; ";
  } else if (!ok) {
    reasons += "device: not offered; ";
  }
  if (!ok) {
    *error = "no usable EGL display: " + reasons;
    if (driver_hint) {
      *error += "is the llvmpipe driver (libgl1-mesa-dri) or a GPU's EGL driver installed?";
    }
    return false;
  }

  if (egl_->BindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    *error = "eglBindAPI(EGL_OPENGL_API) failed: " + EglErrorName(egl_->GetError());
    return false;
  }
  const char* display_ext = egl_->QueryString(display_, EGL_EXTENSIONS);
  if (!HasToken(display_ext, "EGL_KHR_surfaceless_context")) {
    *error = "EGL display lacks EGL_KHR_surfaceless_context";
    return false;
  }
  EGLConfig config = EGL_NO_CONFIG_KHR;
  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0,
                                   EGL_NONE};
  EGLint configs = 0;
  if ((egl_->ChooseConfig(display_, config_attribs, &config, 1, &configs) != EGL_TRUE ||
       configs == 0)) {
    if (!HasToken(display_ext, "EGL_KHR_no_config_context")) {
      *error = "no EGL config with desktop OpenGL";
      return false;
    }
    config = EGL_NO_CONFIG_KHR;
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    3,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};
  context_ = egl_->CreateContext(display_, config, EGL_NO_CONTEXT, context_attribs);
  if (context_ == EGL_NO_CONTEXT) {
    *error = "eglCreateContext (OpenGL 3.3 core) failed: " + EglErrorName(egl_->GetError());
    return false;
  }
  if (egl_->MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
    *error = "eglMakeCurrent (surfaceless) failed: " + EglErrorName(egl_->GetError());
    return false;
  }
  if (!LoadGl(*egl_, gl_, error)) return false;
  auto str = [&](GLenum name) {
    const GLubyte* s = gl_.GetString(name);
    return s != nullptr ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  description_ = str(GL_RENDERER) + ", OpenGL " + str(GL_VERSION);
  return true;
}

}  // namespace hrisim::render::detail
