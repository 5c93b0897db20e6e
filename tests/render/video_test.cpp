// H.264 videos (video.h), read back by a second, independent path: libavformat's demuxer and
// libavcodec's own H.264 decoder (not libx264) decode every packet of the file.
#include "hrisim/render/video.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "hrisim/control/robot_description.h"
#include "render_skip.h"
#include "session_frames.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/pixdesc.h>
}

namespace hrisim::render {
namespace {

namespace fs = std::filesystem;

const std::string kAssets = HRISIM_ASSETS_DIR;
const std::string kOutputDir = HRISIM_TEST_OUTPUT_DIR;

// The shipped arm's description, read once.
std::shared_ptr<const control::RobotDescription> Lwr4() {
  static const auto robot = std::make_shared<const control::RobotDescription>(
      control::RobotDescription::FromUrdfFile(kAssets + "/lwr4/lwr4.urdf"));
  return robot;
}

std::string OutputPath(const std::string& name) {
  fs::create_directories(kOutputDir);
  return kOutputDir + "/" + name;
}

// What the file holds, decoded.
struct Decoded {
  std::string error;  // "" when the file opened and decoded
  AVCodecID codec = AV_CODEC_ID_NONE;
  int width = 0, height = 0;
  double avg_frame_rate = 0.0, r_frame_rate = 0.0;  // frames per second
  std::int64_t stream_frames = 0;                   // the container's count
  double duration = 0.0;                            // s, the stream's
  int packets = 0;
  std::string pixel_format;
  // Planes of each decoded frame, tightly packed: Y (width x height), U and V (half size each).
  std::vector<std::vector<unsigned char>> y, u, v;
};

Decoded Decode(const std::string& path) {
  Decoded d;
  AVFormatContext* format = nullptr;
  if (avformat_open_input(&format, path.c_str(), nullptr, nullptr) < 0) {
    d.error = "cannot open " + path;
    return d;
  }
  std::unique_ptr<AVFormatContext*, void (*)(AVFormatContext**)> close_format(&format,
                                                                              avformat_close_input);
  if (avformat_find_stream_info(format, nullptr) < 0) {
    d.error = "no stream info";
    return d;
  }
  const int index = av_find_best_stream(format, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (index < 0) {
    d.error = "no video stream";
    return d;
  }
  const AVStream* stream = format->streams[index];
  d.codec = stream->codecpar->codec_id;
  d.width = stream->codecpar->width;
  d.height = stream->codecpar->height;
  d.avg_frame_rate = av_q2d(stream->avg_frame_rate);
  d.r_frame_rate = av_q2d(stream->r_frame_rate);
  d.stream_frames = stream->nb_frames;
  d.duration = stream->duration * av_q2d(stream->time_base);
  const AVCodec* decoder = avcodec_find_decoder(d.codec);  // FFmpeg's native h264 decoder
  if (decoder == nullptr) {
    d.error = "no decoder";
    return d;
  }
  AVCodecContext* codec = avcodec_alloc_context3(decoder);
  std::unique_ptr<AVCodecContext*, void (*)(AVCodecContext**)> free_codec(&codec,
                                                                          avcodec_free_context);
  avcodec_parameters_to_context(codec, stream->codecpar);
  if (avcodec_open2(codec, decoder, nullptr) < 0) {
    d.error = "cannot open the decoder";
    return d;
  }
  AVPacket* packet = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  auto receive = [&] {
    while (avcodec_receive_frame(codec, frame) >= 0) {
      d.pixel_format = av_get_pix_fmt_name(static_cast<AVPixelFormat>(frame->format));
      for (int plane = 0; plane < 3; ++plane) {
        const int w = plane == 0 ? frame->width : frame->width / 2;
        const int h = plane == 0 ? frame->height : frame->height / 2;
        std::vector<unsigned char> bytes(static_cast<size_t>(w) * h);
        for (int row = 0; row < h; ++row) {
          std::copy_n(
              frame->data[plane] + static_cast<std::ptrdiff_t>(row) * frame->linesize[plane], w,
              bytes.begin() + static_cast<std::ptrdiff_t>(row) * w);
        }
        (plane == 0 ? d.y : plane == 1 ? d.u : d.v).push_back(std::move(bytes));
      }
      av_frame_unref(frame);
    }
  };
  while (av_read_frame(format, packet) >= 0) {
    if (packet->stream_index == index) {
      ++d.packets;
      if (avcodec_send_packet(codec, packet) < 0) d.error = "a packet does not decode";
      receive();
    }
    av_packet_unref(packet);
  }
  avcodec_send_packet(codec, nullptr);
  receive();
  av_frame_free(&frame);
  av_packet_free(&packet);
  return d;
}

double MeanAbsDifference(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int{a[i]} - int{b[i]});
  return sum / static_cast<double>(a.size());
}

// A picture of known colours: the left half red, the right half a blue-to-grey gradient from the
// top, and a white 40 x 40 square that moves 4 px right each frame.
std::vector<unsigned char> TestPicture(int w, int h, int k) {
  std::vector<unsigned char> rgb(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      unsigned char* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
      if (x < w / 2) {
        p[0] = 220, p[1] = 30, p[2] = 30;
      } else {
        const int g = 60 + 120 * y / h;
        p[0] = static_cast<unsigned char>(g / 2), p[1] = static_cast<unsigned char>(g / 2),
        p[2] = 230;
      }
      if (x >= 10 + 4 * k && x < 50 + 4 * k && y >= 100 && y < 140) p[0] = p[1] = p[2] = 255;
    }
  }
  return rgb;
}

// BT.709, limited range: the luma a decoder should give back for an RGB pixel.
double Luma709(const unsigned char* p) {
  return 16.0 + 219.0 * (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]) / 255.0;
}

TEST(VideoWriterTest, KnownPicturesDecodeToTheirColoursWithTheRightFormat) {
  const std::string path = OutputPath("video_writer_test.mp4");
  constexpr int kW = 320, kH = 240, kFps = 25, kFrames = 20;
  {
    VideoWriter writer(path, kW, kH, kFps, /*force=*/true);
    EXPECT_FALSE(writer.encoder().empty());
    for (int k = 0; k < kFrames; ++k) writer.AddRgbFrame(TestPicture(kW, kH, k));
    EXPECT_EQ(writer.frames(), kFrames);
    writer.Close();
    EXPECT_EQ(writer.bytes(), static_cast<long long>(fs::file_size(path)));
    writer.Close();  // idempotent
    EXPECT_THROW(writer.AddRgbFrame(TestPicture(kW, kH, 0)), VideoError);
  }
  const Decoded d = Decode(path);
  ASSERT_EQ(d.error, "");
  EXPECT_EQ(d.codec, AV_CODEC_ID_H264);
  EXPECT_EQ(d.pixel_format, "yuv420p");
  EXPECT_EQ(d.width, kW);
  EXPECT_EQ(d.height, kH);
  EXPECT_DOUBLE_EQ(d.avg_frame_rate, kFps);
  EXPECT_EQ(d.stream_frames, kFrames);
  EXPECT_EQ(d.packets, kFrames);
  ASSERT_EQ(static_cast<int>(d.y.size()), kFrames);
  EXPECT_NEAR(d.duration, double{kFrames} / kFps, 1.0 / kFps);
  // Frames come out in order, with their own pictures: the luma of every pixel of every frame
  // within a few levels of the BT.709 luma of its RGB (CRF 23 keeps flat areas nearly exact).
  for (int k = 0; k < kFrames; ++k) {
    const std::vector<unsigned char> rgb = TestPicture(kW, kH, k);
    double error = 0.0;
    for (int i = 0; i < kW * kH; ++i)
      error += std::abs(d.y[static_cast<size_t>(k)][i] - Luma709(&rgb[static_cast<size_t>(i) * 3]));
    EXPECT_LT(error / (kW * kH), 2.0) << "frame " << k;
    // the white square's centre
    EXPECT_GT(d.y[static_cast<size_t>(k)][120 * kW + 30 + 4 * k], 225) << "frame " << k;
  }
  // Chroma: red on the left (V high, U low), blue on the right (U high): R and B not swapped.
  const auto& u = d.u[0];
  const auto& v = d.v[0];
  const int cw = kW / 2;
  EXPECT_GT(v[30 * cw + 20], 200);
  EXPECT_LT(u[30 * cw + 20], 120);
  EXPECT_GT(u[30 * cw + 140], 200);
  EXPECT_LT(v[30 * cw + 140], 140);
}

TEST(VideoWriterTest, RefusesAnExistingFileUnlessForced) {
  const std::string path = OutputPath("video_exists_test.mp4");
  std::ofstream(path) << "not a video";
  try {
    VideoWriter writer(path, 320, 240, 30, /*force=*/false);
    FAIL() << "an existing file was accepted";
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("exists"), std::string::npos) << e.what();
  }
  EXPECT_EQ(fs::file_size(path), 11u);  // untouched
  VideoWriter writer(path, 320, 240, 30, /*force=*/true);
  writer.AddRgbFrame(TestPicture(320, 240, 0));
  writer.Close();
  EXPECT_EQ(Decode(path).y.size(), 1u);
  EXPECT_THROW(VideoWriter(kOutputDir, 320, 240, 30, true), VideoError);  // a folder
}

// The message of the VideoError `make` throws.
template <typename Make>
std::string ErrorOf(Make make) {
  try {
    make();
  } catch (const VideoError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(VideoWriterTest, BadSizeOrRateNamesTheFieldAndTheRange) {
  const std::string path = OutputPath("video_bad_test.mp4");
  fs::remove(path);
  auto writer = [&](int w, int h, int fps) {
    return ErrorOf([&] { VideoWriter(path, w, h, fps, true); });
  };
  EXPECT_EQ(writer(320, 240, 0), "video fps 0: must be 1..120 frames per second");
  EXPECT_EQ(writer(320, 240, 121), "video fps 121: must be 1..120 frames per second");
  EXPECT_EQ(writer(321, 240, 30), "video width 321: must be an even number of pixels in 160..1920");
  EXPECT_EQ(writer(1922, 240, 30),
            "video width 1922: must be an even number of pixels in 160..1920");
  EXPECT_EQ(writer(320, 118, 30),
            "video height 118: must be an even number of pixels in 120..1080");
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(writer(160, 120, 1), "(no error)");
  EXPECT_EQ(writer(1920, 1080, 120), "(no error)");

  VideoOptions options;
  options.path = path;
  options.force = true;
  options.fps = 200;
  std::string error;
  EXPECT_EQ(ErrorOf([&] { VideoRecorder::Create(options, &error); }),
            "video fps 200: must be 1..120 frames per second");
  options.fps = 30;
  options.height = 2000;
  EXPECT_EQ(ErrorOf([&] { VideoRecorder::Create(options, &error); }),
            "video height 2000: must be an even number of pixels in 120..1080");
  options.height = 720;
  options.samples = 0;
  EXPECT_EQ(ErrorOf([&] { VideoRecorder::Create(options, &error); }),
            "video samples 0: must be 1..8 (MSAA samples per pixel, 1 = off)");

  VideoWriter ok(path, 320, 240, 30, true);
  EXPECT_NE(ErrorOf([&] { ok.AddRgbFrame(std::vector<unsigned char>(100)); }).find("100 bytes"),
            std::string::npos);
}

TEST(VideoWriterTest, ParsesSizes) {
  int w = 0, h = 0;
  EXPECT_TRUE(ParseVideoSize("1280x720", w, h));
  EXPECT_EQ(w, 1280);
  EXPECT_EQ(h, 720);
  EXPECT_TRUE(ParseVideoSize("160x120", w, h));
  EXPECT_TRUE(ParseVideoSize("1920x1080", w, h));
  EXPECT_EQ(w, 1920);
  for (const char* bad : {"", "x", "1280", "1280x", "x720", "1281x720", "1280x721", "158x120",
                          "1922x1080", "1920x1082", "+1280x720", "1280 x720", "1280x720 ",
                          "-160x120", "1280X720", "99999999x720", "1280x720x2"}) {
    w = h = -1;
    EXPECT_FALSE(ParseVideoSize(bad, w, h)) << bad;
    EXPECT_EQ(w, -1) << bad;  // untouched
  }
}

TEST(VideoWriterTest, AnUnwritablePathIsAVideoError) {
  const std::string path = "/nonexistent-hrisim-folder/video.mp4";
  const std::string error = ErrorOf([&] { VideoWriter(path, 320, 240, 30, false); });
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("cannot create the file"), std::string::npos) << error;
  EXPECT_EQ(ErrorOf([] { VideoWriter("", 320, 240, 30, false); }),
            "video path: empty (name an .mp4 file)");
}

// 60 frames of noise (about 50 kB each once encoded) into `path`, then Close; the VideoError.
std::string WriteNoise(const std::string& path) {
  constexpr int kW = 320, kH = 240;
  return ErrorOf([&] {
    VideoWriter writer(path, kW, kH, 30, /*force=*/true);
    std::vector<unsigned char> noise(static_cast<size_t>(kW) * kH * 3);
    std::uint32_t state = 12345;
    for (int k = 0; k < 60; ++k) {
      for (unsigned char& c : noise) {
        state = state * 1664525u + 1013904223u;
        c = static_cast<unsigned char>(state >> 24);
      }
      writer.AddRgbFrame(noise);
    }
    writer.Close();
  });
}

// A full disk: every write to /dev/full fails with ENOSPC (the header's already).
TEST(VideoWriterTest, AFullDiskIsAVideoError) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string error = WriteNoise("/dev/full");
  EXPECT_NE(error.find("video /dev/full: "), std::string::npos) << error;
  EXPECT_NE(error.find("No space left on device"), std::string::npos) << error;
  EXPECT_TRUE(fs::exists("/dev/full"));  // a device is never removed
}

// Writes that start failing midway (the file size limit, as a full disk would): AddRgbFrame or
// Close throws, and the incomplete file is removed.
TEST(VideoWriterTest, AWriteFailureMidwayIsAVideoErrorAndLeavesNoFile) {
  const std::string path = OutputPath("video_too_large_test.mp4");
  fs::remove(path);
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  rlimit small = old;
  small.rlim_cur = 200000;                                   // bytes: the header and a few frames
  void (*old_handler)(int) = std::signal(SIGXFSZ, SIG_IGN);  // write() fails with EFBIG instead
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string error = WriteNoise(path);
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(error.find("video " + path + ": writing failed: File too large"), std::string::npos)
      << error;
  EXPECT_FALSE(fs::exists(path));
}

// A video of case 1 drawn by the renderer: 45 frames at 30 fps, 320 x 240, one every 0.1 s of
// sim time (the tool leaves A at 1 s; the wrist is pushed up from 1 s).
class VideoRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    VideoOptions options;
    options.path =
        OutputPath(std::string("video_recorder_") +
                   ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".mp4");
    options.width = 320;
    options.height = 240;
    options.fps = 30;
    options.force = true;
    options.robot = Lwr4();
    recorder_ = VideoRecorder::Create(options, &error);
    if (recorder_ == nullptr) {
      if (std::getenv("HRISIM_REQUIRE_RENDER") != nullptr) FAIL() << error;
      if (!hrisim::testing::NoEglDisplay(error)) FAIL() << "the renderer failed: " << error;
      GTEST_SKIP() << "no EGL display: " << error;
    }
    path_ = options.path;
  }
  std::unique_ptr<VideoRecorder> recorder_;
  std::string path_;
};

TEST_F(VideoRecorderTest, Case1DecodesFrameByFrameAndTheArmMoves) {
  constexpr int kFrames = 45, kFps = 30;
  testing::SessionFrames session(kAssets + "/scenarios/case1.yaml");
  for (int k = 0; k < kFrames; ++k) recorder_->AddFrame(session.Next(0.1));
  EXPECT_EQ(recorder_->frames(), kFrames);
  recorder_->Close();
  EXPECT_EQ(recorder_->bytes(), static_cast<long long>(fs::file_size(path_)));
  const Decoded d = Decode(path_);
  ASSERT_EQ(d.error, "");
  EXPECT_EQ(d.codec, AV_CODEC_ID_H264);
  EXPECT_EQ(d.width, 320);
  EXPECT_EQ(d.height, 240);
  EXPECT_DOUBLE_EQ(d.avg_frame_rate, kFps);
  EXPECT_DOUBLE_EQ(d.r_frame_rate, kFps);
  EXPECT_EQ(d.stream_frames, kFrames);
  EXPECT_EQ(d.packets, kFrames);
  ASSERT_EQ(static_cast<int>(d.y.size()), kFrames);
  EXPECT_NEAR(d.duration, double{kFrames} / kFps, 1.0 / kFps);
  // Not a blank picture: the luma spreads (background, table, arm, shadow).
  double mean = 0.0, square = 0.0;
  for (unsigned char c : d.y[0]) mean += c, square += static_cast<double>(c) * c;
  mean /= static_cast<double>(d.y[0].size());
  const double deviation = std::sqrt(square / static_cast<double>(d.y[0].size()) - mean * mean);
  EXPECT_GT(deviation, 10.0);
  // The arm moves: from 1 s on, frames differ from the first; at rest before, hardly.
  const double early = MeanAbsDifference(d.y[0], d.y[5]);
  const double late = MeanAbsDifference(d.y[0], d.y[kFrames - 1]);
  EXPECT_GT(late, 1.0) << "the first and the last frame look the same";
  EXPECT_GT(late, 3 * early);
  int changes = 0;
  for (int k = 11; k < kFrames; ++k) changes += d.y[k] != d.y[k - 1];
  EXPECT_GT(changes, (kFrames - 11) / 2);
}

TEST_F(VideoRecorderTest, RefusesAnExistingFileUnlessForced) {
  recorder_.reset();  // its (empty) video exists now
  ASSERT_TRUE(fs::exists(path_));
  VideoOptions options;
  options.path = path_;
  options.width = 320;
  options.height = 240;
  options.robot = Lwr4();
  std::string error;
  const std::string message = ErrorOf([&] { VideoRecorder::Create(options, &error); });
  EXPECT_NE(message.find(path_), std::string::npos) << message;
  EXPECT_NE(message.find("exists"), std::string::npos) << message;
}

}  // namespace
}  // namespace hrisim::render
