// video_clip OUT.mp4 [SECONDS] [FPS] [WxH]: an H.264 video of case 1 (default 3 s at 30 fps,
// 640x360), one frame per 1 / FPS s of sim time from t = 0.8 s (the tool leaves A at 1 s), drawn
// by VideoRecorder. Prints "FRAMES n FPS f WIDTH w HEIGHT h BYTES b SECONDS s" and exits 0;
// 77 when there is no renderer or H.264 encoder (a skip for ctest), 1 on an error, 2 on bad
// arguments.
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include "hrisim/render/video.h"
#include "session_frames.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 5) {
    std::fprintf(stderr, "usage: video_clip OUT.mp4 [SECONDS] [FPS] [WxH]\n");
    return 2;
  }
  hrisim::render::VideoOptions options;
  options.path = argv[1];
  options.force = true;
  options.width = 640;
  options.height = 360;
  double seconds = 3.0;
  try {
    if (argc > 2) seconds = std::stod(argv[2]);
    if (argc > 3) options.fps = std::stoi(argv[3]);
  } catch (const std::exception&) {
    std::fprintf(stderr, "video_clip: SECONDS and FPS are numbers\n");
    return 2;
  }
  if (argc > 4 && !hrisim::render::ParseVideoSize(argv[4], options.width, options.height)) {
    std::fprintf(stderr, "video_clip: bad size %s (WxH, even, 160x120..1920x1080)\n", argv[4]);
    return 2;
  }
  if (!(seconds > 0.0 && seconds <= 60.0)) {
    std::fprintf(stderr, "video_clip: SECONDS must be in (0, 60]\n");
    return 2;
  }
  try {
    std::string error;
    auto recorder = hrisim::render::VideoRecorder::Create(options, &error);
    if (recorder == nullptr) {
      std::printf("skip: no video: %s\n", error.c_str());
      return 77;
    }
    hrisim::render::testing::SessionFrames session(std::string(HRISIM_ASSETS_DIR) +
                                                   "/scenarios/case1.yaml");
    const auto start = std::chrono::steady_clock::now();
    session.Next(0.0);
    session.Next(0.8);
    const long frames = static_cast<long>(seconds * options.fps + 0.5);
    for (long k = 0; k < frames; ++k) recorder->AddFrame(session.Next(1.0 / options.fps));
    recorder->Close();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("FRAMES %ld FPS %d WIDTH %d HEIGHT %d BYTES %lld SECONDS %.3f\n",
                recorder->frames(), options.fps, options.width, options.height, recorder->bytes(),
                wall);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "video_clip: %s\n", e.what());
    return 1;
  }
  return 0;
}
