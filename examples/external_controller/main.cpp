// hrisim_external_controller: a joint impedance controller in its own process for a scenario with
// `controller: {type: external}` (docs/EXTERNAL_CONTROLLER.md). Start it, then `hrisim run` or
// `hrisim demo` on the same DDS domain; it answers every state until Ctrl-C.
//
// Usage: hrisim_external_controller [--domain N] [--stiffness K1 ... K7] [--damping D1 ... D7]
//                                   [--wait S] [--once] [--quiet]
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "controller_client.h"
#include "hrisim/control/controller.h"
#include "joint_impedance.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;  // set by SIGINT and SIGTERM
void OnStop(int) { g_stop = 1; }

struct Options {
  int domain = 0;
  hrisim::control::Vector7 stiffness = hrisim::control::JointImpedanceGains{}.stiffness;
  hrisim::control::Vector7 damping = hrisim::control::JointImpedanceGains{}.damping;
  double wait = 60.0;  // s to wait for rt/robot_description
  bool once = false;   // exit once the simulator has gone
  bool quiet = false;
};

constexpr const char* kUsage =
    "usage: hrisim_external_controller [--domain N] [--stiffness K1 ... K7] [--damping D1 ... D7]\n"
    "                                  [--wait S] [--once] [--quiet]\n"
    "  --domain N       DDS domain, 0 to 232 (default ROS_DOMAIN_ID, else 0)\n"
    "  --stiffness K..  7 joint stiffnesses, N m/rad, 0 to 1e6 (default 400 400 150 150 20 20 5)\n"
    "  --damping D..    7 joint dampings, N m s/rad, 0 to 1e6 (default 50 50 20 20 3 3 1)\n"
    "  --wait S         s to wait for rt/robot_description, (0, 3600] (default 60)\n"
    "  --once           exit 0 once the simulator that was answered has gone\n"
    "  --quiet          print only errors and the final count\n";

// A number in [low, high] for `name`, or an error message.
std::optional<double> Number(const char* text, double low, double high) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= low && v <= high)) return std::nullopt;
  return v;
}

// Parses argv; returns an error message ("" when fine).
std::string Parse(int argc, char** argv, Options& o) {
  if (const char* env = std::getenv("ROS_DOMAIN_ID"); env != nullptr && *env != '\0') {
    if (const std::optional<double> d = Number(env, 0, 232); d && *d == static_cast<int>(*d)) {
      o.domain = static_cast<int>(*d);
    }
  }
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto seven = [&](hrisim::control::Vector7& out) -> std::string {
      for (int j = 0; j < 7; ++j) {
        if (i + 1 >= argc) return arg + ": expected 7 numbers, got " + std::to_string(j);
        const std::optional<double> v = Number(argv[++i], 0.0, 1e6);
        if (!v) return arg + "[" + std::to_string(j) + "]: '" + argv[i] + "' is not in [0, 1e6]";
        out[j] = *v;
      }
      return "";
    };
    if (arg == "--domain") {
      const std::optional<double> d = i + 1 < argc ? Number(argv[++i], 0, 232) : std::nullopt;
      if (!d || *d != static_cast<int>(*d)) return "--domain: expected an integer in [0, 232]";
      o.domain = static_cast<int>(*d);
    } else if (arg == "--stiffness") {
      if (std::string e = seven(o.stiffness); !e.empty()) return e;
    } else if (arg == "--damping") {
      if (std::string e = seven(o.damping); !e.empty()) return e;
    } else if (arg == "--wait") {
      const std::optional<double> w = i + 1 < argc ? Number(argv[++i], 0, 3600) : std::nullopt;
      if (!w || *w <= 0.0) return "--wait: expected seconds in (0, 3600]";
      o.wait = *w;
    } else if (arg == "--once") {
      o.once = true;
    } else if (arg == "--quiet") {
      o.quiet = true;
    } else if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else {
      return "unknown argument '" + arg + "'";
    }
  }
  return "";
}

std::string List(const hrisim::control::Vector7& v) {
  std::string out;
  for (int i = 0; i < 7; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%g", i ? " " : "", v[i]);
    out += buf;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (const std::string error = Parse(argc, argv, options); !error.empty()) {
    std::fprintf(stderr, "hrisim_external_controller: %s\n%s", error.c_str(), kUsage);
    return 2;
  }
  std::signal(SIGINT, OnStop);
  std::signal(SIGTERM, OnStop);
  try {
    hrisim::examples::ControllerClient client(options.domain);
    if (!options.quiet) {
      std::printf("waiting for rt/robot_description on DDS domain %d\n", options.domain);
      std::fflush(stdout);
    }
    const std::optional<std::string> urdf = client.WaitForDescription(options.wait);
    if (!urdf) {
      std::fprintf(stderr, "hrisim_external_controller: no rt/robot_description within %g s\n",
                   options.wait);
      return 1;
    }
    std::optional<hrisim::examples::JointImpedance> law;
    law.emplace(*urdf, options.stiffness, options.damping);
    std::vector<std::string> names;
    for (const auto& joint : law->model().joints()) names.push_back(joint.name);
    if (!options.quiet) {
      std::printf(
          "ready: %zu joints from rt/robot_description; joint impedance K [%s] N m/rad, "
          "D [%s] N m s/rad\n",
          names.size(), List(options.stiffness).c_str(), List(options.damping).c_str());
      std::fflush(stdout);
    }
    long answered = 0;
    while (!g_stop) {
      if (std::optional<std::string> next = client.NewDescription()) {
        law.emplace(*next, options.stiffness, options.damping);  // another robot
        names.clear();
        for (const auto& joint : law->model().joints()) names.push_back(joint.name);
      }
      const std::optional<hrisim::examples::Tick> tick = client.WaitForTick(0.1);
      if (!tick) {
        if (options.once && answered > 0 && client.SimulatorGone()) break;
        continue;
      }
      const hrisim::control::Vector7 tau = law->Torque(*tick);
      client.Answer(tick->stamp_ns, std::vector<double>(tau.data(), tau.data() + 7), names);
      ++answered;
    }
    std::printf("answered %ld states\n", answered);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hrisim_external_controller: %s\n", e.what());
    return 1;
  }
}
