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
  Demo demo(kDomain, {});
  ASSERT_TRUE(demo.started()) << demo.Output();
  EXPECT_NE(demo.Output().find("renderer: off ("), std::string::npos) << demo.Output();

  std::optional<json> status = demo.Status();
  ASSERT_TRUE(status);
  const std::string renderer = (*status)["renderer_status"].get<std::string>();
  std::printf("renderer_status: %s\n", renderer.c_str());
  EXPECT_NE(renderer, "ok");
  EXPECT_NE(renderer.find(GetParam().reason), std::string::npos) << renderer;

  // Sim time advances at the wall clock's pace: the sim thread sleeps until each tick is due and
  // catches up late ticks, so over 4 s only the two status requests' own delays (tens of ms at
  // most on this loaded machine) separate the two clocks: 3 % leaves room for 120 ms.
  const double speed = MeasuredSpeed(demo, 4.0);
  status = demo.Status();
  ASSERT_TRUE(status);
  std::printf("sim time %.3f s, speed over 4 s %.4f, real-time factor %.4f\n",
              (*status)["sim_time"].get<double>(), speed,
              (*status)["realtime_factor"].get<double>());
  EXPECT_NEAR(speed, 1.0, 0.03);
  EXPECT_NEAR((*status)["realtime_factor"].get<double>(), 1.0, 0.03);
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
