// H.264 in MP4 through FFmpeg's libraries: libswscale (RGB24 -> YUV420P, BT.709 limited range),
// libavcodec (libx264, preset veryfast, CRF 23, one thread) and libavformat (MP4, +faststart), on
// an encoder thread fed by a bounded queue of RGB pictures.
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

#include "hrisim/render/renderer.h"
#include "hrisim/render/video.h"
#include "hrisim/view/camera.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

namespace hrisim::render {
namespace {

namespace fs = std::filesystem;

// Pictures queued between the caller and the encoder thread (besides the one being encoded).
constexpr std::size_t kQueuedFrames = 3;

std::string AvError(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

const AVCodec* FindH264Encoder() {
  if (const AVCodec* codec = avcodec_find_encoder_by_name("libx264")) return codec;
  return avcodec_find_encoder(AV_CODEC_ID_H264);
}

// FFmpeg logs at INFO by default (libx264's banner and statistics on every video): keep errors
// only, unless someone chose a level already.
void QuietFfmpegLog() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (av_log_get_level() == AV_LOG_INFO) av_log_set_level(AV_LOG_ERROR);
  });
}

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

std::string H264EncoderName() {
  const AVCodec* codec = FindH264Encoder();
  return codec != nullptr ? codec->name : "";
}

struct VideoWriter::Impl {
  std::string path;
  int width = 0, height = 0, fps = 0;
  std::string encoder_name;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  bool header_written = false;
  std::int64_t next_pts = 0;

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
    Free();
  }

  void Free() {
    sws_freeContext(sws);
    sws = nullptr;
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&codec);
    if (format != nullptr) {
      if (format->pb != nullptr) avio_closep(&format->pb);
      avformat_free_context(format);
      format = nullptr;
    }
  }

  void Open(const AVCodec* encoder) {
    const std::string where = "video " + path + ": ";
    if (avformat_alloc_output_context2(&format, nullptr, "mp4", path.c_str()) < 0 ||
        format == nullptr) {
      throw VideoError(where + "FFmpeg has no MP4 muxer");
    }
    stream = avformat_new_stream(format, nullptr);
    codec = avcodec_alloc_context3(encoder);
    frame = av_frame_alloc();
    packet = av_packet_alloc();
    if (stream == nullptr || codec == nullptr || frame == nullptr || packet == nullptr) {
      throw VideoError(where + "out of memory");
    }
    codec->width = width;
    codec->height = height;
    codec->pix_fmt = AV_PIX_FMT_YUV420P;
    codec->time_base = AVRational{1, fps};
    codec->framerate = AVRational{fps, 1};
    codec->gop_size = 2 * fps;  // a key frame every 2 s: seeking in a browser stays quick
    codec->thread_count = 1;    // the caller's thread draws meanwhile; two cores are busy
    codec->color_range = AVCOL_RANGE_MPEG;
    codec->colorspace = AVCOL_SPC_BT709;
    codec->color_primaries = AVCOL_PRI_BT709;
    codec->color_trc = AVCOL_TRC_BT709;
    if ((format->oformat->flags & AVFMT_GLOBALHEADER) != 0) {
      codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    }
    AVDictionary* codec_options = nullptr;
    if (encoder_name == "libx264") {
      av_dict_set(&codec_options, "preset", "veryfast", 0);
      av_dict_set(&codec_options, "crf", "23", 0);
    } else {
      // another H.264 encoder: about what CRF 23 gives for these pictures
      codec->bit_rate = static_cast<std::int64_t>(width) * height * fps / 8;
    }
    int ret = avcodec_open2(codec, encoder, &codec_options);
    av_dict_free(&codec_options);
    if (ret < 0)
      throw VideoError(where + "cannot open the encoder " + encoder_name + ": " + AvError(ret));
    ret = avcodec_parameters_from_context(stream->codecpar, codec);
    if (ret < 0) throw VideoError(where + "encoder parameters: " + AvError(ret));
    stream->time_base = codec->time_base;
    stream->avg_frame_rate = codec->framerate;

    ret = avio_open(&format->pb, path.c_str(), AVIO_FLAG_WRITE);
    if (ret < 0) throw VideoError(where + "cannot create the file: " + AvError(ret));
    AVDictionary* muxer_options = nullptr;
    av_dict_set(&muxer_options, "movflags", "+faststart", 0);
    ret = avformat_write_header(format, &muxer_options);
    av_dict_free(&muxer_options);
    if (ret < 0) throw VideoError(where + "cannot write the header: " + AvError(ret));
    header_written = true;

    sws = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
                         SWS_BILINEAR, nullptr, nullptr, nullptr);
    if (sws == nullptr) throw VideoError(where + "libswscale cannot convert RGB24 to YUV420P");
    // RGB in full range to BT.709 YUV in limited range, as the stream says.
    sws_setColorspaceDetails(sws, sws_getCoefficients(SWS_CS_ITU709), 1,
                             sws_getCoefficients(SWS_CS_ITU709), 0, 0, 1 << 16, 1 << 16);
    frame->format = AV_PIX_FMT_YUV420P;
    frame->width = width;
    frame->height = height;
    ret = av_frame_get_buffer(frame, 0);
    if (ret < 0) throw VideoError(where + "picture buffer: " + AvError(ret));
  }

  // Sends a picture (nullptr: the end) to the encoder and writes the packets it gives back;
  // "" or the reason it failed.
  std::string Encode(AVFrame* picture) {
    int ret = avcodec_send_frame(codec, picture);
    if (ret < 0) return "encoding failed: " + AvError(ret);
    for (;;) {
      ret = avcodec_receive_packet(codec, packet);
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) break;
      if (ret < 0) return "encoding failed: " + AvError(ret);
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      ret = av_interleaved_write_frame(format, packet);  // takes the packet's reference
      if (ret >= 0 && format->pb->error < 0) ret = format->pb->error;
      if (ret < 0) return "writing failed: " + AvError(ret);
      bytes = avio_tell(format->pb);
    }
    return "";
  }

  std::string EncodeRgb(const std::vector<unsigned char>& rgb) {
    const int ret = av_frame_make_writable(frame);
    if (ret < 0) return "picture buffer: " + AvError(ret);
    const std::uint8_t* const source[1] = {rgb.data()};
    const int source_stride[1] = {3 * width};
    sws_scale(sws, source, source_stride, 0, height, frame->data, frame->linesize);
    frame->pts = next_pts++;
    return Encode(frame);
  }

  // The encoder thread: encodes the queued pictures until Close, then flushes the encoder.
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
        const std::string e = EncodeRgb(rgb);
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
    if (!failed) {
      const std::string e = Encode(nullptr);
      if (!e.empty()) {
        std::lock_guard<std::mutex> lock(mutex);
        error = e;
      }
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, int fps, bool force)
    : impl_(std::make_unique<Impl>()) {
  ValidateVideoFormat(width, height, fps);
  CheckPath(path, force);
  QuietFfmpegLog();
  const AVCodec* encoder = FindH264Encoder();
  if (encoder == nullptr) {
    throw VideoError("video " + path +
                     ": FFmpeg has no H.264 encoder (libavcodec without libx264)");
  }
  Impl& impl = *impl_;
  impl.path = path;
  impl.width = width;
  impl.height = height;
  impl.fps = fps;
  impl.encoder_name = encoder->name;
  std::error_code ec;
  const bool existed = fs::exists(path, ec);
  try {
    impl.Open(encoder);
  } catch (...) {
    impl.Free();
    if (!existed) fs::remove(path, ec);
    throw;
  }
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
  if (error.empty() && impl.header_written) {
    // +faststart: the trailer moves the moov atom in front of the frames (reads the file back)
    const int ret = av_write_trailer(impl.format);
    if (ret < 0) error = "cannot write the trailer: " + AvError(ret);
  }
  if (impl.format != nullptr && impl.format->pb != nullptr) {
    if (error.empty() && impl.format->pb->error < 0) {
      error = "writing failed: " + AvError(impl.format->pb->error);
    }
    const int ret = avio_closep(&impl.format->pb);
    if (error.empty() && ret < 0) error = "closing the file failed: " + AvError(ret);
  }
  impl.Free();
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
  if (H264EncoderName().empty()) {
    if (error != nullptr) *error = "FFmpeg has no H.264 encoder (libavcodec without libx264)";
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
