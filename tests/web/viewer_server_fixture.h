// The viewer server test's fixture: a live ideal-plant session, a fake frame source and the
// server on an ephemeral port, with the helpers both halves of the test use.
#pragma once

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "fake_frame_source.h"
#include "hrisim/hri/realtime/realtime.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/viewer_server.h"
#include "reflex_scenario.h"
#include "test_client.h"

namespace hrisim::net::viewer_test {

using nlohmann::json;
using testing::FakeFrameSource;
using testing::Get;
using testing::Post;
using testing::WsClient;
namespace fs = std::filesystem;

inline hri::Scenario LoadScenario(const std::string& name) {
  return hri::LoadScenarioFile(hri::ResolveAssetPath("scenarios/" + name + ".yaml"));
}

using testing::Sleep;
using testing::WaitFor;

// Sends a command and returns its answer (the next "result" or "error"; null on timeout).
inline json WsCommand(WsClient& ws, const std::string& text) {
  EXPECT_TRUE(ws.SendText(text));
  for (int i = 0; i < 2000; ++i) {
    auto m = ws.Read();
    if (!m) return json();
    if (m->opcode != 1) continue;
    json j = json::parse(m->payload);
    if (j["type"] == "result" || j["type"] == "error") return j;
  }
  return json();
}

class ViewerServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    session_ = std::make_unique<hri::LiveSession>(LoadScenario("ideal_tracking"));
    frames_ = std::make_unique<FakeFrameSource>(session_.get());
    session_->Start(true);
  }
  void TearDown() override {
    if (server_) server_->Stop();
    session_->Stop();
  }
  ViewerOptions Options() {
    ViewerOptions o;
    o.port = 0;
    o.web_root = HRISIM_WEB_ROOT;
    o.scenario_names = {"ideal_tracking", "ideal_push_kq5"};
    o.load_scenario = [](const std::string& name) -> std::optional<hri::Scenario> {
      if (name != "ideal_tracking" && name != "ideal_push_kq5") return std::nullopt;
      return LoadScenario(name);
    };
    return o;
  }
  int StartServer(ViewerOptions o, bool with_frames = true) {
    server_ = std::make_unique<ViewerServer>(*session_, with_frames ? frames_.get() : nullptr,
                                             std::move(o));
    server_->Start();
    return server_->port();
  }
  json State(int port) {
    const auto r = Get(port, "/api/state");
    EXPECT_EQ(r.status, 200);
    return json::parse(r.body);
  }
  std::unique_ptr<hri::LiveSession> session_;
  std::unique_ptr<FakeFrameSource> frames_;
  std::unique_ptr<ViewerServer> server_;
};

}  // namespace hrisim::net::viewer_test
