// `hrisim demo` where the renderer cannot start (no EGL library, a library that is not EGL, EGL
// without a vendor driver): the session runs on in real time without pictures, and the status says
// why. The renderer loads EGL with dlopen; HRISIM_EGL_LIBRARY names the library to load
// (render/src/gl_loader.cpp) and glvnd's __EGL_VENDOR_LIBRARY_FILENAMES the vendor drivers.
#include <cstdlib>

#include "demo_util.h"

namespace hrisim::fault {
namespace {

constexpr int kDomain = 71;

struct Case {
  const char* variable;
  const char* value;
  const char* reason;  // expected in renderer_status
};

class NoEglTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override { setenv(GetParam().variable, GetParam().value, 1); }
  void TearDown() override { unsetenv(GetParam().variable); }
};

TEST_P(NoEglTest, SessionRunsInRealTimeWithoutPictures) {
  const auto spawned = Clock::now();  // the demo's sim time can never be ahead of this
  Demo demo(kDomain, {});
  ASSERT_TRUE(demo.started()) << demo.Output();
  EXPECT_NE(demo.Output().find("renderer: off ("), std::string::npos) << demo.Output();

  std::optional<json> status = demo.Status();
  ASSERT_TRUE(status);
  const std::string renderer = (*status)["renderer_status"].get<std::string>();
  std::printf("renderer_status: %s\n", renderer.c_str());
  EXPECT_NE(renderer, "ok");
  EXPECT_NE(renderer.find(GetParam().reason), std::string::npos) << renderer;

  // The session runs on without pictures: 1 s of sim time, waited for up to 10 s (ten times as
  // long), and paced to the wall clock: its sim time is never ahead of the time since the demo
  // was started (a sim thread that ran free would be far ahead). The speed and the real-time
  // factor are printed, not asserted.
  const double sim0 = (*status)["sim_time"].get<double>();
  const auto t0 = Clock::now();
  double sim = sim0;
  while (sim < sim0 + 1.0 && Seconds(t0) < 10.0) {
    Sleep(0.05);
    status = demo.Status();
    ASSERT_TRUE(status);
    sim = (*status)["sim_time"].get<double>();
  }
  const double wall = Seconds(t0), since_spawn = Seconds(spawned);
  std::printf(
      "sim time %.3f s, %.3f s of it in %.3f s of wall time (speed %.4f), real-time "
      "factor %.4f\n",
      sim, sim - sim0, wall, (sim - sim0) / wall, (*status)["realtime_factor"].get<double>());
  EXPECT_GE(sim - sim0, 1.0);
  EXPECT_LE(sim, since_spawn);
  EXPECT_EQ((*status)["mode"], "running");

  // No pictures: the frame endpoints answer 503 with the reason, the state says none.
  EXPECT_FALSE((*status)["frame"]["available"].get<bool>());
  const net::testing::HttpResponse frame = net::testing::Get(demo.port(), "/frame.jpg");
  EXPECT_EQ(frame.status, 503) << frame.body;
  const net::testing::HttpResponse stream = net::testing::Get(demo.port(), "/stream.mjpg");
  EXPECT_EQ(stream.status, 503) << stream.body;
  EXPECT_NE(stream.body.find("renderer off"), std::string::npos) << stream.body;
  const std::optional<json> state = GetJson(demo.port(), "/api/state");
  ASSERT_TRUE(state);
  EXPECT_EQ((*state)["renderer_status"].get<std::string>(), renderer);

  EXPECT_EQ(demo.Stop(), 0) << demo.Output();
}

INSTANTIATE_TEST_SUITE_P(Faults, NoEglTest,
                         ::testing::Values(Case{"HRISIM_EGL_LIBRARY", "/nonexistent/libEGL.so.1",
                                                "cannot load /nonexistent/libEGL.so.1"},
                                           Case{"HRISIM_EGL_LIBRARY", "libm.so.6",
                                                "has no eglGetProcAddress"},
                                           Case{"__EGL_VENDOR_LIBRARY_FILENAMES",
                                                "/nonexistent/egl_vendor.json", "EGL"}),
                         [](const ::testing::TestParamInfo<Case>& param) {
                           return std::string(param.index == 0   ? "MissingLibrary"
                                              : param.index == 1 ? "NotAnEglLibrary"
                                                                 : "NoVendorDriver");
                         });

}  // namespace
}  // namespace hrisim::fault
