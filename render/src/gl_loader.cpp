#include "gl_loader.h"

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace hrisim::render::detail {
namespace {

template <typename T>
T Cast(void* p) {
  return reinterpret_cast<T>(p);
}

struct EglLibrary {
  EglApi api;
  std::string error;
  bool ok = false;
};

EglLibrary* LoadOnce() {
  static EglLibrary library;
  static std::once_flag once;
  std::call_once(once, [] {
    // HRISIM_EGL_LIBRARY names another EGL library to load (a file name or a path), e.g. to test
    // the session without a working EGL; empty or unset means libEGL.so.1.
    std::string name = "libEGL.so.1";
    if (const char* override_name = std::getenv("HRISIM_EGL_LIBRARY");
        override_name != nullptr && override_name[0] != '\0') {
      if (std::strlen(override_name) > 4096) {
        library.error = "HRISIM_EGL_LIBRARY: longer than 4096 characters";
        return;
      }
      name = override_name;
    }
    void* handle = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* reason = dlerror();
      library.error = "cannot load " + name + " (install libegl1 libegl-mesa0 libgl1-mesa-dri): " +
                      (reason != nullptr ? reason : "unknown reason");
      return;
    }
    EglApi& api = library.api;
    api.GetProcAddress = Cast<PFNEGLGETPROCADDRESSPROC>(dlsym(handle, "eglGetProcAddress"));
    if (api.GetProcAddress == nullptr) {
      library.error = name + " has no eglGetProcAddress";
      return;
    }
#define HRISIM_LOAD(type, name_)                       \
  api.name_ = Cast<type>(dlsym(handle, "egl" #name_)); \
  if (api.name_ == nullptr) {                          \
    library.error = name + " has no egl" #name_;       \
    return;                                            \
  }
    HRISIM_EGL_FUNCTIONS(HRISIM_LOAD)
#undef HRISIM_LOAD
    api.GetPlatformDisplayEXT = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        api.GetProcAddress("eglGetPlatformDisplayEXT"));
    api.QueryDevicesEXT =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(api.GetProcAddress("eglQueryDevicesEXT"));
    library.ok = true;
  });
  return &library;
}

}  // namespace

const EglApi* LoadEgl(std::string* error) {
  EglLibrary* library = LoadOnce();
  if (!library->ok) {
    if (error != nullptr) *error = library->error;
    return nullptr;
  }
  return &library->api;
}

bool LoadGl(const EglApi& egl, GlApi& gl, std::string* error) {
#define HRISIM_LOAD(type, name)                                           \
  gl.name = reinterpret_cast<type>(egl.GetProcAddress("gl" #name));       \
  if (gl.name == nullptr) {                                               \
    if (error != nullptr) *error = "eglGetProcAddress found no gl" #name; \
    return false;                                                         \
  }
  HRISIM_GL_FUNCTIONS(HRISIM_LOAD)
#undef HRISIM_LOAD
  return true;
}

std::string EglErrorName(EGLint code) {
  switch (code) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default:
      return "EGL error 0x" + [code] {
        char buffer[16];
        std::snprintf(buffer, sizeof buffer, "%x", static_cast<unsigned>(code));
        return std::string(buffer);
      }();
  }
}

}  // namespace hrisim::render::detail
