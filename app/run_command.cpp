#include "run_command.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>

#include "arguments.h"
#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/reports/figures.h"
#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/session.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/net/external_law.h"

namespace hrisim::app {
namespace {

void DrawProgress(double fraction, double realtime_factor) {
  const int width = 40;
  const int filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r[%.*s%*s] %5.1f %%  %6.0fx real time", filled,
               "########################################", width - filled, "", 100.0 * fraction,
               realtime_factor);
  std::fflush(stderr);
}

// The external law's counters for summary.json.
std::string ExternalStatsJson(const net::ExternalStats& s) {
  const nlohmann::json json = {
      {"mode", net::ExternalModeName(s.mode)},
      {"states_published", s.states_published},
      {"commands_received", s.commands_received},
      {"commands_applied", s.commands_applied},
      {"rejected_size", s.rejected_size},
      {"rejected_non_finite", s.rejected_non_finite},
      {"rejected_names", s.rejected_names},
      {"commands_clamped", s.commands_clamped},
      {"unmatched", s.unmatched},
      {"faults", s.faults},
      {"round_trips", s.round_trips},
      {"round_trip_p50_s", s.round_trip_p50},
      {"round_trip_p99_s", s.round_trip_p99},
      {"round_trip_max_s", s.round_trip_max},
  };
  return json.dump();
}

}  // namespace

bool FinishRunOutputs(const hri::Scenario& scenario, hri::Recorder& recorder, double wall,
                      const hri::Session& session, bool figures, const std::string& command) {
  recorder.CloseLog();
  if (figures) {
    hri::FigureOptions figure_options;
    for (int i = 0; i < 3; ++i) figure_options.position_rows[i] = scenario.task.position[i];
    figure_options.title = scenario.name;
    try {
      hri::WriteFigures(recorder.out_dir(), figure_options);
    } catch (const hri::OutputError&) {
      throw;  // the folder cannot take the figures (disk full): no summary, exit 2
    } catch (const std::runtime_error& e) {
      std::cerr << command << ": figures not drawn: " << e.what() << "\n";
    }
  }
  return recorder.Finish(wall, session.arbiter().counters(),
                         hri::DescribeController(session.controller()));
}

CLI::App* AddRunCommand(CLI::App& app, RunOptions& options) {
  CLI::App* cmd = app.add_subcommand("run", "Run a scenario as fast as possible and check it");
  cmd->add_option("scenario", options.scenario, "a scenario file or a name in assets/scenarios")
      ->required()
      ->type_name("SCENARIO");
  cmd->add_option("--out", options.out, "output folder (default runs/<name>-<timestamp>)")
      ->type_name("DIR");
  cmd->add_flag("--no-figures", options.no_figures, "skip the figures (PNG, SVG and PDF)");
  cmd->add_option("--record", options.record,
                  "also record the run as a ROS 2 bag (rosbag2, SQLite3) in this folder")
      ->type_name("DIR");
  cmd->add_flag("--force", options.force,
                "replace the bag in an existing --record folder, or an existing --video file");
  cmd->add_option(
         "--controller", options.controller,
         "the control law instead of the scenario's: " + JoinAlternatives(ControlLawNames(true)))
      ->type_name("TYPE")
      ->check(CLI::IsMember(ControlLawNames(true)));
  cmd->add_option("--domain", options.domain,
                  "DDS domain of an external controller (controller.type: external), 0 to 232 "
                  "(default ROS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232))
      ->type_name("N");
  AddVideoOptions(cmd, options.video);
  return cmd;
}

int RunRunCommand(const RunOptions& options) {
  hri::Scenario scenario;
  std::unique_ptr<hri::Session> session;
  const std::string path = FindScenarioFile(options.scenario);
  if (!std::filesystem::exists(path)) {
    std::cerr << "hrisim run: " << options.scenario << ": "
              << MissingScenarioMessage(options.scenario) << "\n";
    return 2;
  }
  // controller.type: external answers in lockstep over DDS; nothing touches DDS otherwise.
  const auto external = std::make_shared<net::ExternalLink>(
      options.domain >= 0 ? options.domain : net::DefaultDomain(), net::ExternalMode::kLockstep);
  try {
    scenario = hri::LoadScenarioFile(path);
    if (!options.controller.empty()) scenario.controller.type = options.controller;
    session = std::make_unique<hri::Session>(scenario, net::LawsWithExternal(external));
  } catch (const hri::ScenarioError& e) {
    std::cerr << "hrisim run: " << options.scenario << ": " << e.what() << "\n";
    return 2;
  }
  const std::string out_dir = options.out.empty() ? DefaultOutDir(scenario.name) : options.out;
  std::optional<hri::RunBag> bag;
  if (!options.record.empty()) {
    try {
      bag.emplace(options.record, options.force, HRISIM_VERSION, scenario);
    } catch (const hri::BagError& e) {
      std::cerr << "hrisim run: --record: " << e.what() << "\n";
      return 2;
    }
  }
  int video_code = 0;
  std::unique_ptr<VideoOutput> video = VideoOutput::Open(
      options.video, options.force, scenario.robot, scenario.run_time(), "hrisim run", &video_code);
  if (video_code != 0) return video_code;
  try {
    hri::Recorder recorder(scenario, out_dir);
    const bool progress = isatty(STDERR_FILENO) != 0;
    const auto start = std::chrono::steady_clock::now();
    auto elapsed = [&start] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    const long total = session->total_ticks();
    while (!session->done()) {
      session->Tick();
      recorder.Record(session->last());
      if (bag) bag->Record(session->last());
      if (video) video->Offer(*session);
      if (progress && session->ticks() % 500 == 0) {
        DrawProgress(static_cast<double>(session->ticks()) / (total + 1),
                     session->last().t / std::max(elapsed(), 1e-9));
      }
    }
    const double wall = elapsed();
    if (progress) {
      DrawProgress(1.0, session->last().t / std::max(wall, 1e-9));
      std::fprintf(stderr, "\n");
    }
    // summary.json comes last: a folder that cannot take the log or the figures gets none.
    recorder.CloseLog();
    if (bag) {
      try {
        bag->Close(recorder.metrics().ticks, recorder.metrics().trajectory_hash_value());
      } catch (const hri::BagError& e) {
        std::cerr << "hrisim run: --record: " << e.what() << "\n";
        return 2;
      }
    }
    if (video && !video->Close()) return 2;
    const net::ExternalStats external_stats = external->stats();
    if (external_stats.started) {
      recorder.AddSummarySection("external_controller", ExternalStatsJson(external_stats));
    }
    const bool passed =
        FinishRunOutputs(scenario, recorder, wall, *session, !options.no_figures, "hrisim run");
    const hri::RunMetrics& m = recorder.metrics();
    std::printf(
        "%s: %s in %.2f s (%.0fx real time); max position error %.3g m, max orientation "
        "error %.3g deg; results in %s\n",
        scenario.name.c_str(), passed ? "passed" : "FAILED", wall, m.sim_time / wall,
        m.max_position_error, m.max_orientation_error * 180.0 / std::numbers::pi, out_dir.c_str());
    if (video) std::printf("  %s\n", video->Summary().c_str());
    if (external_stats.started) {
      std::printf("  external controller (DDS domain %d) %s\n", external->domain(),
                  net::DescribeExternalStats(external_stats).c_str());
    }
    for (const control::Reflex& reflex : m.reflexes) {
      std::printf("  reflex %s\n", control::DescribeReflex(reflex).c_str());
    }
    for (const hri::Check& c : m.Checks()) {
      if (!c.passed) {
        std::printf("  check %s failed: %.6g (limit %.6g)\n", c.name.c_str(), c.value, c.limit);
      }
    }
    return passed ? 0 : 1;
  } catch (const hri::OutputError& e) {
    std::cerr << "hrisim run: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hrisim::app
