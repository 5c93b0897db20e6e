#include "demo_command.h"

#include <malloc.h>
#include <signal.h>

#include <ctime>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <string>

#include "arguments.h"
#include "hrisim/hri/realtime/idle_poller.h"
#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/net/external_law.h"
#include "hrisim/net/viewer_server.h"
#include "hrisim/view/camera.h"

namespace hrisim::app {
namespace {

std::string FindScenario(const std::string& name) {
  if (name.empty()) {
    const std::string case1 = hri::ResolveAssetPath("scenarios/case1.yaml");
    if (std::filesystem::exists(case1)) return case1;
    return hri::ResolveAssetPath("scenarios/ideal_tracking.yaml");
  }
  return FindScenarioFile(name);
}

}  // namespace

std::string DemoToken(const DemoOptions& options) {
  if (options.no_token) {
    if (!net::IsLoopbackBind(options.bind)) {
      throw ArgumentError(
          "--no-token: allowed only with a loopback --bind (127.0.0.0/8, ::1 or "
          "localhost), got --bind " +
          options.bind + "; give --token TOKEN or leave both out for a random one");
    }
    return "";
  }
  if (options.token.empty()) return net::MakeViewerToken();
  if (const std::string error = net::CheckViewerToken(options.token); !error.empty()) {
    throw ArgumentError("--token: " + error);
  }
  return options.token;
}

bool ParsePictureSize(const std::string& text, int& width, int& height) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos || x == 0 || x + 1 >= text.size()) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i != x && (text[i] < '0' || text[i] > '9')) return false;
  }
  if (x > 4 || text.size() - x - 1 > 4) return false;
  width = std::stoi(text.substr(0, x));
  height = std::stoi(text.substr(x + 1));
  return width >= view::kMinPictureWidth && width <= view::kMaxPictureWidth &&
         height >= view::kMinPictureHeight && height <= view::kMaxPictureHeight;
}

CLI::App* AddDemoCommand(CLI::App& app, DemoOptions& options) {
  CLI::App* cmd = app.add_subcommand("demo", "Run a live, real-time session with DDS and viewer");
  cmd->add_option("scenario", options.scenario,
                  "a scenario file or a name in assets/scenarios (default case1)")
      ->type_name("SCENARIO");
  cmd->add_option("--port", options.port, "viewer port, 1 to 65535 (default 8080)")
      ->check(CLI::Range(1, 65535))
      ->type_name("PORT");
  cmd->add_option("--bind", options.bind, "viewer address (default 127.0.0.1)")
      ->type_name("ADDRESS");
  CLI::Option* token =
      cmd->add_option("--token", options.token,
                      "the token the viewer's commands need, 16 to 256 characters of A-Z a-z 0-9 "
                      "_ - (default: a random one; the printed URL carries it)")
          ->type_name("TOKEN");
  cmd->add_flag("--no-token", options.no_token,
                "no token: anyone who reaches the viewer may drive (loopback --bind only)")
      ->excludes(token);
  cmd->add_option("--domain", options.domain,
                  "DDS domain, 0 to 232 (default ROS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232))
      ->type_name("N");
  cmd->add_flag("--no-render", options.no_render, "run without the renderer");
  cmd->add_option("--controller", options.controller,
                  "the control law of every scenario: " + JoinAlternatives(ControlLawNames(true)) +
                      " (default: the scenario's)")
      ->type_name("TYPE")
      ->check(CLI::IsMember(ControlLawNames(true)));
  cmd->add_flag("--no-loop", options.no_loop,
                "hold at the end of the scenario (default: restart it 2 s after its end)");
  cmd->add_flag("--idle-poll", options.idle_poll,
                "keep every CPU out of its idle halt with a lowest-priority spinning thread "
                "(uses all idle CPU time; cuts tick lateness on virtual machines)");
  cmd->add_option("--size", options.size,
                  "first picture size, 160x120 to 1920x1080, until the page asks for its own "
                  "(default 640x480)")
      ->type_name("WxH");
  cmd->add_option("--msaa", options.msaa,
                  "anti-aliasing samples per pixel, 0 to 8 (default 1: one sample, a post-process "
                  "pass smooths the edges and planar shadows fall on the table, cheap on a CPU; 0: "
                  "no smoothing); 2 to 8 also draw the shadow map, so the arm shades itself: for a "
                  "GPU, since on a CPU rasteriser 4 samples cost about 3 times the default frame")
      ->check(CLI::Range(0, 8))
      ->type_name("N");
  cmd->add_option("--jpeg-quality", options.jpeg_quality, "JPEG quality, 1 to 100 (default 85)")
      ->check(CLI::Range(1, 100))
      ->type_name("Q");
  cmd->add_option("--joint-state-rate", options.joint_state_rate_hz,
                  "rt/hrisim/joint_states rate, Hz (default 100, up to the control rate)")
      ->type_name("HZ");
  cmd->add_option("--status-rate", options.status_rate_hz, "rt/hrisim/status rate, Hz (default 20)")
      ->type_name("HZ");
  cmd->add_option("--record", options.record,
                  "record the session's joint states and tool wrench as a ROS 2 bag (rosbag2, "
                  "SQLite3) in this folder")
      ->type_name("BAG");
  cmd->add_flag("--force", options.force, "replace the bag in an existing --record folder");
  cmd->add_option("--twist-topic", options.twist_topic,
                  "also drive the tool from unstamped geometry_msgs/Twist on this ROS 2 topic "
                  "(world frame), e.g. /spacenav/twist or /cmd_vel")
      ->type_name("NAME");
  return cmd;
}

int RunDemoCommand(const DemoOptions& options) {
#ifdef __GLIBC__
  // A fixed mmap threshold (glibc raises it after each free of an mmapped block, up to 32 MiB):
  // the renderer's and the encoder's large buffers are then mapped and unmapped whole instead of
  // fragmenting the arenas. A 240 s soak: RSS flat at 117 MiB instead of 145 MiB creeping by
  // about 0.35 MiB a minute.
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
  // Block the stop signals before any thread starts (threads inherit the mask); the main
  // thread takes them with sigwait: no work in a signal handler.
  const sigset_t signals = BlockStopSignals();

  DemoOptions demo = options;  // with the token it uses
  try {
    demo.token = DemoToken(options);
  } catch (const ArgumentError& e) {
    std::cerr << "hrisim demo: " << e.what() << "\n";
    return 2;
  } catch (const std::runtime_error& e) {  // no random token
    std::cerr << "hrisim demo: " << e.what() << "\n";
    return 1;
  }
  int width = 0, height = 0;
  if (!ParsePictureSize(options.size, width, height)) {
    std::cerr << "hrisim demo: --size: '" << options.size
              << "' is not WIDTHxHEIGHT within 160x120 to 1920x1080\n";
    return 2;
  }
  const std::string path = FindScenario(options.scenario);
  if (!std::filesystem::exists(path)) {
    std::cerr << "hrisim demo: " << options.scenario << ": "
              << MissingScenarioMessage(options.scenario) << "\n";
    return 2;
  }
  hri::Scenario scenario;
  std::unique_ptr<hri::LiveSession> session;
  const int domain = options.domain >= 0 ? options.domain : net::DefaultDomain();
  // controller.type: external in real time: the newest answer, never a wait on the sim thread.
  const auto external = std::make_shared<net::ExternalLink>(domain, net::ExternalMode::kRealtime);
  try {
    scenario = hri::LoadScenarioFile(path);
    if (!options.controller.empty()) scenario.controller.type = options.controller;
    session = std::make_unique<hri::LiveSession>(scenario, net::LawsWithExternal(external));
  } catch (const hri::ScenarioError& e) {
    std::cerr << "hrisim demo: " << path << ": " << e.what() << "\n";
    return 2;
  }
  net::DdsOptions dds;
  dds.domain = domain;
  dds.joint_state_rate_hz = options.joint_state_rate_hz;
  dds.status_rate_hz = options.status_rate_hz;
  dds.twist_topic = options.twist_topic;
  std::unique_ptr<net::DdsBridge> bridge;
  std::vector<std::unique_ptr<DemoService>> services;
  try {
    bridge = std::make_unique<net::DdsBridge>(*session, dds);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hrisim demo: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hrisim demo: DDS: " << e.what() << "\n";
    return 1;
  }
  try {
    services = StartDemoServices(*session, demo);
  } catch (const std::exception& e) {
    std::cerr << "hrisim demo: " << e.what() << "\n";
    return 1;
  }
  std::unique_ptr<hri::LiveBag> bag;
  if (!options.record.empty()) {
    try {
      hri::LiveBagOptions bag_options;
      bag_options.joint_state_rate_hz = std::min(100.0, options.joint_state_rate_hz);
      bag_options.status_rate_hz = options.status_rate_hz;
      bag = std::make_unique<hri::LiveBag>(*session, options.record, options.force, HRISIM_VERSION,
                                           bag_options);
    } catch (const hri::BagError& e) {
      std::cerr << "hrisim demo: --record: " << e.what() << "\n";
      return 2;
    }
  }
  // Before the sim thread starts, so that its first timer wake-up finds its CPU awake.
  std::unique_ptr<hri::IdlePoller> idle_poller;
  if (options.idle_poll) idle_poller = std::make_unique<hri::IdlePoller>();
  session->SetLoop(!options.no_loop);
  session->Start(/*realtime=*/true);
  std::cout << "hrisim demo: scenario " << scenario.name << " (" << path << "), real time, "
            << "control period " << scenario.control_period * 1e3 << " ms, "
            << (options.no_loop ? "holds at its end" : "restarts 2 s after its end") << "\n"
            << "  DDS domain " << dds.domain << ": pushes on rt/hrisim/push and rt/hrisim/wrench; "
            << "rt/hrisim/joint_states at " << dds.joint_state_rate_hz
            << " Hz, rt/hrisim/status at " << dds.status_rate_hz << " Hz\n"
            << "  teleoperation: targets on rt/hrisim/target, twists on rt/hrisim/target_twist"
            << (dds.twist_topic.empty() ? std::string()
                                        : " and " + net::TwistTopicDdsName(dds.twist_topic))
            << "; the tool wrench on rt/hrisim/tool_wrench\n";
  if (scenario.controller.type == "external") {
    std::cout << "  external controller: states on rt/hrisim/controller/joint_states, answers on "
                 "rt/hrisim/joint_command (docs/EXTERNAL_CONTROLLER.md)\n";
  }
  for (const auto& service : services) std::cout << "  " << service->Describe() << "\n";
  if (bag) std::cout << "  recording: a ROS 2 bag in " << bag->dir() << "\n";
  if (idle_poller) std::cout << "  " << idle_poller->status() << "\n";
  if (services.empty()) {
    std::cout << "  viewer: not built yet (would serve http://" << options.bind << ":"
              << options.port << "/" << (options.no_render ? ", without pictures" : "") << ")\n";
  }
  std::cout << "  Ctrl-C stops it\n" << std::flush;

  // The main thread waits for Ctrl-C and reports each reflex on the terminal, one line an event.
  int signal_number = 0;
  std::optional<control::Reflex> reported;
  while (true) {
    const timespec poll{0, 100'000'000};
    signal_number = sigtimedwait(&signals, nullptr, &poll);
    if (signal_number == SIGINT || signal_number == SIGTERM) break;
    const std::shared_ptr<const hri::Snapshot> now = session->Latest();
    const std::optional<control::Reflex> reflex = now ? now->reflex : std::nullopt;
    const bool same =
        reflex && reported && reflex->name == reported->name && reflex->t == reported->t;
    if (reflex && !same) {
      std::cout << "hrisim demo: reflex " << control::DescribeReflex(*reflex)
                << "; the arm is stopped until a reset\n"
                << std::flush;
    }
    reported = reflex;
  }

  session->Stop();
  idle_poller.reset();
  if (bag) {
    try {
      bag->Stop();
    } catch (const hri::BagError& e) {
      std::cerr << "hrisim demo: --record: " << e.what() << "\n";
    }
  }
  const std::shared_ptr<const hri::Snapshot> last = session->Latest();
  const hri::PushCounters totals = session->run_push_counters();
  const hri::LatenessStats lateness = session->lateness();
  // In reverse order of creation: the viewer stops before the renderer whose frames it reads.
  while (!services.empty()) services.pop_back();
  const net::BridgeStats stats = bridge->stats();
  bridge.reset();
  std::cout << "hrisim demo: stopped by " << (signal_number == SIGINT ? "SIGINT" : "SIGTERM")
            << " at sim time " << std::fixed << std::setprecision(3) << last->sim_time
            << " s; pushes accepted " << totals.accepted << ", applied " << totals.applied
            << ", rejected " << totals.rejected_total() << " (in " << last->segment + 1
            << (last->segment == 0 ? " session" : " sessions") << ")"
            << "; DDS samples " << stats.push_samples + stats.wrench_samples
            << "; tick lateness p99 " << lateness.p99 * 1e3 << " ms, max " << lateness.max * 1e3
            << " ms\n";
  if (const net::ExternalStats e = external->stats(); e.started) {
    std::cout << "hrisim demo: external controller " << net::DescribeExternalStats(e) << "\n";
  }
  return 0;
}

}  // namespace hrisim::app
