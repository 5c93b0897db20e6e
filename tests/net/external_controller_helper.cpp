// An external controller that misbehaves on purpose, for external_controller_test: the example's
// joint impedance (default gains) with one bad answer before each good one, or none at all.
// Prints "ready" once it has the URDF and "took N states" when the simulator has gone.
// Usage: external_controller_helper DOMAIN MODE
//   mute         answers the states before sim time 0.5 s, then none
//   nan          a NaN effort first, then the good answer
//   short        6 efforts first, then the good answer
//   wrong_names  names that are not the URDF's first, then the good answer
//   permuted     only the good answer, its joints named in reverse order
//   huge         only the good answer with twice its effort limit on joint 1
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "controller_client.h"
#include "hrisim/control/controller.h"
#include "joint_impedance.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: external_controller_helper DOMAIN MODE\n");
    return 2;
  }
  const std::string mode = argv[2];
  const std::vector<std::string> modes = {"mute",        "nan",      "short",
                                          "wrong_names", "permuted", "huge"};
  bool known = false;
  for (const std::string& m : modes) known = known || m == mode;
  if (!known) {
    std::fprintf(stderr, "external_controller_helper: unknown mode '%s'\n", mode.c_str());
    return 2;
  }
  hrisim::examples::ControllerClient client(std::atoi(argv[1]));
  const std::optional<std::string> urdf = client.WaitForDescription(60.0);
  if (!urdf) return 1;
  const hrisim::control::JointImpedanceGains gains;
  hrisim::examples::JointImpedance law(*urdf, gains.stiffness, gains.damping);
  std::vector<std::string> names;
  for (const auto& joint : law.model().joints()) names.push_back(joint.name);
  std::printf("ready\n");
  std::fflush(stdout);
  long taken = 0;
  for (;;) {
    const std::optional<hrisim::examples::Tick> tick = client.WaitForTick(0.1);
    if (!tick) {
      if (client.SimulatorGone()) break;
      continue;
    }
    ++taken;
    if (mode == "mute" && tick->stamp_ns >= 500000000) continue;
    const hrisim::control::Vector7 tau = law.Torque(*tick);
    std::vector<double> good(tau.data(), tau.data() + 7);
    if (mode == "nan") {
      std::vector<double> bad = good;
      bad[3] = std::numeric_limits<double>::quiet_NaN();
      client.Answer(tick->stamp_ns, bad);
    } else if (mode == "short") {
      client.Answer(tick->stamp_ns, std::vector<double>(good.begin(), good.end() - 1));
    } else if (mode == "wrong_names") {
      std::vector<std::string> wrong = names;
      wrong[6] = "joint_8";
      client.Answer(tick->stamp_ns, good, wrong);
    } else if (mode == "permuted") {
      client.Answer(tick->stamp_ns, std::vector<double>(good.rbegin(), good.rend()),
                    std::vector<std::string>(names.rbegin(), names.rend()));
      continue;
    } else if (mode == "huge") {
      good[0] = 2.0 * law.model().effort_limits()[0];
    }
    client.Answer(tick->stamp_ns, good);
  }
  std::printf("took %ld states\n", taken);
  return 0;
}
