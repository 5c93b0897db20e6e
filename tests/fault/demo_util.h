// A `hrisim demo` process on a free port and a DDS domain of its own, and its JSON endpoints
// (through the viewer tests' HTTP client, tests/web/support).
#pragma once

#include "fault_util.h"
#include "test_client.h"

namespace hrisim::fault {

/// GET `target` and parse the body as JSON (nullopt when the answer is not a 200 JSON object).
inline std::optional<json> GetJson(int port, const std::string& target) {
  const net::testing::HttpResponse r = net::testing::Get(port, target);
  if (r.status != 200) return std::nullopt;
  json j = json::parse(r.body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  return j;
}

/// `hrisim demo` on a free port (and DDS domain `domain`, loopback through CYCLONEDDS_URI from
/// ctest's environment). `extra` goes after the fixed arguments.
class Demo {
 public:
  Demo(int domain, const std::vector<std::string>& extra) : port_(FreePort()) {
    std::vector<std::string> argv = {HRISIM_BINARY,         "demo",     "--port",
                                     std::to_string(port_), "--domain", std::to_string(domain)};
    argv.insert(argv.end(), extra.begin(), extra.end());
    child_ = std::make_unique<net::test::Child>(argv);
    started_ = child_->pid() > 0 && child_->WaitOutput("Ctrl-C stops it", 30.0);
  }
  ~Demo() { Stop(); }

  bool started() const { return started_; }
  int port() const { return port_; }
  pid_t pid() const { return child_->pid(); }
  std::string Output() { return child_->Output(); }
  /// GET /api/status (sim time, real-time factor, lateness, renderer status, frame, clients).
  std::optional<json> Status() {
    child_->Output();  // keep its stdout pipe drained
    return GetJson(port_, "/api/status");
  }
  /// SIGTERM and wait: its exit status (0 for a clean stop), -1 when it hangs.
  int Stop() {
    if (stopped_) return code_;
    stopped_ = true;
    if (child_->pid() > 0) ::kill(child_->pid(), SIGTERM);
    code_ = child_->Wait(20.0);
    return code_;
  }

 private:
  int port_;
  std::unique_ptr<net::test::Child> child_;
  bool started_ = false;
  bool stopped_ = false;
  int code_ = -1;
};

/// Sim-time speed over `seconds` of wall clock from two /api/status samples (0 on failure).
inline double MeasuredSpeed(Demo& demo, double seconds) {
  const std::optional<json> a = demo.Status();
  const auto t0 = Clock::now();
  Sleep(seconds);
  const std::optional<json> b = demo.Status();
  const double wall = Seconds(t0);
  if (!a || !b) return 0.0;
  return ((*b)["sim_time"].get<double>() - (*a)["sim_time"].get<double>()) / wall;
}

}  // namespace hrisim::fault
