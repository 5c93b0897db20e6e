// Run-time loading of libEGL.so.1 and the GL entry points (via eglGetProcAddress), so that nothing
// links against libEGL/libOpenGL and a machine without them still starts the program.
#pragma once

#define EGL_EGL_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <string>

namespace hrisim::render::detail {

// clang-format off
#define HRISIM_EGL_FUNCTIONS(X)                                   \
  X(PFNEGLGETERRORPROC, GetError)                                 \
  X(PFNEGLQUERYSTRINGPROC, QueryString)                           \
  X(PFNEGLINITIALIZEPROC, Initialize)                             \
  X(PFNEGLTERMINATEPROC, Terminate)                               \
  X(PFNEGLBINDAPIPROC, BindAPI)                                   \
  X(PFNEGLCHOOSECONFIGPROC, ChooseConfig)                         \
  X(PFNEGLCREATECONTEXTPROC, CreateContext)                       \
  X(PFNEGLDESTROYCONTEXTPROC, DestroyContext)                     \
  X(PFNEGLMAKECURRENTPROC, MakeCurrent)                           \
  X(PFNEGLGETCURRENTCONTEXTPROC, GetCurrentContext)               \
  X(PFNEGLRELEASETHREADPROC, ReleaseThread)

#define HRISIM_GL_FUNCTIONS(X)                                    \
  X(PFNGLGETSTRINGPROC, GetString)                                \
  X(PFNGLGETERRORPROC, GetError)                                  \
  X(PFNGLVIEWPORTPROC, Viewport)                                  \
  X(PFNGLENABLEPROC, Enable)                                      \
  X(PFNGLDISABLEPROC, Disable)                                    \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                \
  X(PFNGLLINEWIDTHPROC, LineWidth)                                \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                            \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                              \
  X(PFNGLREADPIXELSPROC, ReadPixels)                              \
  X(PFNGLFINISHPROC, Finish)                                      \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                    \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)              \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                    \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                  \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)            \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                  \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)            \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)    \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)      \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                            \
  X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                        \
  X(PFNGLCLEARBUFFERUIVPROC, ClearBufferuiv)                      \
  X(PFNGLCREATESHADERPROC, CreateShader)                          \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                          \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                        \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                            \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                  \
  X(PFNGLDELETESHADERPROC, DeleteShader)                          \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                        \
  X(PFNGLATTACHSHADERPROC, AttachShader)                          \
  X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)              \
  X(PFNGLBINDFRAGDATALOCATIONPROC, BindFragDataLocation)          \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                            \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                          \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                        \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                              \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)              \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                  \
  X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                  \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                              \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                \
  X(PFNGLUNIFORM1UIPROC, Uniform1ui)                              \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                    \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)              \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                    \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                              \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                        \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                              \
  X(PFNGLBUFFERDATAPROC, BufferData)                              \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)            \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)    \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                              \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                            \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample) \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                    \
  X(PFNGLGENTEXTURESPROC, GenTextures)                            \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                      \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                            \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                        \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                              \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                        \
  X(PFNGLTEXPARAMETERFVPROC, TexParameterfv)                      \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)          \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                        \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                \
  X(PFNGLSTENCILFUNCPROC, StencilFunc)                            \
  X(PFNGLSTENCILOPPROC, StencilOp)                                \
  X(PFNGLCLEARBUFFERFIPROC, ClearBufferfi)                        \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                                \
  X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)
// clang-format on

/// EGL 1.5 core entry points plus the extension ones the renderer may use (null when absent).
struct EglApi {
#define HRISIM_DECLARE(type, name) type name = nullptr;
  HRISIM_EGL_FUNCTIONS(HRISIM_DECLARE)
  PFNEGLGETPROCADDRESSPROC GetProcAddress = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC GetPlatformDisplayEXT = nullptr;
  PFNEGLQUERYDEVICESEXTPROC QueryDevicesEXT = nullptr;
};

/// The GL 3.3 core entry points the renderer calls.
struct GlApi {
  HRISIM_GL_FUNCTIONS(HRISIM_DECLARE)
#undef HRISIM_DECLARE
};

/// The process-wide EGL library (loaded once, never unloaded); nullptr with `*error` when absent.
const EglApi* LoadEgl(std::string* error);
/// Fills `gl` through eglGetProcAddress; false with `*error` naming the first missing function.
bool LoadGl(const EglApi& egl, GlApi& gl, std::string* error);
/// Text for an EGL error code, e.g. "EGL_BAD_DISPLAY".
std::string EglErrorName(EGLint code);

}  // namespace hrisim::render::detail
