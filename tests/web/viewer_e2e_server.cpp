// The viewer for the browser test: an ideal-plant live session, the fake frame source (picks hit
// link_4) and the server on an ephemeral port; prints "PORT <n>", runs until stdin closes.
// Arguments: WEB_ROOT PORT [SCENARIO] [--no-loop] [--token TOKEN]; a finished scenario restarts
// 1 s after its end unless --no-loop; with --token, commands need it (the page is view-only
// without it).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "fake_frame_source.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/viewer_server.h"

int main(int argc, char** argv) {
  using namespace hrisim;
  std::vector<std::string> positional;
  bool loop = true;
  std::string token;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--no-loop") {
      loop = false;
    } else if (arg == "--token" && i + 1 < argc) {
      token = argv[++i];
    } else {
      positional.push_back(arg);
    }
  }
  const std::string web_root = positional.size() > 0 ? positional[0] : HRISIM_WEB_ROOT;
  const int port = positional.size() > 1 ? std::stoi(positional[1]) : 0;
  auto load = [](const std::string& name) -> std::optional<hri::Scenario> {
    if (name == "reflex_test" || name == "loop_test") {  // test scenarios (tests/web/e2e)
      return hri::LoadScenarioFile(std::string(HRISIM_E2E_DIR) + "/" + name + ".yaml");
    }
    if (name != "ideal_tracking" && name != "ideal_push_kq5" && name != "ideal_push_kq0") {
      return std::nullopt;
    }
    hri::Scenario scenario =
        hri::LoadScenarioFile(hri::ResolveAssetPath("scenarios/" + name + ".yaml"));
    // Longer than the test, so that no restart comes between two of its readings (the loop is
    // tested on loop_test).
    scenario.duration = std::max(scenario.duration, 60.0);
    return scenario;
  };
  const std::string first = positional.size() > 2 ? positional[2] : "ideal_tracking";
  const std::optional<hri::Scenario> scenario = load(first);
  if (!scenario) {
    std::cerr << "unknown scenario " << first << "\n";
    return 2;
  }
  hri::LiveSession session(*scenario);
  session.SetLoop(loop, 1.0);
  session.SetRendererStatus("fake frames (test)");
  net::testing::FakeFrameSource frames(&session, 480, 360);
  net::PickedPoint pick;
  pick.link = "link_4";
  pick.point_link = Eigen::Vector3d(0.0, 0.0, 0.1);
  frames.SetPickAnswer(pick);
  net::ViewerOptions options;
  options.port = port;
  options.web_root = web_root;
  options.scenario_names = {"ideal_tracking", "ideal_push_kq5", "ideal_push_kq0", "reflex_test",
                            "loop_test"};
  options.load_scenario = load;
  options.token = token;
  net::ViewerServer server(session, &frames, options);
  session.Start(true);
  server.Start();
  std::cout << "PORT " << server.port() << std::endl;
  std::string line;
  while (std::getline(std::cin, line)) {
  }
  server.Stop();
  session.Stop();
  return 0;
}
