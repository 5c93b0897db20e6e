// The headless renderer: draws a Scene (scene.h: the robot's links and tool at their poses, the
// base, the table, obstacles, push arrows, the tool's path, the target gizmo, the desired tool pose
// as a translucent ghost) with a grid, the world and tool frames, anti-aliasing (a post-process
// pass or multisampling) and the shadow of one directional light into an offscreen framebuffer
// with EGL + OpenGL 3.3 core, encodes it as JPEG, and maps pixels back to links and points
// (picking; the grid, frames, ghost, arrows and path are never picked). The robot's visuals come
// from its RobotDescription. World frame z up, SI units; pixel coordinates have their origin at the
// top-left corner, x right, y down.
//
// EGL and GL are loaded at run time (dlopen of libEGL.so.1, or of the library named by the
// environment variable HRISIM_EGL_LIBRARY, then eglGetProcAddress): when they are missing,
// Create returns nullptr with the reason and the rest of the program runs without pictures. A
// Renderer instance (and its GL context) belongs to one thread: create, use and destroy it on the
// same thread. Create sets LP_NUM_THREADS=1 (llvmpipe's rasteriser threads) when it is unset, with
// setenv: create the first renderer before other threads read the environment.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hrisim/render/scene.h"
#include "hrisim/view/camera.h"

namespace hrisim::control {
class RobotDescription;
}

namespace hrisim::render {

/// `width` x `height` (pixels) clamped to the picture sizes of view/camera.h (kMinPictureWidth..
/// kMaxPictureWidth x kMinPictureHeight..kMaxPictureHeight): the sizes Renderer::Resize accepts.
std::pair<int, int> ClampRenderSize(int width, int height);

/// What Create sets up; fixed for the renderer's life, except the size (Renderer::Resize).
struct RenderOptions {
  int width = 640;   ///< initial size, pixels (16..8192)
  int height = 480;  ///< initial size, pixels (16..8192)
  /// MSAA samples per pixel, 1 = off; clamped to the GL's. Each sample is paid per pixel on a
  /// CPU rasteriser (4 samples: about twice the frame's cost there); `fxaa` costs far less.
  int samples = 1;
  /// With 1 sample: anti-aliasing by a post-process pass of the FXAA class over the read-back
  /// picture, on the CPU (it blends across the edges it finds in the luma); with `cache_static`
  /// the static part is smoothed once and each frame only where something moves.
  bool fxaa = true;
  bool shadows = true;  ///< shadow of the light, by `shadow_method`
  /// kPlanar: the arm and the obstacles flattened onto the table top along the light and drawn
  /// dark there (a stencil keeps overlaps from darkening twice): no self-shadowing, little cost.
  /// kMap: a 1024^2 shadow map looked up per pixel (2 x 2 PCF); the arm shades itself too.
  enum class ShadowMethod { kPlanar, kMap };
  ShadowMethod shadow_method = ShadowMethod::kPlanar;  ///< how `shadows` are drawn
  /// The static part (table, grid, obstacles, their shadows) drawn once per camera pose and size
  /// into a colour and depth target each frame starts from; only what moves is drawn over it.
  bool cache_static = true;
  /// Unit vector from the scene towards the light, world: azimuth 25 degrees (from +x towards
  /// +y), elevation 55 degrees, i.e. (0.520, 0.242, 0.819): high on the default camera's right,
  /// so the arm's shadow falls on the table to the left of the base, in that camera's view.
  Eigen::Vector3d light_direction{0.520, 0.242, 0.819};
  bool grid = true;    ///< 0.1 m grid on the table top (z = 0, or the floor without a table)
  bool frames = true;  ///< xyz = RGB triads: world frame (0.15 m), tool frame (0.08 m)
  bool ghost = true;   ///< the tool at the desired pose, translucent, with a small triad
  bool gizmo = true;   ///< under teleoperation: the target's move handles (arrows along world x, y,
                       ///< z) and turn handles (rings about them), pickable
  /// The robot whose visuals are drawn (required).
  std::shared_ptr<const control::RobotDescription> robot;
  int jpeg_quality = 80;                  ///< 1..100, 4:2:0 subsampling
  double arrow_metres_per_newton = 0.01;  ///< push arrow length per newton of force, m/N
  double arrow_max_length = 0.4;          ///< m; longer arrows are capped
};

/// One encoded picture.
struct Frame {
  std::vector<unsigned char> jpeg;  ///< JPEG bytes; empty when encoding failed
  int width = 0;                    ///< pixels
  int height = 0;                   ///< pixels
  double sim_time = 0.0;            ///< s, the drawn scene's time
  std::uint64_t sequence = 0;       ///< the drawn scene's sequence number
  double capture_time = 0.0;        ///< s since the Unix epoch, when it was encoded
};

/// What lies under one pixel of the last Draw.
struct PickResult {
  bool hit = false;     ///< true for a link, the base, the table or an obstacle
  int link_index = -2;  ///< 0..6 for link_1..link_7 (the tool counts as 6), -1 base, -2 other
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();  ///< m, on the surface seen
  Eigen::Vector3d point_link = Eigen::Vector3d::Zero();   ///< m, in the link frame (base: world)
  /// A handle of the target gizmo: 0..2 move along world x, y, z, 3..5 turn about them (-1: none).
  int gizmo = -1;
};

class Renderer {
 public:
  /// Creates the EGL context (surfaceless Mesa platform, then the device platform), the
  /// framebuffer and the robot meshes; nullptr with `*error` set when anything is unavailable
  /// (no robot description, a mesh that cannot be read included).
  static std::unique_ptr<Renderer> Create(const RenderOptions& options, std::string* error);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws the scene as seen by `camera` into the framebuffer; push arrows lie along the force
  /// and end at the point of application; the ghost is the tool's visuals moved to scene.ghost.
  /// Poses that are not finite are not drawn.
  void Draw(const Scene& scene, const view::Camera& camera);
  /// JPEG of the last Draw (right way up), with its scene's time and sequence number.
  Frame EncodeJpeg();
  /// RGB bytes of the last Draw, rows from the top, width * height * 3 bytes.
  void ReadRgb(std::vector<unsigned char>& rgb);
  /// The link and surface point under pixel (x, y) of the last Draw (ID buffer + depth
  /// unprojected); no hit outside the picture or on background, arrows and the path.
  PickResult Pick(int x, int y) const;
  /// Pixel coordinates (x right, y down, continuous: pixel (i, j) covers [i, i+1) x [j, j+1)) of
  /// a world point (m) seen by `camera` at this renderer's size.
  Eigen::Vector2d Project(const Eigen::Vector3d& world, const view::Camera& camera) const;
  /// Sets the picture size (pixels, clamped by ClampRenderSize) and recreates the framebuffers;
  /// the last picture is dropped (Pick misses until the next Draw), Project uses the new size.
  void Resize(int width, int height);

  /// Picture width, pixels.
  int width() const;
  /// Picture height, pixels.
  int height() const;
  /// MSAA samples per pixel in use (1: off).
  int samples() const;
  /// GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 ...".
  const std::string& gl_description() const;
  /// Triangles drawn by the last Draw (robot, scene and arrows).
  int last_triangle_count() const;

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrisim::render
