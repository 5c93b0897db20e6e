#include "push_command.h"

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <vector>

#include "arguments.h"
#include "hrisim/hri/scenarios/spelling.h"
#include "hrisim/hri/simulation/push.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/net/dds_client.h"

namespace hrisim::app {
namespace {

// The simulator's bounds, checked here too so that a bad push is refused before a round trip.
const hri::PushLimits kLimits;

// The links a push may name on the shipped arm: link_1..link_7 and `tool`.
std::vector<std::string> PushableLinks() {
  std::vector<std::string> links;
  for (int i = 1; i <= 7; ++i) links.push_back("link_" + std::to_string(i));
  links.push_back("tool");
  return links;
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::array<double, 3> ParseVector(const std::string& name, const std::vector<std::string>& items) {
  const std::vector<double> v = ParseNumbers(name, items, 3);
  return {v[0], v[1], v[2]};
}

double Norm(const std::array<double, 3>& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

}  // namespace

CLI::App* AddPushCommand(CLI::App& app, PushOptions& options) {
  CLI::App* cmd = app.add_subcommand("push", "Push the simulated robot once over DDS");
  cmd->add_option("--link", options.link, "link to push: link_1..link_7 or tool")
      ->required()
      ->type_name("LINK");
  cmd->add_option("--force", options.force, "force, N, world frame")
      ->required()
      ->expected(3)
      ->type_name("FX FY FZ");
  cmd->add_option("--point", options.point, "application point, m, link frame (default 0 0 0)")
      ->expected(3)
      ->type_name("X Y Z");
  cmd->add_option("--torque", options.torque, "torque, N m, world frame (default 0 0 0)")
      ->expected(3)
      ->type_name("TX TY TZ");
  cmd->add_option("--duration", options.duration, "push duration, s, in (0, 5] (default 1)")
      ->type_name("S");
  cmd->add_option("--domain", options.domain, "DDS domain (default ROS_DOMAIN_ID, else 0)")
      ->type_name("N");
  cmd->add_option("--timeout", options.timeout,
                  "s to wait for the simulator to report the push applied (default 5)")
      ->type_name("S");
  return cmd;
}

int RunPushCommand(const PushOptions& options) {
  net::PushRequest request;
  double timeout = 0.0;
  int domain = options.domain;
  try {
    const std::vector<std::string> links = PushableLinks();
    if (std::find(links.begin(), links.end(), options.link) == links.end()) {
      std::string list;
      for (const std::string& l : links) list += (list.empty() ? "" : ", ") + l;
      throw ArgumentError("--link: unknown link '" + options.link.substr(0, 64) + "'" +
                          hri::DidYouMean(options.link, links) + "; expected one of " + list);
    }
    request.link = options.link;
    request.force = ParseVector("--force", options.force);
    request.point = ParseVector("--point", options.point);
    request.torque = ParseVector("--torque", options.torque);
    request.duration = ParseNumber("--duration", options.duration);
    timeout = ParseNumber("--timeout", options.timeout);
    if (!(request.duration > 0.0) || request.duration > kLimits.max_duration) {
      throw ArgumentError("--duration: " + options.duration + " s is outside (0, " +
                          FormatNumber(kLimits.max_duration) + "] s");
    }
    if (Norm(request.point) > kLimits.max_point_distance) {
      throw ArgumentError("--point: farther than " + FormatNumber(kLimits.max_point_distance) +
                          " m from the link origin");
    }
    if (!(timeout > 0.0) || timeout > 3600.0) {
      throw ArgumentError("--timeout: " + options.timeout + " s is outside (0, 3600]");
    }
    if (domain == -1) domain = net::DefaultDomain();
    if (domain < 0 || domain > 232) {
      throw ArgumentError("--domain: " + std::to_string(domain) + " is outside [0, 232]");
    }
  } catch (const ArgumentError& e) {
    std::cerr << "hrisim push: " << e.what() << "\n";
    return 2;
  }
  if (Norm(request.force) > kLimits.max_force) {
    std::cerr << "hrisim push: note: the simulator clamps forces to " << kLimits.max_force
              << " N\n";
  }
  if (Norm(request.torque) > kLimits.max_torque) {
    std::cerr << "hrisim push: note: the simulator clamps torques to " << kLimits.max_torque
              << " N m\n";
  }

  // Ctrl-C or SIGTERM ends the push (the writer is deleted, its instance disposed): block them
  // before DDS starts its threads and wait for them with sigtimedwait.
  const sigset_t signals = BlockStopSignals();

  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout);
  auto left = [&deadline] {
    return std::chrono::duration<double>(deadline - Clock::now()).count();
  };
  try {
    net::PushClient client(domain, "cli-" + std::to_string(getpid()));
    if (!client.WaitForSimulator(timeout)) {
      std::cerr << "hrisim push: no simulator answered on DDS domain " << domain << " within "
                << timeout << " s\n";
      return 1;
    }
    std::int64_t sent_ns = net::WallClockNs();  // of the latest send
    const std::uint32_t seq = client.Send(request);
    // The simulator's push reader is best effort and may not know this new writer yet when the
    // first sample arrives (discovery is not symmetric): a sample that no status acknowledges
    // (accepted or rejected; each ack stays 0.5 s in the 20 Hz status) within kResendAfter is
    // lost, and is sent again under the same seq (the simulator applies a seq once), at most
    // kMaxSends times in all.
    constexpr double kResendAfter = 0.6;  // s
    constexpr int kMaxSends = 5;
    int sends = 1;
    auto last_send = Clock::now();
    bool acknowledged = false;
    std::optional<net::PushAckView> applied;
    while (!applied) {
      if (!acknowledged && sends < kMaxSends &&
          std::chrono::duration<double>(Clock::now() - last_send).count() > kResendAfter) {
        sent_ns = net::WallClockNs();
        client.Send(request, seq);
        last_send = Clock::now();
        ++sends;
      }
      if (left() <= 0.0) {
        std::cerr << "hrisim push: the simulator did not report the push applied within " << timeout
                  << " s\n";
        return 1;
      }
      if (WaitStopSignal(signals, std::min(0.01, std::max(left(), 1e-3)))) {
        std::cerr << "hrisim push: interrupted; push ended\n";
        return 1;
      }
      client.AssertLiveliness();
      if (std::optional<net::StatusView> status = client.TakeStatus()) {
        const net::PushAnswer answer = net::AnswerOf(*status, client.client_id(), seq);
        if (answer.state != net::PushAnswer::State::kNone) acknowledged = true;
        if (answer.state == net::PushAnswer::State::kRejected) {
          std::cerr << "hrisim push: rejected by the simulator: " << answer.ack.verdict << "\n";
          return 1;
        }
        if (answer.state == net::PushAnswer::State::kApplied) applied = answer.ack;
      }
    }
    const double latency_ms = 1e-6 * static_cast<double>(applied->applied_wall_ns - sent_ns);
    std::cout << "push " << client.client_id() << "#" << applied->seq << " applied to "
              << request.link << " at sim time " << applied->applied_sim_time << " s ("
              << latency_ms << " ms after sending); holding it for " << request.duration << " s\n"
              << std::flush;
    // Hold: assert liveliness while the push lasts (a killed client's push ends within 0.5 s).
    const auto hold_end = Clock::now() + std::chrono::duration<double>(request.duration);
    while (Clock::now() < hold_end) {
      client.AssertLiveliness();
      if (WaitStopSignal(signals, 0.1)) {
        std::cerr << "hrisim push: interrupted; push ended early\n";
        return 1;
      }
    }
  } catch (const net::DdsError& e) {
    std::cerr << "hrisim push: DDS: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace hrisim::app
