// H.264 in MP4 on an encoder thread fed by a bounded queue of RGB pictures; the encoding is the
// module hrisim_h264.so's (FFmpeg, render/h264/), loaded on the first video.
#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "h264_encoder.h"
#include "hrisim/render/renderer.h"
#include "hrisim/render/video.h"
#include "hrisim/view/camera.h"

namespace hrisim::render {
namespace {

namespace fs = std::filesystem;

// Pictures queued between the caller and the encoder thread (besides the one being encoded).
constexpr std::size_t kQueuedFrames = 3;

bool ParseInt(const std::string& text, int& value) {
  if (text.empty() || text.size() > 5) return false;
  value = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    value = value * 10 + (c - '0');
  }
  return true;
}

void CheckDimension(const char* field, int value, int min, int max) {
  if (value < min || value > max || value % 2 != 0) {
    throw VideoError("video " + std::string(field) + " " + std::to_string(value) +
                     ": must be an even number of pixels in " + std::to_string(min) + ".." +
                     std::to_string(max));
  }
}

// Refuses an empty path, a folder, and an existing file without `force`.
void CheckPath(const std::string& path, bool force) {
  if (path.empty()) throw VideoError("video path: empty (name an .mp4 file)");
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) throw VideoError("video " + path + ": is a folder");
  if (fs::exists(status) && !force) {
    throw VideoError("video " + path + ": the file exists (force overwrites it)");
  }
}

}  // namespace

bool ParseVideoSize(const std::string& text, int& width, int& height) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos) return false;
  int w = 0, h = 0;
  if (!ParseInt(text.substr(0, x), w) || !ParseInt(text.substr(x + 1), h)) return false;
  if (w < view::kMinPictureWidth || w > view::kMaxPictureWidth || h < view::kMinPictureHeight ||
      h > view::kMaxPictureHeight || w % 2 != 0 || h % 2 != 0) {
    return false;
  }
  width = w;
  height = h;
  return true;
}

void ValidateVideoFormat(int width, int height, int fps) {
  CheckDimension("width", width, view::kMinPictureWidth, view::kMaxPictureWidth);
  CheckDimension("height", height, view::kMinPictureHeight, view::kMaxPictureHeight);
  if (fps < kMinVideoFps || fps > kMaxVideoFps) {
    throw VideoError("video fps " + std::to_string(fps) + ": must be " +
                     std::to_string(kMinVideoFps) + ".." + std::to_string(kMaxVideoFps) +
                     " frames per second");
  }
}

namespace detail {

const H264Module* LoadH264Module(std::string* error) {
  struct Loaded {
    H264Module module;
    std::string error;
  };
  static const Loaded loaded = [] {
    Loaded l;
    std::vector<std::string> candidates;
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n > 0) {
      candidates.push_back((fs::path(std::string(self, static_cast<std::size_t>(n))).parent_path() /
                            "hrisim_h264.so")
                               .string());
    }
    candidates.push_back(HRISIM_H264_MODULE);  // where the build put it
    std::string tried;
    for (const std::string& path : candidates) {
      std::error_code ec;
      if (!fs::exists(path, ec)) continue;
      void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept for the process
      if (handle == nullptr) {
        const char* why = dlerror();
        tried += (tried.empty() ? "" : "; ") + path + ": " + (why ? why : "cannot be loaded");
        continue;
      }
      using Entry = void (*)(H264Module*);
      const auto entry = reinterpret_cast<Entry>(dlsym(handle, "hrisim_h264_module"));
      if (entry == nullptr) {
        tried += (tried.empty() ? "" : "; ") + path + ": no hrisim_h264_module";
        continue;
      }
      entry(&l.module);
      return l;
    }
    l.error = "the H.264 module hrisim_h264.so was not found or not loaded (" +
              (tried.empty() ? std::string("looked beside the program and in ") + HRISIM_H264_MODULE
                             : tried) +
              ")";
    return l;
  }();
  if (loaded.module.make == nullptr) {
    if (error != nullptr) *error = loaded.error;
    return nullptr;
  }
  return &loaded.module;
}

}  // namespace detail

std::string H264EncoderName() {
  const detail::H264Module* module = detail::LoadH264Module(nullptr);
  return module != nullptr ? module->encoder_name() : "";
}

struct VideoWriter::Impl {
  std::string path;
  int width = 0, height = 0, fps = 0;
  std::string encoder_name;
  std::unique_ptr<detail::H264Encoder> encoder;

  // Between the caller and the encoder thread (guarded by mutex).
  std::mutex mutex;
  std::condition_variable not_empty, not_full;
  std::deque<std::vector<unsigned char>> queue;   // RGB pictures to encode, oldest first
  std::vector<std::vector<unsigned char>> spare;  // encoded pictures' buffers, for reuse
  bool closing = false;
  std::string error;  // the encoder thread's first failure
  std::thread thread;

  long frames = 0;  // the caller's
  std::atomic<long long> bytes{0};
  bool closed = false;

  ~Impl() {
    if (thread.joinable()) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        closing = true;
      }
      not_empty.notify_all();
      thread.join();
    }
    if (encoder) encoder->Finish(false);
  }

  // The encoder thread: encodes the queued pictures until Close.
  void Run() {
    bool failed = false;
    for (;;) {
      std::vector<unsigned char> rgb;
      {
        std::unique_lock<std::mutex> lock(mutex);
        not_empty.wait(lock, [this] { return !queue.empty() || closing; });
        if (queue.empty()) break;
        rgb = std::move(queue.front());
        queue.pop_front();
      }
      not_full.notify_one();
      if (!failed) {
        const std::string e = encoder->EncodeRgb(rgb.data());
        bytes = encoder->bytes();
        if (!e.empty()) {
          failed = true;
          std::lock_guard<std::mutex> lock(mutex);
          error = e;
        }
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        spare.push_back(std::move(rgb));
      }
      if (failed) not_full.notify_all();
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, int fps, bool force)
    : impl_(std::make_unique<Impl>()) {
  ValidateVideoFormat(width, height, fps);
  CheckPath(path, force);
  std::string why;
  const detail::H264Module* module = detail::LoadH264Module(&why);
  if (module == nullptr) throw VideoError("video " + path + ": " + why);
  std::unique_ptr<detail::H264Encoder> encoder(module->make());
  if (encoder == nullptr) {
    throw VideoError("video " + path +
                     ": FFmpeg has no H.264 encoder (libavcodec without libx264)");
  }
  Impl& impl = *impl_;
  impl.path = path;
  impl.width = width;
  impl.height = height;
  impl.fps = fps;
  impl.encoder_name = encoder->name();
  std::error_code ec;
  const bool existed = fs::exists(path, ec);
  const std::string failure = encoder->Open(path, width, height, fps);
  if (!failure.empty()) {
    encoder->Finish(false);
    if (!existed) fs::remove(path, ec);
    throw VideoError("video " + path + ": " + failure);
  }
  impl.encoder = std::move(encoder);
  impl.thread = std::thread([&impl] { impl.Run(); });
}

VideoWriter::~VideoWriter() {
  if (impl_ == nullptr || impl_->closed) return;
  try {
    Close();
  } catch (const VideoError&) {
    // a destructor does not throw: Close reports errors to whoever calls it
  }
}

void VideoWriter::AddRgbFrame(const std::vector<unsigned char>& rgb) {
  Impl& impl = *impl_;
  const std::string where = "video " + impl.path + ": ";
  if (impl.closed) throw VideoError(where + "closed already");
  const std::size_t expected = static_cast<std::size_t>(impl.width) * impl.height * 3;
  if (rgb.size() != expected) {
    throw VideoError(where + "a picture of " + std::to_string(rgb.size()) + " bytes, not " +
                     std::to_string(impl.width) + " x " + std::to_string(impl.height) +
                     " x 3 = " + std::to_string(expected));
  }
  std::vector<unsigned char> buffer;
  {
    std::unique_lock<std::mutex> lock(impl.mutex);
    impl.not_full.wait(
        lock, [&impl] { return impl.queue.size() < kQueuedFrames || !impl.error.empty(); });
    if (!impl.error.empty()) throw VideoError(where + impl.error);
    if (!impl.spare.empty()) {
      buffer = std::move(impl.spare.back());
      impl.spare.pop_back();
    }
  }
  buffer.assign(rgb.begin(), rgb.end());
  {
    std::lock_guard<std::mutex> lock(impl.mutex);
    impl.queue.push_back(std::move(buffer));
  }
  impl.not_empty.notify_one();
  ++impl.frames;
}

void VideoWriter::Close() {
  Impl& impl = *impl_;
  if (impl.closed) return;
  impl.closed = true;
  {
    std::lock_guard<std::mutex> lock(impl.mutex);
    impl.closing = true;
  }
  impl.not_empty.notify_all();
  if (impl.thread.joinable()) impl.thread.join();
  std::string error;
  {
    std::lock_guard<std::mutex> lock(impl.mutex);
    error = impl.error;
    impl.queue.clear();
    impl.spare.clear();
  }
  // The rest of the pictures, the trailer (+faststart moves the moov atom in front) and the close.
  const std::string finish = impl.encoder->Finish(error.empty());
  if (error.empty()) error = finish;
  std::error_code ec;
  if (!error.empty()) {
    // an incomplete MP4 does not play: leave no such file behind (a device stays)
    if (fs::is_regular_file(impl.path, ec)) fs::remove(impl.path, ec);
    throw VideoError("video " + impl.path + ": " + error);
  }
  const std::uintmax_t size = fs::file_size(impl.path, ec);
  if (!ec) impl.bytes = static_cast<long long>(size);
}

long VideoWriter::frames() const { return impl_->frames; }

long long VideoWriter::bytes() const { return impl_->bytes; }

const std::string& VideoWriter::encoder() const { return impl_->encoder_name; }

VideoRecorder::VideoRecorder(std::unique_ptr<Renderer> renderer,
                             std::unique_ptr<VideoWriter> writer)
    : renderer_(std::move(renderer)), writer_(std::move(writer)) {}

VideoRecorder::~VideoRecorder() = default;

std::unique_ptr<VideoRecorder> VideoRecorder::Create(const VideoOptions& options,
                                                     std::string* error) {
  ValidateVideoFormat(options.width, options.height, options.fps);
  if (options.samples < 1 || options.samples > 8) {
    throw VideoError("video samples " + std::to_string(options.samples) +
                     ": must be 1..8 (MSAA samples per pixel, 1 = off)");
  }
  CheckPath(options.path, options.force);
  std::string why;
  const detail::H264Module* module = detail::LoadH264Module(&why);
  if (module == nullptr || *module->encoder_name() == '\0') {
    if (error != nullptr) {
      *error = module == nullptr ? why : "FFmpeg has no H.264 encoder (libavcodec without libx264)";
    }
    return nullptr;
  }
  RenderOptions render;
  render.width = options.width;
  render.height = options.height;
  render.samples = options.samples;
  render.fxaa = options.fxaa;
  render.shadows = options.shadows;
  render.shadow_method = options.shadow_method;
  render.robot = options.robot;
  std::string reason;
  std::unique_ptr<Renderer> renderer = Renderer::Create(render, &reason);
  if (renderer == nullptr) {
    if (error != nullptr) *error = reason;
    return nullptr;
  }
  auto writer = std::make_unique<VideoWriter>(options.path, options.width, options.height,
                                              options.fps, options.force);
  return std::unique_ptr<VideoRecorder>(new VideoRecorder(std::move(renderer), std::move(writer)));
}

void VideoRecorder::AddFrame(const Scene& scene) {
  renderer_->Draw(scene, view::Camera{});
  renderer_->ReadRgb(rgb_);
  writer_->AddRgbFrame(rgb_);
}

void VideoRecorder::Close() { writer_->Close(); }

long VideoRecorder::frames() const { return writer_->frames(); }

long long VideoRecorder::bytes() const { return writer_->bytes(); }

const std::string& VideoRecorder::gl_description() const { return renderer_->gl_description(); }

}  // namespace hrisim::render
