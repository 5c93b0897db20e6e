// `hrisim compare`: the control laws side by side on the same pushes (docs/CONTROLLERS.md).
#include "compare_command.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>

#include "arguments.h"
#include "hrisim/control/control_law.h"
#include "hrisim/hri/reports/figures.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/session.h"
#include "hrisim/hri/simulation/session_input.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/net/external_law.h"

extern char** environ;

namespace hrisim::app {
namespace {

namespace fs = std::filesystem;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// The push set: the held arm of case 1 among its obstacles, one push from kPushStart for
// kPushDuration, then kRecoveryWindow to recover.
constexpr double kPushStart = 0.5, kPushDuration = 1.0, kRecoveryWindow = 3.0;
// Recovered: the tool within these bounds of its reference for the rest of the run.
constexpr double kRecoveredPosition = 0.001;   // m
constexpr double kRecoveredOrientation = 0.5;  // deg
// "After the pushes" starts this long after the last one ends (s).
constexpr double kSettleTime = 1.0;
// The run whose time series the figure shows.
constexpr const char* kFigureRun = "elbow 50 N step";
// Wall s an external run waits for the answer to one state (its controller starts with the run).
constexpr double kExternalTimeout = 10.0;
// Wall s an external controller gets to exit once its run has ended, before SIGTERM, then SIGKILL.
constexpr double kExternalExitWait = 5.0, kExternalTermWait = 2.0;

struct RunSpec {
  std::string name;  // "case1", "elbow 20 N step", ...
  std::string law;   // registry name
  hri::PlantKind plant = hri::PlantKind::kBullet;
  hri::Scenario scenario;
};

struct RunResult {
  bool ok = false;
  std::string error;
  double max_during = 0.0, rms_during = 0.0, max_after = 0.0, rms_after = 0.0;  // m
  double max_orientation = 0.0;                                                 // deg
  double yield_per_newton = 0.0;  // m/N along the push, mean over the run's pushes
  double recovery = -1.0;         // s after the last push; < 0: not within the run
  long contact_ticks = 0, tool_contact_ticks = 0;
  std::string reflex;
  std::uint64_t trajectory_hash = 0;  // of q and dq of every tick (summary.json's)
  double wall = 0.0;
  std::vector<double> t, error_series, yield_series;  // the figure's run only: s, m, m
};

const char* PlantName(hri::PlantKind plant) {
  return plant == hri::PlantKind::kBullet ? "bullet" : "ideal";
}

// `session` run to its end, measured (`result`'s figures filled; throws what the ticks throw).
void MeasureSession(hri::Session& session, bool keep_series, RunResult& result) {
  {
    const control::RobotModel& model = session.model();
    control::ModelData data;
    const hri::Scenario& s = session.scenario();
    double push_end = 0.0;
    for (const hri::ScriptedPush& p : s.pushes) push_end = std::max(push_end, p.start + p.duration);
    // Where each push's point was when it began (world, m), filled as the run reaches it.
    std::vector<std::optional<Eigen::Vector3d>> origin(s.pushes.size());
    std::vector<double> largest_yield(s.pushes.size(), 0.0);
    const auto point_of = [&](const hri::ScriptedPush& p) {
      const int link = model.LinkIndex(p.link);
      return Eigen::Vector3d(data.link_pose_world[link] * p.point);
    };
    const std::vector<int> rows = s.task.row_indices();
    double sum_during = 0.0, sum_after = 0.0;
    long n_during = 0, n_after = 0;
    double last_outside = -1.0;  // sim time of the last tick outside the recovered bounds
    hri::TrajectoryHash hash;
    while (!session.done()) {
      session.Tick();
      const hri::TickRecord& r = session.last();
      hash.Add(r.q, r.dq);
      double e2 = 0.0;
      for (const int row : rows) {
        if (row < 3) e2 += r.position_error[row] * r.position_error[row];
      }
      const double e = std::sqrt(e2);
      const double orientation = s.task.orientation ? r.orientation_error * kRadToDeg : 0.0;
      result.max_orientation = std::max(result.max_orientation, orientation);
      if (r.t > push_end && r.t < push_end + kSettleTime) {
        if (e > kRecoveredPosition || orientation > kRecoveredOrientation) last_outside = r.t;
      } else if (r.t <= push_end) {
        result.max_during = std::max(result.max_during, e);
        sum_during += e2;
        ++n_during;
      } else {
        result.max_after = std::max(result.max_after, e);
        sum_after += e2;
        ++n_after;
        if (e > kRecoveredPosition || orientation > kRecoveredOrientation) last_outside = r.t;
      }
      result.contact_ticks += r.contact;
      result.tool_contact_ticks += r.tool_contact;
      if (r.new_reflex && result.reflex.empty()) result.reflex = r.new_reflex->name;
      ForwardKinematics(model, data, r.q);
      double yield_now = 0.0;  // of the first push's point, from its start to the run's end
      for (std::size_t i = 0; i < s.pushes.size(); ++i) {
        const hri::ScriptedPush& p = s.pushes[i];
        if (r.t < p.start) continue;
        if (!origin[i]) origin[i] = point_of(p);
        const double force = p.force.norm();
        if (force <= 0.0) continue;
        const double along = (point_of(p) - *origin[i]).dot(p.force / force);
        if (i == 0) yield_now = along;
        if (r.t <= p.start + p.duration)
          largest_yield[i] = std::max(largest_yield[i], along / force);
      }
      if (keep_series) {
        result.t.push_back(r.t);
        result.error_series.push_back(e);
        result.yield_series.push_back(yield_now);
      }
    }
    result.rms_during = n_during ? std::sqrt(sum_during / n_during) : 0.0;
    result.rms_after = n_after ? std::sqrt(sum_after / n_after) : 0.0;
    double sum_yield = 0.0;
    int pushes_with_force = 0;
    for (std::size_t i = 0; i < s.pushes.size(); ++i) {
      if (s.pushes[i].force.norm() <= 0.0) continue;
      sum_yield += largest_yield[i];
      ++pushes_with_force;
    }
    result.yield_per_newton = pushes_with_force ? sum_yield / pushes_with_force : 0.0;
    const double end = session.last().t;
    result.recovery = last_outside < 0.0                ? 0.0
                      : end - last_outside < 0.1 - 1e-9 ? -1.0
                                                        : last_outside - push_end;
    result.trajectory_hash = hash.value();
    result.ok = true;
  }
}

// The run of a built-in law's `spec`, measured.
RunResult Measure(const RunSpec& spec, bool keep_series) {
  RunResult result;
  const auto start = std::chrono::steady_clock::now();
  try {
    hri::Session session(spec.scenario);
    MeasureSession(session, keep_series, result);
  } catch (const std::exception& e) {
    result.error = e.what();
  }
  result.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

// A controller in its own process group, its output in a log file; stopped (SIGTERM, then SIGKILL)
// if it has not exited when Stop is called.
class ControllerProcess {
 public:
  // Runs `command` with sh, ROS_DOMAIN_ID=`domain`; throws std::runtime_error when it cannot.
  ControllerProcess(const std::string& command, int domain, const std::string& log) {
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attributes, 0);
    std::vector<std::string> environment;
    for (char** e = environ; *e != nullptr; ++e) {
      if (std::string(*e).rfind("ROS_DOMAIN_ID=", 0) != 0) environment.emplace_back(*e);
    }
    environment.push_back("ROS_DOMAIN_ID=" + std::to_string(domain));
    std::vector<char*> envp;
    for (std::string& e : environment) envp.push_back(e.data());
    envp.push_back(nullptr);
    std::string shell = "/bin/sh", dash_c = "-c", text = command;
    char* argv[] = {shell.data(), dash_c.data(), text.data(), nullptr};
    const int rc = posix_spawn(&pid_, "/bin/sh", &files, &attributes, argv, envp.data());
    posix_spawn_file_actions_destroy(&files);
    posix_spawnattr_destroy(&attributes);
    if (rc != 0) throw std::runtime_error("cannot start '" + command + "': " + std::strerror(rc));
  }
  ~ControllerProcess() { Stop(); }
  ControllerProcess(const ControllerProcess&) = delete;
  ControllerProcess& operator=(const ControllerProcess&) = delete;

  // Waits up to kExternalExitWait s for it to exit, then ends its group.
  void Stop() {
    if (pid_ <= 0) return;
    if (!WaitExit(kExternalExitWait)) {
      kill(-pid_, SIGTERM);
      if (!WaitExit(kExternalTermWait)) {
        kill(-pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
      }
    }
    pid_ = 0;
  }

 private:
  bool WaitExit(double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    do {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    } while (std::chrono::steady_clock::now() < until);
    return false;
  }
  pid_t pid_ = 0;
};

// `v` with every digit a double carries, for a command line.
std::string Exact(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// The shipped example controller beside this hrisim ("" when it is not there).
std::string ExampleControllerPath() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const fs::path example = self.parent_path() / "hrisim_external_controller";
  return fs::is_regular_file(example, ec) ? example.string() : "";
}

// The run of an external law's `spec`, measured: a lockstep link on `domain`, the session, and
// its controller started with it (`command`, or the example with the session's matched joint
// gains), its output in `log`.
RunResult MeasureExternal(const RunSpec& spec, bool keep_series, const std::string& command,
                          int domain, const std::string& log) {
  RunResult result;
  const auto start = std::chrono::steady_clock::now();
  try {
    std::optional<ControllerProcess> controller;
    {
      const auto link = std::make_shared<net::ExternalLink>(domain, net::ExternalMode::kLockstep);
      hri::Session session(spec.scenario, net::LawsWithExternal(link));
      std::string line = command;
      if (line.empty()) {
        const control::JointImpedanceGains& gains = session.controller().options().joint;
        line = hri::ShellQuote(ExampleControllerPath()) + " --domain " + std::to_string(domain) +
               " --once --quiet --stiffness";
        for (int j = 0; j < control::kDof; ++j) line += " " + Exact(gains.stiffness[j]);
        line += " --damping";
        for (int j = 0; j < control::kDof; ++j) line += " " + Exact(gains.damping[j]);
      }
      controller.emplace(line, domain, log);
      MeasureSession(session, keep_series, result);
    }  // the link goes: an example run with --once exits
    controller->Stop();
  } catch (const std::exception& e) {
    result.ok = false;
    result.error = e.what();
  }
  result.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

// The held arm of case 1 with one push on `link` of `force` N along +y (world).
hri::Scenario PushScenario(const hri::Scenario& case1, const std::string& link, double force,
                           hri::PushProfile profile) {
  hri::Scenario s = case1;
  s.trajectory = hri::Trajectory();
  s.pushes.clear();
  s.duration = kPushStart + kPushDuration + kRecoveryWindow;
  const control::RobotModel model = control::RobotModel::FromUrdfFile(case1.robot.urdf);
  hri::ScriptedPush push;
  push.start = kPushStart;
  push.duration = kPushDuration;
  push.profile = profile;
  push.link = link;
  push.point = model.joints()[model.LinkIndex(link)].link_inertia.com;
  push.force = Eigen::Vector3d(0.0, force, 0.0);
  s.pushes.push_back(push);
  return s;
}

// The external law's curves dashed: they may lie on another law's (the example's joint impedance).
const char* Dashes(const std::string& law) { return law == "external" ? " dt 2" : ""; }

std::string Fixed(double v, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << v;
  return out.str();
}

}  // namespace

CLI::App* AddCompareCommand(CLI::App& app, CompareOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Run every control law on the case studies and a push set, on both plants, side by side");
  cmd->add_option("--out", options.out, "output folder (default runs/compare-<timestamp>)")
      ->type_name("DIR");
  cmd->add_option("--law", options.laws,
                  "a law to compare, " + JoinAlternatives(ControlLawNames(true)) +
                      " (repeatable; default: the built-in ones)")
      ->type_name("LAW")
      ->check(CLI::IsMember(ControlLawNames(true)));
  cmd->add_option("--plant", options.plants, "bullet or ideal (repeatable; default both)")
      ->type_name("PLANT")
      ->check(CLI::IsMember({"bullet", "ideal"}));
  cmd->add_option("-j,--jobs", options.jobs, "runs at once, 1 to 64 (default: the cores)")
      ->type_name("N")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--no-figures", options.no_figures, "skip the figure");
  cmd->add_option("--external-command", options.external_command,
                  "the controller of --law external, run by sh for each run with ROS_DOMAIN_ID "
                  "set (default: the shipped hrisim_external_controller with each run's matched "
                  "joint gains)")
      ->type_name("CMD");
  cmd->add_option("--domain", options.domain,
                  "DDS domain of the external runs, 0 to 232 (default ROS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232))
      ->type_name("N");
  return cmd;
}

int RunCompareCommand(const CompareOptions& options) {
  std::vector<std::string> laws = options.laws;
  if (laws.empty())
    laws.assign(std::begin(control::kBuiltinControlLaws), std::end(control::kBuiltinControlLaws));
  std::vector<hri::PlantKind> plants;
  for (const std::string& p : options.plants) {
    plants.push_back(p == "ideal" ? hri::PlantKind::kIdeal : hri::PlantKind::kBullet);
  }
  if (plants.empty()) plants = {hri::PlantKind::kBullet, hri::PlantKind::kIdeal};
  std::vector<std::pair<std::string, hri::Scenario>> bases;
  try {
    for (const char* name : {"case1", "case2", "case3"}) {
      bases.emplace_back(name, hri::LoadScenarioFile(FindScenarioFile(name)));
    }
    const hri::Scenario case1 = bases[0].second;  // a copy: bases grows below
    for (const char* part : {"elbow", "wrist"}) {
      for (const double force : {20.0, 50.0}) {
        for (const hri::PushProfile profile :
             {hri::PushProfile::kStep, hri::PushProfile::kHalfSine}) {
          const std::string name = std::string(part) + " " + Fixed(force, 0) + " N " +
                                   (profile == hri::PushProfile::kStep ? "step" : "half-sine");
          bases.emplace_back(
              name, PushScenario(case1, part == std::string("elbow") ? "link_4" : "link_6", force,
                                 profile));
        }
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "hrisim compare: " << e.what() << "\n";
    return 2;
  }
  std::vector<RunSpec> specs;
  for (const hri::PlantKind plant : plants) {
    for (const auto& [name, base] : bases) {
      for (const std::string& law : laws) {
        RunSpec spec{name, law, plant, base};
        spec.scenario.plant = plant;
        spec.scenario.controller.type = law;
        if (law == "external") spec.scenario.controller.external.timeout = kExternalTimeout;
        spec.scenario.expect = hri::Expectations();
        spec.scenario.regression = hri::Expectations();
        specs.push_back(std::move(spec));
      }
    }
  }
  const bool external = std::find(laws.begin(), laws.end(), "external") != laws.end();
  if (external && options.external_command.empty() && ExampleControllerPath().empty()) {
    std::cerr << "hrisim compare: --law external: the example controller "
                 "hrisim_external_controller is not beside this hrisim; give --external-command\n";
    return 2;
  }
  const int domain = options.domain >= 0 ? options.domain : net::DefaultDomain();
  const std::string out_dir = options.out.empty() ? DefaultOutDir("compare") : options.out;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::cerr << "hrisim compare: --out: cannot create " << out_dir << ": " << ec.message() << "\n";
    return 2;
  }
  const int jobs = options.jobs > 0
                       ? options.jobs
                       : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::vector<RunResult> results(specs.size());
  const bool progress = isatty(STDERR_FILENO) != 0;
  std::atomic<std::size_t> next{0}, done{0};
  const auto start = std::chrono::steady_clock::now();
  // The built-in laws' runs on `jobs` threads; the external runs one after the other on their own
  // thread (they share the DDS domain), each with its controller's output in external/K.log.
  std::vector<std::size_t> builtin_runs, external_runs;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    (specs[i].law == "external" ? external_runs : builtin_runs).push_back(i);
  }
  const auto finished_one = [&] {
    const std::size_t finished = ++done;
    if (progress) {
      std::fprintf(stderr, "\rhrisim compare: %zu of %zu runs", finished, specs.size());
    }
  };
  std::vector<std::thread> workers;
  for (int w = 0; w < std::min<int>(jobs, static_cast<int>(builtin_runs.size())); ++w) {
    workers.emplace_back([&] {
      for (std::size_t k = next++; k < builtin_runs.size(); k = next++) {
        const std::size_t i = builtin_runs[k];
        results[i] = Measure(specs[i], specs[i].name == kFigureRun);
        finished_one();
      }
    });
  }
  if (!external_runs.empty()) {
    fs::create_directories(out_dir + "/external", ec);
    workers.emplace_back([&] {
      for (std::size_t k = 0; k < external_runs.size(); ++k) {
        const std::size_t i = external_runs[k];
        results[i] =
            MeasureExternal(specs[i], specs[i].name == kFigureRun, options.external_command, domain,
                            out_dir + "/external/" + std::to_string(k) + ".log");
        finished_one();
      }
    });
  }
  for (std::thread& w : workers) w.join();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (progress) std::fprintf(stderr, "\n");

  std::ofstream csv(out_dir + "/comparison.csv");
  std::ofstream md(out_dir + "/comparison.md");
  csv << "plant,run,law,max_error_during_mm,rms_error_during_mm,max_error_after_mm,"
         "rms_error_after_mm,max_orientation_error_deg,yield_mm_per_n,recovery_s,contact_ticks,"
         "tool_contact_ticks,reflex,trajectory_hash,wall_s,error\n";
  int failed = 0;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const RunSpec& spec = specs[i];
    const RunResult& r = results[i];
    if (!r.ok) ++failed;
    csv << PlantName(spec.plant) << "," << spec.name << "," << spec.law << "," << r.max_during * 1e3
        << "," << r.rms_during * 1e3 << "," << r.max_after * 1e3 << "," << r.rms_after * 1e3 << ","
        << r.max_orientation << "," << r.yield_per_newton * 1e3 << ","
        << (r.recovery < 0.0 ? std::string("") : Fixed(r.recovery, 3)) << "," << r.contact_ticks
        << "," << r.tool_contact_ticks << "," << r.reflex << ","
        << hri::TrajectoryHash::Hex(r.trajectory_hash) << "," << r.wall << ",\"" << r.error
        << "\"\n";
  }
  // The table: per plant, one row per run, the laws side by side.
  for (const hri::PlantKind plant : plants) {
    md << "**" << PlantName(plant) << " plant**: tool position error on the task rows, largest "
       << "during the pushes and from " << kSettleTime << " s after them (mm); how far the pushed "
       << "point yields along the push per newton (mm/N); recovery: s after the pushes until the "
       << "tool stays within " << kRecoveredPosition * 1e3 << " mm and " << kRecoveredOrientation
       << " deg.\n\n| run |";
    for (const std::string& law : laws) {
      md << " " << law << ": max during, after (mm) | yield (mm/N), recovery (s) |";
    }
    md << "\n|---|";
    for (std::size_t k = 0; k < laws.size(); ++k) md << "---|---|";
    md << "\n";
    for (const auto& base : bases) {
      md << "| " << base.first << " |";
      for (const std::string& law : laws) {
        for (std::size_t i = 0; i < specs.size(); ++i) {
          const RunSpec& spec = specs[i];
          if (spec.plant != plant || spec.name != base.first || spec.law != law) continue;
          const RunResult& r = results[i];
          if (!r.ok) {
            md << " error: " << r.error << " | |";
            continue;
          }
          md << " " << Fixed(r.max_during * 1e3, 2) << ", " << Fixed(r.max_after * 1e3, 2);
          if (r.contact_ticks > 0) md << "; " << r.contact_ticks << " contact ticks";
          if (!r.reflex.empty()) md << "; reflex " << r.reflex;
          md << " | " << Fixed(r.yield_per_newton * 1e3, 3) << ", "
             << (r.recovery < 0.0 ? std::string("never") : Fixed(r.recovery, 2)) << " |";
        }
      }
      md << "\n";
    }
    md << "\n";
  }
  csv.close();
  md.close();
  if (!csv || !md) {
    std::cerr << "hrisim compare: cannot write " << out_dir << "\n";
    return 2;
  }
  if (!options.no_figures) {
    // The figure: tool error and the elbow's yield along the push, for each law, on Bullet.
    std::ofstream data(out_dir + "/figure.dat");
    std::vector<std::string> shown;
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (specs[i].name != kFigureRun || specs[i].plant != plants.front() || !results[i].ok) {
        continue;
      }
      data << "# " << specs[i].law << "\n";
      for (std::size_t k = 0; k < results[i].t.size(); k += 5) {
        data << results[i].t[k] << " " << results[i].error_series[k] * 1e3 << " "
             << results[i].yield_series[k] * 1e3 << "\n";
      }
      data << "\n\n";
      shown.push_back(specs[i].law);
    }
    data.close();
    std::ofstream gp(out_dir + "/figure.gp");
    gp << "set terminal pngcairo noenhanced size 1200,480 font 'sans,11'\n"
       << "set output 'comparison.png'\n"
       << "set multiplot layout 1,2 title '" << kFigureRun << " on the held arm ("
       << PlantName(plants.front()) << "), push from " << kPushStart << " to "
       << kPushStart + kPushDuration << " s'\n"
       << "set grid\nset xlabel 'time (s)'\nset key top right\n"
       << "set ylabel 'tool position error (mm)'\nplot ";
    for (std::size_t k = 0; k < shown.size(); ++k) {
      gp << (k ? ", " : "") << "'figure.dat' index " << k << " using 1:2 with lines lw 2"
         << Dashes(shown[k]) << " title '" << shown[k] << "'";
    }
    gp << "\nset ylabel 'elbow displacement along the push (mm)'\nplot ";
    for (std::size_t k = 0; k < shown.size(); ++k) {
      gp << (k ? ", " : "") << "'figure.dat' index " << k << " using 1:3 with lines lw 2"
         << Dashes(shown[k]) << " title '" << shown[k] << "'";
    }
    gp << "\nunset multiplot\n";
    gp.close();
    const std::string command =
        "cd " + hri::ShellQuote(out_dir) + " && gnuplot figure.gp > gnuplot.log 2>&1";
    if (std::system(command.c_str()) != 0) {
      std::cerr << "hrisim compare: the figure was not drawn (gnuplot failed)\n";
    }
  }
  std::printf(
      "hrisim compare: %zu runs (%zu laws, %zu plants) in %.1f s; %d failed to run; table "
      "in %s/comparison.md\n",
      specs.size(), laws.size(), plants.size(), wall, failed, out_dir.c_str());
  return failed ? 1 : 0;
}

}  // namespace hrisim::app
