// controller.type: external against controllers in other processes (loopback DDS, domains 65 to
// 69): hrisim run in lockstep with the example controller (deterministic, the built-in joint
// impedance's trajectory bit for bit), a controller that goes mute or is not there
// (controller_timeout), bad commands (rejected and counted, never applied), and the real-time path
// of a live session whose controller is killed (the reflex, then the stop law's torque).
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "ControllerMsgs.h"
#include "counting_allocator.h"
#include "fault_util.h"
#include "hrisim/control/controller.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/external_law.h"
#include "net_test_util.h"
#include "process_util.h"
#include "run_command.h"

namespace hrisim::net::test {
namespace {

using json = nlohmann::json;

constexpr int kLockstepDomain = HRISIM_NET_DOMAIN;  // 65
constexpr int kTimeoutDomain = HRISIM_NET_DOMAIN + 1;
constexpr int kBadDomain = HRISIM_NET_DOMAIN + 2;
constexpr int kRealtimeDomain = HRISIM_NET_DOMAIN + 3;
constexpr int kDemoDomain = HRISIM_NET_DOMAIN + 4;
constexpr long kTicks = 1001;  // external_case1: 2 s at 2 ms, t = 0 included

std::string TestFile(const std::string& name) {
  return std::string(HRISIM_NET_TEST_DIR) + "/" + name;
}

std::string OutDir(const std::string& name) {
  return std::string(HRISIM_TEST_OUTPUT_DIR) + "/external/" + name;
}

struct RunResult {
  int code = -1;
  std::string output;
  json summary;
};

// `hrisim run SCENARIO --domain D` into its own folder; the summary parsed (null when none).
RunResult RunScenario(const std::string& scenario, int domain, const std::string& out) {
  RunResult run;
  const testing::CommandResult r =
      testing::RunHrisim("run " + TestFile(scenario) + " --no-figures --domain " +
                         std::to_string(domain) + " --out " + OutDir(out));
  run.code = r.exit_code;
  run.output = r.output;
  std::ifstream file(OutDir(out) + "/summary.json");
  if (file) run.summary = json::parse(file, nullptr, false);
  return run;
}

// The field `name` of a log.csv row.
std::string Column(const std::string& header, const std::string& row, const std::string& name) {
  std::stringstream names(header), values(row);
  std::string n, v;
  while (std::getline(names, n, ',') && std::getline(values, v, ',')) {
    if (n == name) return v;
  }
  return "";
}

std::vector<std::string> ControllerArgs(int domain) {
  return {HRISIM_EXTERNAL_CONTROLLER, "--domain", std::to_string(domain), "--once", "--quiet"};
}

std::vector<std::string> Helper(int domain, const std::string& mode) {
  return {HRISIM_EXTERNAL_HELPER, std::to_string(domain), mode};
}

// The hash of the built-in joint impedance with the example controller's gains (no DDS).
std::string BuiltInHash() {
  const RunResult run = RunScenario("joint_impedance_case1.yaml", kLockstepDomain, "builtin");
  EXPECT_EQ(run.code, 0) << run.output;
  return run.summary.value("trajectory_hash", std::string("none"));
}

TEST(ExternalLockstep, DeterministicAndTheBuiltInLawBitForBit) {
  const std::string builtin = BuiltInHash();
  std::vector<std::string> hashes;
  for (int i = 0; i < 2; ++i) {
    Child controller(ControllerArgs(kLockstepDomain));
    const RunResult run =
        RunScenario("external_case1.yaml", kLockstepDomain, "lockstep" + std::to_string(i));
    ASSERT_EQ(run.code, 0) << run.output;  // the scenario's tool error bounds and no contact
    const json& e = run.summary["external_controller"];
    EXPECT_EQ(e["mode"], "lockstep");
    EXPECT_EQ(run.summary["control_ticks"], kTicks);
    EXPECT_EQ(e["commands_applied"], kTicks);  // every tick waited for its own answer
    EXPECT_EQ(e["faults"], 0);
    EXPECT_EQ(e["rejected_size"].get<int>() + e["rejected_non_finite"].get<int>() +
                  e["rejected_names"].get<int>(),
              0);
    EXPECT_EQ(e["commands_clamped"], 0);
    EXPECT_TRUE(run.summary["reflexes"].empty()) << run.summary["reflexes"].dump();
    EXPECT_GT(e["round_trips"].get<int>(), 0);
    EXPECT_LE(run.summary["max_position_error_m"].get<double>(), 0.0147);
    hashes.push_back(run.summary["trajectory_hash"]);
    EXPECT_EQ(controller.Wait(30.0), 0) << controller.Output();  // --once: it saw hrisim go
    EXPECT_NE(controller.Output().find("answered "), std::string::npos) << controller.Output();
  }
  EXPECT_EQ(hashes[0], hashes[1]);
  // The example computes K (q_d - q) + D (dq_d - dq) + C dq + g on the same model from the URDF
  // it was sent, as the built-in law does: the same torques, so the same trajectory.
  EXPECT_EQ(hashes[0], builtin);
}

// A lockstep run recorded as a bag replays bit for bit against the controller started again.
TEST(ExternalLockstep, ARecordedRunReplaysBitForBitAgainstTheController) {
  const std::string bag = OutDir("recorded_bag");
  std::filesystem::remove_all(bag);
  {
    Child controller(ControllerArgs(kLockstepDomain));
    const testing::CommandResult run = testing::RunHrisim(
        "run " + TestFile("external_case1.yaml") + " --no-figures --domain " +
        std::to_string(kLockstepDomain) + " --out " + OutDir("recorded") + " --record " + bag);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_EQ(controller.Wait(30.0), 0) << controller.Output();
  }
  Child controller(ControllerArgs(kLockstepDomain));
  const testing::CommandResult replay =
      testing::RunHrisim("replay " + bag + " --no-figures --force --domain " +
                         std::to_string(kLockstepDomain) + " --out " + OutDir("replayed"));
  EXPECT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_NE(replay.output.find("identical to the recording"), std::string::npos) << replay.output;
  EXPECT_EQ(controller.Wait(30.0), 0) << controller.Output();
}

TEST(ExternalLockstep, NoAnswerWithinTheTimeoutTripsControllerTimeout) {
  // No controller at all: the first state goes unanswered for the scenario's 2 s.
  {
    const RunResult run = RunScenario("external_timeout.yaml", kTimeoutDomain, "nobody");
    EXPECT_EQ(run.code, 1) << run.output;  // the reflex fails the "reflexes" check
    ASSERT_EQ(run.summary["reflexes"].size(), 1u) << run.output;
    EXPECT_EQ(run.summary["reflexes"][0]["name"], "controller_timeout");
    EXPECT_EQ(run.summary["reflexes"][0]["t"], 0.0);
    const double wall = run.summary["wall_time_s"];
    EXPECT_GE(wall, 2.0);         // it waited the whole timeout (the requirement) ...
    EXPECT_LT(wall, 2.0 + 30.0);  // ... and not much more (a generous margin)
    EXPECT_EQ(run.summary["external_controller"]["commands_applied"], 0);
    EXPECT_EQ(run.summary["external_controller"]["faults"], 1);
    EXPECT_NE(run.output.find("reflex controller_timeout at sim time 0.000 s"), std::string::npos)
        << run.output;
    // The reflex says what it measured: the wall seconds waited against the timeout.
    EXPECT_GE(run.summary["reflexes"][0]["value"].get<double>(), 2.0);
    EXPECT_EQ(run.summary["reflexes"][0]["limit"].get<double>(), 2.0);
  }
  // A controller that answers until 0.5 s of sim time and then goes mute: the tick at 0.5 s
  // waits 2 s and trips the reflex, at that sim time exactly.
  {
    Child helper(Helper(kTimeoutDomain, "mute"));
    const RunResult run = RunScenario("external_timeout.yaml", kTimeoutDomain, "mute");
    EXPECT_EQ(run.code, 1) << run.output;
    ASSERT_EQ(run.summary["reflexes"].size(), 1u) << run.output;
    EXPECT_EQ(run.summary["reflexes"][0]["name"], "controller_timeout");
    EXPECT_NEAR(run.summary["reflexes"][0]["t"].get<double>(), 0.5, 1e-9);
    EXPECT_GE(run.summary["wall_time_s"].get<double>(), 2.0);
    EXPECT_EQ(run.summary["external_controller"]["commands_applied"], 250);
    EXPECT_EQ(run.summary["safe_mode_ticks"], kTicks - 250);  // the stop from the trip on
    EXPECT_EQ(helper.Wait(30.0), 0) << helper.Output();
  }
}

TEST(ExternalLockstep, BadCommandsAreCountedAndNeverApplied) {
  const std::string builtin = BuiltInHash();
  // Each state gets a bad answer first, then the good one: the bad ones are refused and counted
  // (resends may add a few), and the run is the good controller's bit for bit.
  for (const auto& [mode, counter] :
       std::vector<std::pair<std::string, std::string>>{{"nan", "rejected_non_finite"},
                                                        {"short", "rejected_size"},
                                                        {"wrong_names", "rejected_names"}}) {
    SCOPED_TRACE(mode);
    Child helper(Helper(kBadDomain, mode));
    const RunResult run = RunScenario("external_case1.yaml", kBadDomain, mode);
    ASSERT_EQ(run.code, 0) << run.output;
    const json& e = run.summary["external_controller"];
    EXPECT_GE(e[counter].get<long>(), kTicks);
    EXPECT_EQ(e["rejected_size"].get<long>() + e["rejected_non_finite"].get<long>() +
                  e["rejected_names"].get<long>(),
              e[counter].get<long>());
    EXPECT_EQ(e["commands_applied"], kTicks);
    EXPECT_EQ(run.summary["trajectory_hash"], builtin);
    EXPECT_EQ(helper.Wait(30.0), 0) << helper.Output();
  }
  // Names in another order are mapped to the URDF's joints.
  {
    Child helper(Helper(kBadDomain, "permuted"));
    const RunResult run = RunScenario("external_case1.yaml", kBadDomain, "permuted");
    ASSERT_EQ(run.code, 0) << run.output;
    EXPECT_EQ(run.summary["external_controller"]["rejected_names"], 0);
    EXPECT_EQ(run.summary["trajectory_hash"], builtin);
    EXPECT_EQ(helper.Wait(30.0), 0) << helper.Output();
  }
  // An effort beyond its URDF limit (twice joint 1's 176 N m) is counted and clamped to the
  // limit; joint 1 then speeds up until a reflex every law gets stops the arm.
  {
    Child helper(Helper(kBadDomain, "huge"));
    const RunResult run = RunScenario("external_case1.yaml", kBadDomain, "huge");
    EXPECT_EQ(run.code, 1) << run.output;
    const json& e = run.summary["external_controller"];
    EXPECT_GE(e["commands_clamped"].get<long>(), 1);
    EXPECT_EQ(e["commands_clamped"], e["commands_applied"]);
    ASSERT_EQ(run.summary["reflexes"].size(), 1u) << run.output;
    EXPECT_EQ(run.summary["reflexes"][0]["joint"], 1);
    std::ifstream log(OutDir("huge") + "/log.csv");
    std::string header, row;
    std::getline(log, header);
    std::getline(log, row);
    EXPECT_EQ(Column(header, row, "tau1"), "176") << row;  // the first tick's torque
    EXPECT_EQ(helper.Wait(30.0), 0) << helper.Output();
  }
}

// A law whose fault stops the arm at once: the Controller fed the live run's states from the trip
// on gives the stop law's torques.
class FaultingLaw final : public control::ControlLaw {
 public:
  std::string_view name() const noexcept override { return "faulting"; }
  void Reset(const control::Vector7&, const control::Vector7&) noexcept override {}
  void Compute(const control::LawInput&, control::ControllerOutput& out) noexcept override {
    out.tau.setZero();
  }
  const char* fault() const noexcept override { return "controller_timeout"; }
};

struct TickRow {
  double t = 0.0;
  control::Vector7 q, dq, tau;
  bool safe_mode = false;
};

TEST(ExternalRealtime, AKilledControllerStopsTheArm) {
  hri::Scenario scenario = hri::LoadScenarioFile(TestFile("external_case1.yaml"));
  scenario.pushes.clear();  // nothing but the law in the ticks whose heap traffic is counted
  Child controller(
      {HRISIM_EXTERNAL_CONTROLLER, "--domain", std::to_string(kRealtimeDomain), "--quiet"});
  auto link = std::make_shared<ExternalLink>(kRealtimeDomain, ExternalMode::kRealtime);
  hri::LiveSession live(scenario, LawsWithExternal(link));
  // Every tick's state and torque, recorded on the sim thread into rows allocated here.
  std::vector<TickRow> rows(30000);
  std::atomic<std::size_t> count{0};
  std::atomic<const hri::Session*> running{nullptr};
  // The sim thread's heap traffic over 200 ticks on the controller's answers, from the tick after
  // the test asks (counting_allocator.cpp counts the allocations of the threads that opt in).
  std::atomic<int> phase{0};  // 1 asked, 2 counting, 3 done
  long counted_ticks = 0;
  ::hrisim::test::AllocationCounts heap;
  live.AddTickObserver([&](const hri::Session& s) {
    const int p = phase.load(std::memory_order_acquire);
    if (p == 1) {
      ::hrisim::test::ResetAllocationCounts();
      ::hrisim::test::CountOnThisThread(true);
      phase.store(2, std::memory_order_release);
    } else if (p == 2 && ++counted_ticks >= 200) {
      ::hrisim::test::CountOnThisThread(false);
      heap = ::hrisim::test::CountedAllocations();
      phase.store(3, std::memory_order_release);
    }
    running.store(&s, std::memory_order_relaxed);
    const std::size_t i = count.load(std::memory_order_relaxed);
    if (i >= rows.size()) return;
    const hri::TickRecord& r = s.last();
    rows[i] = TickRow{r.t, r.q, r.dq, r.tau, r.safe_mode};
    count.store(i + 1, std::memory_order_release);
  });
  live.Start(/*realtime=*/true);
  ASSERT_TRUE(WaitFor([&] { return link->stats().commands_applied >= 50; }, 60.0))
      << DescribeExternalStats(link->stats());
  const ExternalStats window_start = link->stats();
  phase = 1;
  ASSERT_TRUE(WaitFor([&] { return phase.load() == 3; }, 60.0));
  const ExternalStats window_end = link->stats();
  // Neither the law nor its mailboxes allocate or free on the sim thread (the live session's own
  // rounds allocate nothing after their warm-up either: live_session_stress_test).
  EXPECT_EQ(heap.allocations, 0u);
  EXPECT_EQ(heap.frees, 0u);
  EXPECT_GE(window_end.commands_applied - window_start.commands_applied, 100u);
  // Running on the controller's answers for 1 s of sim time.
  ASSERT_TRUE(WaitFor(
      [&] {
        const auto s = live.Latest();
        return s && s->sim_time >= 1.0 && link->stats().commands_applied >= 100;
      },
      60.0))
      << DescribeExternalStats(link->stats());
  ASSERT_FALSE(live.Latest()->reflex) << control::DescribeReflex(*live.Latest()->reflex);
  const ExternalStats before = link->stats();
  ::kill(controller.pid(), SIGKILL);
  controller.Wait(10.0);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->reflex.has_value(); }, 30.0));
  const control::Reflex reflex = *live.Latest()->reflex;
  EXPECT_EQ(reflex.name, "controller_timeout");
  // 1.5 s of sim time under the stop: braked to rest, then held.
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time >= reflex.t + 1.5; }, 60.0));
  live.Stop();
  const ExternalStats after = link->stats();
  EXPECT_EQ(after.faults, 1u);
  EXPECT_GT(before.commands_applied, 0u);

  const std::size_t n = count.load(std::memory_order_acquire);
  std::size_t trip = 0;
  while (trip < n && !rows[trip].safe_mode) ++trip;
  ASSERT_LT(trip + 100, n);
  EXPECT_NEAR(rows[trip].t, reflex.t, 1e-9);
  const hri::Session& session = *running.load();
  control::Controller stop(session.model(), session.controller().options(),
                           std::make_unique<FaultingLaw>());
  stop.Reset(rows[0].q, rows[0].dq);
  control::Reference reference;  // read only by the first Update, which trips
  double worst = 0.0;
  for (std::size_t k = trip; k < n; ++k) {
    const control::ControllerOutput& out = stop.Update(rows[k].q, rows[k].dq, reference);
    ASSERT_TRUE(out.safe_mode);
    worst = std::max(worst, (out.tau - rows[k].tau).cwiseAbs().maxCoeff());
    EXPECT_TRUE(rows[k].safe_mode) << "tick " << k;
  }
  EXPECT_LE(worst, 1e-12);  // the same code on the same states: the stop law's torque exactly
  EXPECT_LT(rows[n - 1].dq.cwiseAbs().maxCoeff(),
            session.controller().options().reflexes.stopped_speed);
}

// rt/hrisim/controller/status as the test reads it.
class StatusReader {
 public:
  explicit StatusReader(int domain) : participant_(domain) {
    const dds_entity_t topic =
        dds_create_topic(participant_.get(), &hrisim_msgs_msg_dds__ControllerStatus__desc,
                         "rt/hrisim/controller/status", nullptr, nullptr);
    reader_ = dds_create_reader(participant_.get(), topic, nullptr, nullptr);
  }
  /// Waits up to `timeout` s for a status that `done` accepts.
  bool WaitFor(const std::function<bool(const hrisim_msgs_msg_dds__ControllerStatus_&)>& done,
               double timeout) {
    return test::WaitFor(
        [&] {
          void* samples[1] = {nullptr};
          dds_sample_info_t info;
          bool ok = false;
          while (dds_take(reader_, samples, &info, 1, 1) > 0) {
            const auto* s = static_cast<const hrisim_msgs_msg_dds__ControllerStatus_*>(samples[0]);
            if (info.valid_data && done(*s)) ok = true;
            dds_return_loan(reader_, samples, 1);
          }
          return ok;
        },
        timeout);
  }

 private:
  Participant participant_;
  dds_entity_t reader_ = 0;
};

TEST(ExternalRealtime, HrisimDemoServesItAndReportsTheFault) {
  Child controller(
      {HRISIM_EXTERNAL_CONTROLLER, "--domain", std::to_string(kDemoDomain), "--quiet"});
  Child demo({HRISIM_BINARY, "demo", TestFile("external_case1.yaml"), "--no-render", "--no-loop",
              "--domain", std::to_string(kDemoDomain), "--port",
              std::to_string(fault::FreePort())});
  ASSERT_TRUE(demo.WaitOutput("Ctrl-C stops it", 30.0)) << demo.Output();
  EXPECT_NE(demo.Output().find("external controller: states on rt/hrisim/controller/joint_states"),
            std::string::npos);
  StatusReader status(kDemoDomain);
  ASSERT_TRUE(status.WaitFor(
      [](const auto& s) {
        return std::string(s.state) == "running" && std::string(s.mode) == "realtime" &&
               s.commands_applied >= 100;
      },
      60.0))
      << demo.Output();
  ::kill(controller.pid(), SIGKILL);
  controller.Wait(10.0);
  ASSERT_TRUE(demo.WaitOutput("hrisim demo: reflex controller_timeout", 30.0)) << demo.Output();
  EXPECT_TRUE(status.WaitFor(
      [](const auto& s) { return std::string(s.state) == "controller_timeout" && s.faults == 1; },
      30.0));
  ::kill(demo.pid(), SIGTERM);
  EXPECT_EQ(demo.Wait(30.0), 0) << demo.Output();
  EXPECT_NE(demo.Output().find("hrisim demo: external controller realtime: "), std::string::npos)
      << demo.Output();
}

}  // namespace
}  // namespace hrisim::net::test
