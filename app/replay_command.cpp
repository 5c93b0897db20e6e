#include "replay_command.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "arguments.h"
#include "hrisim/hri/reports/replay.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/net/external_law.h"
#include "run_command.h"

namespace hrisim::app {
namespace {
namespace fs = std::filesystem;

// An output path that exists is refused unless --force; the message names it.
bool Refused(const std::string& what, const std::string& path, bool force) {
  std::error_code ec;
  if (force || !fs::exists(path, ec)) return false;
  std::cerr << "hrisim replay: " << what << ": " << path
            << " exists already (give --force to replace it)\n";
  return true;
}

}  // namespace

CLI::App* AddReplayCommand(CLI::App& app, ReplayOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "replay", "Run a recorded session again from its inputs at their ticks (bit-identical)");
  cmd->add_option("bag", options.bag, "the recording: a bag folder of hrisim demo/run --record")
      ->required()
      ->type_name("DIR");
  cmd->add_option("--out", options.out, "output folder (default runs/replay-<name>-<timestamp>)")
      ->type_name("DIR2");
  cmd->add_flag("--realtime", options.realtime, "pace the ticks to the wall clock");
  cmd->add_flag("--no-figures", options.no_figures, "skip the figures (PNG, SVG and PDF)");
  cmd->add_option("--to-scenario", options.to_scenario,
                  "also write the recorded session as a scenario that `hrisim run` reproduces")
      ->type_name("FILE.yaml");
  cmd->add_option("--segment", options.segment,
                  "which recorded session --to-scenario writes (1 = the first; a reset or "
                  "scenario change starts the next)")
      ->type_name("N")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--margin", options.margin,
                  "per cent added to each recorded maximum in the expect block, 0..1000")
      ->type_name("PCT")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_flag("--force", options.force,
                "replace an existing --out folder, --to-scenario file or --video file");
  cmd->add_option("--domain", options.domain,
                  "DDS domain of the external controller of a session recorded with "
                  "controller.type: external (start it first), 0 to 232 (default ROS_DOMAIN_ID, "
                  "else 0)")
      ->check(CLI::Range(0, 232))
      ->type_name("N");
  AddVideoOptions(cmd, options.video);
  return cmd;
}

int RunReplayCommand(const ReplayOptions& options) {
  hri::Recording recording;
  try {
    recording = hri::LoadRecording(options.bag);
  } catch (const hri::BagError& e) {
    std::cerr << "hrisim replay: " << e.what() << "\n";
    return 2;
  }
  const std::size_t segments = recording.segments.size();
  if (!options.to_scenario.empty() && static_cast<std::size_t>(options.segment) > segments) {
    std::cerr << "hrisim replay: --segment: " << options.segment << " is not in 1.." << segments
              << " (the recorded sessions)\n";
    return 2;
  }
  const std::string name = recording.segments.front().scenario->name;
  const std::string out_dir = options.out.empty() ? DefaultOutDir("replay-" + name) : options.out;
  if (Refused("--out", out_dir, options.force)) return 2;
  if (!options.to_scenario.empty() &&
      Refused("--to-scenario", options.to_scenario, options.force)) {
    return 2;
  }
  double recorded_time = 0.0;  // s of sim time, every session one after the other
  for (const hri::RecordedSegment& s : recording.segments) {
    recorded_time += static_cast<double>(s.ticks) * s.scenario->control_period;
  }
  int video_code = 0;
  std::unique_ptr<VideoOutput> video =
      VideoOutput::Open(options.video, options.force, recording.segments.front().scenario->robot,
                        recorded_time, "hrisim replay", &video_code);
  if (video_code != 0) return video_code;
  double time_offset = 0.0;  // sim time of the sessions before the current one
  // One output folder a recorded session: DIR2 itself when there is one, else DIR2/<k>-<name>.
  auto segment_dir = [&](std::size_t k) {
    if (segments == 1) return out_dir;
    return (fs::path(out_dir) /
            (std::to_string(k + 1) + "-" + recording.segments[k].scenario->name))
        .string();
  };
  std::unique_ptr<hri::Recorder> recorder;
  std::vector<hri::RunMetrics> metrics;
  bool all_passed = true;
  const auto start = std::chrono::steady_clock::now();
  auto segment_start = start;
  auto elapsed = [](std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
  };
  // A session recorded with controller.type: external replays against the external controller,
  // in lockstep on --domain (bit-identical when the controller answers as it did; a recording of
  // a real-time session took the answers as they came, which no replay reproduces).
  const auto external = std::make_shared<net::ExternalLink>(
      options.domain >= 0 ? options.domain : net::DefaultDomain(), net::ExternalMode::kLockstep);
  hri::Replayer replayer(recording, net::LawsWithExternal(external));
  try {
    replayer.Run(
        [&](const hri::Session& session, std::size_t k) {
          recorder = std::make_unique<hri::Recorder>(session.scenario(), segment_dir(k));
          segment_start = std::chrono::steady_clock::now();
        },
        [&](const hri::Session& session, std::size_t) {
          recorder->Record(session.last());
          if (video) video->Offer(session, time_offset);
        },
        [&](const hri::Session& session, std::size_t) {
          time_offset += static_cast<double>(session.ticks()) * session.scenario().control_period;
          const bool passed =
              FinishRunOutputs(session.scenario(), *recorder, elapsed(segment_start), session,
                               !options.no_figures, "hrisim replay");
          all_passed = all_passed && passed;
          metrics.push_back(recorder->metrics());
          recorder.reset();
        },
        options.realtime);
  } catch (const hri::ScenarioError& e) {
    std::cerr << "hrisim replay: " << options.bag
              << ": a recorded session cannot be built: " << e.what() << "\n";
    return 2;
  } catch (const hri::OutputError& e) {
    std::cerr << "hrisim replay: " << e.what() << "\n";
    return 2;
  }
  if (video && !video->Close()) return 2;
  const double wall = elapsed(start);
  const std::string hash = hri::TrajectoryHash::Hex(replayer.trajectory_hash());
  const bool compared = recording.trajectory_hash.has_value();
  const bool identical = compared && *recording.trajectory_hash == replayer.trajectory_hash();
  {
    std::ofstream json(fs::path(out_dir) / "replay.json");
    json << "{\n  \"recording\": \"" << options.bag << "\",\n  \"recorded_by\": \"hrisim "
         << recording.version << "\",\n  \"segments\": " << segments
         << ",\n  \"ticks\": " << replayer.ticks() << ",\n  \"trajectory_hash\": \"" << hash
         << "\",\n  \"recorded_trajectory_hash\": "
         << (compared ? "\"" + hri::TrajectoryHash::Hex(*recording.trajectory_hash) + "\""
                      : std::string("null"))
         << ",\n  \"identical\": " << (identical ? "true" : "false")
         << ",\n  \"recording_exact\": " << (recording.exact ? "true" : "false")
         << ",\n  \"wall_time_s\": " << wall << "\n}\n";
    if (!json) {
      std::cerr << "hrisim replay: " << (fs::path(out_dir) / "replay.json").string()
                << ": cannot be written\n";
      return 2;
    }
  }
  if (!options.to_scenario.empty()) {
    const std::size_t k = static_cast<std::size_t>(options.segment - 1);
    const std::string text = hri::ScenarioFromSegment(
        recording.segments[k], metrics[k], options.margin / 100.0,
        "made by hrisim replay from " + options.bag + ", recorded session " +
            std::to_string(k + 1) + " of " + std::to_string(segments));
    std::ofstream file(options.to_scenario);
    file << text;
    file.close();
    if (!file) {
      std::cerr << "hrisim replay: --to-scenario: " << options.to_scenario
                << ": cannot be written\n";
      return 2;
    }
  }
  std::printf(
      "%s: %ld ticks in %zu recorded session%s replayed in %.2f s; trajectory_hash %s, %s%s; "
      "results in %s%s%s\n",
      options.bag.c_str(), replayer.ticks(), segments, segments == 1 ? "" : "s", wall, hash.c_str(),
      compared
          ? (identical
                 ? "identical to the recording"
                 : ("the recording has " + hri::TrajectoryHash::Hex(*recording.trajectory_hash))
                       .c_str())
          : "the recording has no hash (it did not end normally)",
      all_passed ? "" : " (a scenario check failed: see summary.json)", out_dir.c_str(),
      options.to_scenario.empty() ? "" : "; scenario in ", options.to_scenario.c_str());
  if (video) std::printf("  %s\n", video->Summary().c_str());
  return identical ? 0 : 1;
}

}  // namespace hrisim::app
