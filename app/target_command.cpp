#include "target_command.h"

#include <signal.h>
#include <time.h>

#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>

#include "arguments.h"
#include "hrisim/hri/simulation/teleop_input.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/net/dds_client.h"

namespace hrisim::app {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kResendPeriod = 0.2;  // s: well inside the 0.5 s ownership timeout

}  // namespace

CLI::App* AddTargetCommand(CLI::App& app, TargetOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "target", "Send the tool a pose target over DDS and wait until it is there");
  cmd->add_option("--position", options.position, "tool tip position, m, world frame")
      ->required()
      ->expected(3)
      ->type_name("X Y Z");
  CLI::Option* quat =
      cmd->add_option("--quat", options.quat, "orientation, unit quaternion, world frame")
          ->expected(4)
          ->type_name("W X Y Z");
  CLI::Option* rpy = cmd->add_option("--rpy", options.rpy,
                                     "orientation, rad: R = Rz(yaw) Ry(pitch) Rx(roll), world")
                         ->expected(3)
                         ->type_name("R P Y");
  quat->excludes(rpy);
  rpy->excludes(quat);
  cmd->add_option("--timeout", options.timeout, "s to wait for the tool, (0, 3600] (default 10)")
      ->type_name("S");
  cmd->add_option("--tolerance", options.tolerance, "position tolerance, m, (0, 1] (default 0.005)")
      ->type_name("M");
  cmd->add_option("--angle-tolerance", options.angle_tolerance,
                  "orientation tolerance, rad, (0, pi] (default 0.035)")
      ->type_name("RAD");
  cmd->add_option("--domain", options.domain, "DDS domain (default ROS_DOMAIN_ID, else 0)")
      ->type_name("N");
  return cmd;
}

int RunTargetCommand(const TargetOptions& options) {
  std::array<double, 3> position{};
  std::optional<std::array<double, 4>> orientation;
  double timeout = 0.0, tolerance = 0.0, angle_tolerance = 0.0;
  int domain = options.domain;
  const hri::TeleopLimits limits;
  try {
    const std::vector<double> p = ParseNumbers("--position", options.position, 3);
    position = {p[0], p[1], p[2]};
    const double reach = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (reach > limits.max_target_distance) {
      throw ArgumentError("--position: " + std::to_string(reach) +
                          " m from the origin; targets lie within " +
                          std::to_string(limits.max_target_distance) + " m");
    }
    if (!options.quat.empty()) {
      const std::vector<double> q = ParseNumbers("--quat", options.quat, 4);
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (std::abs(norm - 1.0) > 0.01) {
        throw ArgumentError("--quat: a unit quaternion is expected; its norm is " +
                            std::to_string(norm) + " (allowed 0.99 to 1.01)");
      }
      orientation = std::array<double, 4>{q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm};
    } else if (!options.rpy.empty()) {
      const std::vector<double> r = ParseNumbers("--rpy", options.rpy, 3);
      // q = qz(yaw) qy(pitch) qx(roll)
      const double cr = std::cos(r[0] / 2), sr = std::sin(r[0] / 2);
      const double cp = std::cos(r[1] / 2), sp = std::sin(r[1] / 2);
      const double cy = std::cos(r[2] / 2), sy = std::sin(r[2] / 2);
      orientation = std::array<double, 4>{cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
                                          cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr};
    }
    timeout = ParseNumber("--timeout", options.timeout);
    if (!(timeout > 0.0) || timeout > 3600.0) {
      throw ArgumentError("--timeout: " + options.timeout + " s is outside (0, 3600]");
    }
    tolerance = ParseNumber("--tolerance", options.tolerance);
    if (!(tolerance > 0.0) || tolerance > 1.0) {
      throw ArgumentError("--tolerance: " + options.tolerance + " m is outside (0, 1]");
    }
    angle_tolerance = ParseNumber("--angle-tolerance", options.angle_tolerance);
    if (!(angle_tolerance > 0.0) || angle_tolerance > kPi) {
      throw ArgumentError("--angle-tolerance: " + options.angle_tolerance +
                          " rad is outside (0, 3.14159]");
    }
    if (domain == -1) domain = net::DefaultDomain();
    if (domain < 0 || domain > 232) {
      throw ArgumentError("--domain: " + std::to_string(domain) + " is outside [0, 232]");
    }
  } catch (const ArgumentError& e) {
    std::cerr << "hrisim target: " << e.what() << "\n";
    return 2;
  }

  const sigset_t signals = BlockStopSignals();

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto elapsed = [&start] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  try {
    net::TeleopClient client(domain);
    if (!client.WaitForSimulator(timeout)) {
      std::cerr << "hrisim target: no simulator answered on DDS domain " << domain << " within "
                << timeout << " s\n";
      return 1;
    }
    const std::array<double, 4> keep{0.0, 0.0, 0.0, 0.0};  // (0, 0, 0, 0): keep the orientation
    net::TargetWatch watch(client.client_id(), position, orientation, tolerance, angle_tolerance);
    double last_send = -1.0;
    while (true) {
      if (last_send < 0.0 || elapsed() - last_send >= kResendPeriod) {
        client.SendTarget(position, orientation.value_or(keep));
        last_send = elapsed();
      }
      if (std::optional<net::StatusView> s = client.TakeStatus()) {
        std::string note;
        const net::TargetWatch::State state = watch.Update(*s, note);
        if (!note.empty()) std::cout << "hrisim target: " << note << "\n" << std::flush;
        if (state == net::TargetWatch::State::kReflex) {
          std::cerr << "hrisim target: refused: a reflex (" << s->reflex
                    << ") has stopped the arm; reset the session first\n";
          return 1;
        }
        if (state == net::TargetWatch::State::kBusy) {
          std::cerr << "hrisim target: refused: " << s->teleop_owner
                    << " owns the target (it lets go 0.5 s after its last sample)\n";
          return 1;
        }
        if (state == net::TargetWatch::State::kReached) {
          const std::array<double, 3>& goal = watch.goal();
          std::cout << "hrisim target: the tool reached (" << goal[0] << ", " << goal[1] << ", "
                    << goal[2] << ") m"
                    << (watch.clipped() ? ", the reachable point nearest the target," : "")
                    << " within " << watch.distance() * 1e3 << " mm and "
                    << watch.angle() * 180.0 / kPi << " deg after " << elapsed() << " s (sim time "
                    << s->sim_time << " s); the reference rests there\n";
          return 0;
        }
      }
      if (elapsed() >= timeout) {
        std::cerr << "hrisim target: timeout after " << timeout << " s";
        if (watch.distance() >= 0.0) {
          std::cerr << ": the tool is " << watch.distance() * 1e3 << " mm and "
                    << watch.angle() * 180.0 / kPi << " deg from the target";
        } else {
          std::cerr << ": the simulator never reported this client as the target's owner";
        }
        std::cerr << "\n";
        return 1;
      }
      if (WaitStopSignal(signals, 0.01)) {
        std::cerr << "hrisim target: interrupted\n";
        return 1;
      }
    }
  } catch (const net::DdsError& e) {
    std::cerr << "hrisim target: DDS: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace hrisim::app
