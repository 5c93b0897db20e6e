// The module hrisim_h264.so: H.264 in MP4 through FFmpeg's libraries: libswscale (RGB24 ->
// YUV420P, BT.709 limited range), libavcodec (libx264, preset veryfast, CRF 23, one thread) and
// libavformat (MP4, +faststart). Loaded by render/src/video_writer.cpp on the first video.
#include <cstdint>
#include <mutex>
#include <string>

#include "h264_encoder.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

namespace hrisim::render::detail {
namespace {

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

class FfmpegEncoder final : public H264Encoder {
 public:
  explicit FfmpegEncoder(const AVCodec* encoder) : encoder_(encoder), name_(encoder->name) {}
  ~FfmpegEncoder() override { Free(); }

  std::string Open(const std::string& path, int width, int height, int fps) override {
    width_ = width;
    height_ = height;
    if (avformat_alloc_output_context2(&format_, nullptr, "mp4", path.c_str()) < 0 ||
        format_ == nullptr) {
      return "FFmpeg has no MP4 muxer";
    }
    stream_ = avformat_new_stream(format_, nullptr);
    codec_ = avcodec_alloc_context3(encoder_);
    frame_ = av_frame_alloc();
    packet_ = av_packet_alloc();
    if (stream_ == nullptr || codec_ == nullptr || frame_ == nullptr || packet_ == nullptr) {
      return "out of memory";
    }
    codec_->width = width;
    codec_->height = height;
    codec_->pix_fmt = AV_PIX_FMT_YUV420P;
    codec_->time_base = AVRational{1, fps};
    codec_->framerate = AVRational{fps, 1};
    codec_->gop_size = 2 * fps;  // a key frame every 2 s: seeking in a browser stays quick
    codec_->thread_count = 1;    // the caller's thread draws meanwhile; two cores are busy
    codec_->color_range = AVCOL_RANGE_MPEG;
    codec_->colorspace = AVCOL_SPC_BT709;
    codec_->color_primaries = AVCOL_PRI_BT709;
    codec_->color_trc = AVCOL_TRC_BT709;
    if ((format_->oformat->flags & AVFMT_GLOBALHEADER) != 0) {
      codec_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    }
    AVDictionary* codec_options = nullptr;
    if (name_ == "libx264") {
      av_dict_set(&codec_options, "preset", "veryfast", 0);
      av_dict_set(&codec_options, "crf", "23", 0);
    } else {
      // another H.264 encoder: about what CRF 23 gives for these pictures
      codec_->bit_rate = static_cast<std::int64_t>(width) * height * fps / 8;
    }
    int ret = avcodec_open2(codec_, encoder_, &codec_options);
    av_dict_free(&codec_options);
    if (ret < 0) return "cannot open the encoder " + name_ + ": " + AvError(ret);
    ret = avcodec_parameters_from_context(stream_->codecpar, codec_);
    if (ret < 0) return "encoder parameters: " + AvError(ret);
    stream_->time_base = codec_->time_base;
    stream_->avg_frame_rate = codec_->framerate;

    ret = avio_open(&format_->pb, path.c_str(), AVIO_FLAG_WRITE);
    if (ret < 0) return "cannot create the file: " + AvError(ret);
    AVDictionary* muxer_options = nullptr;
    av_dict_set(&muxer_options, "movflags", "+faststart", 0);
    ret = avformat_write_header(format_, &muxer_options);
    av_dict_free(&muxer_options);
    if (ret < 0) return "cannot write the header: " + AvError(ret);
    header_written_ = true;

    sws_ = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
                          SWS_BILINEAR, nullptr, nullptr, nullptr);
    if (sws_ == nullptr) return "libswscale cannot convert RGB24 to YUV420P";
    // RGB in full range to BT.709 YUV in limited range, as the stream says.
    sws_setColorspaceDetails(sws_, sws_getCoefficients(SWS_CS_ITU709), 1,
                             sws_getCoefficients(SWS_CS_ITU709), 0, 0, 1 << 16, 1 << 16);
    frame_->format = AV_PIX_FMT_YUV420P;
    frame_->width = width;
    frame_->height = height;
    ret = av_frame_get_buffer(frame_, 0);
    if (ret < 0) return "picture buffer: " + AvError(ret);
    return "";
  }

  std::string EncodeRgb(const unsigned char* rgb) override {
    const int ret = av_frame_make_writable(frame_);
    if (ret < 0) return "picture buffer: " + AvError(ret);
    const std::uint8_t* const source[1] = {rgb};
    const int source_stride[1] = {3 * width_};
    sws_scale(sws_, source, source_stride, 0, height_, frame_->data, frame_->linesize);
    frame_->pts = next_pts_++;
    return Encode(frame_);
  }

  std::string Finish(bool complete) override {
    if (finished_) return "";
    finished_ = true;
    std::string error = complete && header_written_ ? Encode(nullptr) : "";
    if (complete && error.empty() && header_written_) {
      // +faststart: the trailer moves the moov atom in front of the frames (reads the file back)
      const int ret = av_write_trailer(format_);
      if (ret < 0) error = "cannot write the trailer: " + AvError(ret);
    }
    if (format_ != nullptr && format_->pb != nullptr) {
      if (error.empty() && format_->pb->error < 0) {
        error = "writing failed: " + AvError(format_->pb->error);
      }
      const int ret = avio_closep(&format_->pb);
      if (error.empty() && ret < 0) error = "closing the file failed: " + AvError(ret);
    }
    Free();
    return error;
  }

  long long bytes() const override { return bytes_; }
  const std::string& name() const override { return name_; }

 private:
  // Sends a picture (nullptr: the end) to the encoder and writes the packets it gives back;
  // "" or the reason it failed.
  std::string Encode(AVFrame* picture) {
    int ret = avcodec_send_frame(codec_, picture);
    if (ret < 0) return "encoding failed: " + AvError(ret);
    for (;;) {
      ret = avcodec_receive_packet(codec_, packet_);
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) break;
      if (ret < 0) return "encoding failed: " + AvError(ret);
      av_packet_rescale_ts(packet_, codec_->time_base, stream_->time_base);
      packet_->stream_index = stream_->index;
      ret = av_interleaved_write_frame(format_, packet_);  // takes the packet's reference
      if (ret >= 0 && format_->pb->error < 0) ret = format_->pb->error;
      if (ret < 0) return "writing failed: " + AvError(ret);
      bytes_ = avio_tell(format_->pb);
    }
    return "";
  }

  void Free() {
    sws_freeContext(sws_);
    sws_ = nullptr;
    av_frame_free(&frame_);
    av_packet_free(&packet_);
    avcodec_free_context(&codec_);
    if (format_ != nullptr) {
      if (format_->pb != nullptr) avio_closep(&format_->pb);
      avformat_free_context(format_);
      format_ = nullptr;
    }
  }

  const AVCodec* encoder_;
  std::string name_;
  int width_ = 0, height_ = 0;
  AVFormatContext* format_ = nullptr;
  AVCodecContext* codec_ = nullptr;
  AVStream* stream_ = nullptr;
  SwsContext* sws_ = nullptr;
  AVFrame* frame_ = nullptr;
  AVPacket* packet_ = nullptr;
  bool header_written_ = false, finished_ = false;
  std::int64_t next_pts_ = 0;
  long long bytes_ = 0;
};

H264Encoder* MakeEncoder() {
  QuietFfmpegLog();
  const AVCodec* encoder = FindH264Encoder();
  return encoder != nullptr ? new FfmpegEncoder(encoder) : nullptr;
}

const char* EncoderName() {
  const AVCodec* codec = FindH264Encoder();
  return codec != nullptr ? codec->name : "";
}

}  // namespace
}  // namespace hrisim::render::detail

extern "C" __attribute__((visibility("default"))) void hrisim_h264_module(
    hrisim::render::detail::H264Module* module) {
  module->make = &hrisim::render::detail::MakeEncoder;
  module->encoder_name = &hrisim::render::detail::EncoderName;
}
