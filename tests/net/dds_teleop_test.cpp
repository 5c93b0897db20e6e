// Teleoperation over DDS (domain 64), real participants on loopback: a target streamed at 100 Hz
// along a circle, a twist stream that stops, an unstamped Twist topic, an owner killed with
// SIGKILL while a second source is refused, the tool wrench topic, and `hrisim target`'s exit
// codes.
#include <signal.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "net_test_util.h"
#include "process_util.h"

namespace hrisim::net::test {
namespace {

constexpr int kDomain = 64;

namespace detail_qos {
// Reader QoS keeping the last 64 samples (Cyclone's default keeps one).
class History {
 public:
  History() : qos_(dds_create_qos()) { dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 64); }
  ~History() { dds_delete_qos(qos_); }
  History(const History&) = delete;
  History& operator=(const History&) = delete;
  const dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};
}  // namespace detail_qos

// The reference, the tool and the applied teleoperation samples at every tick.
struct Trace {
  static constexpr std::size_t kCapacity = 30000;  // 60 s at 2 ms
  std::vector<double> t = std::vector<double>(kCapacity);
  std::vector<Eigen::Vector3d> desired = std::vector<Eigen::Vector3d>(kCapacity);
  std::vector<Eigen::Vector3d> tool = std::vector<Eigen::Vector3d>(kCapacity);
  std::vector<std::uint64_t> applied = std::vector<std::uint64_t>(kCapacity);
  std::atomic<std::size_t> count{0};
  void Attach(hri::LiveSession& session) {
    session.AddTickObserver([this](const hri::Session& s) {
      const std::size_t i = count.load(std::memory_order_relaxed);
      if (i >= kCapacity) return;
      t[i] = s.last().t;
      desired[i] = s.last().desired_position;
      tool[i] = s.last().position;
      applied[i] = s.teleop().applied;
      count.store(i + 1, std::memory_order_release);
    });
  }
  std::size_t size() const { return count.load(std::memory_order_acquire); }
};

struct Live {
  hri::Scenario scenario = TestScenario();
  hri::LiveSession session{scenario};
  Trace trace;
  std::unique_ptr<DdsBridge> bridge;
  explicit Live(const std::string& twist_topic = "") {
    trace.Attach(session);
    const DdsOptions options{kDomain, 100.0, 20.0, twist_topic};
    bridge = std::make_unique<DdsBridge>(session, options);
    session.Start(true);
  }
  ~Live() {
    session.Stop();
    bridge.reset();
  }
  Eigen::Vector3d tool() const { return session.Latest()->tool_pose.translation(); }
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// A target streamed at 100 Hz along a circle of 50 mm radius at 1 rad/s (50 mm/s): the reference
// follows it smoothly (its path stays near the circle; in time it lags by about the approach
// time), the ideal plant's tool follows the reference, and every sample's latency is measured.
TEST(DdsTeleopTest, ATargetStreamedAt100HzAlongACircle) {
  Live live;
  TeleopClient client(kDomain);
  ASSERT_TRUE(client.WaitForSimulator(10.0));
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->sim_time > 0.3; }, 5.0));
  const Eigen::Vector3d p0 = live.tool();
  constexpr double kRadius = 0.05, kOmega = 1.0;
  const Eigen::Vector3d centre = p0 - Eigen::Vector3d(kRadius, 0.0, 0.0);
  const auto circle = [&](double s) {
    return Eigen::Vector3d(
        centre + kRadius * Eigen::Vector3d(std::cos(kOmega * s), std::sin(kOmega * s), 0.0));
  };
  const auto start = std::chrono::steady_clock::now();
  const double duration = 2.0 * M_PI / kOmega;  // one turn
  std::size_t sent = 0;
  std::size_t first_tick = 0;
  for (auto next = start;; next += std::chrono::milliseconds(10)) {
    std::this_thread::sleep_until(next);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (s > duration) break;
    if (sent == 0) first_tick = live.trace.size();
    const Eigen::Vector3d p = circle(s);
    client.SendTarget({p.x(), p.y(), p.z()}, {0.0, 0.0, 0.0, 0.0});
    ++sent;
  }
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->teleop.at_rest; }, 3.0));
  const std::size_t n = live.trace.size();
  // The reference's distance from the circle (path error), and the tool's from the reference.
  double path_error = 0.0, tool_error = 0.0;
  for (std::size_t i = first_tick; i < n; ++i) {
    const Eigen::Vector3d d = live.trace.desired[i] - centre;
    const double radial = std::hypot(d.x(), d.y()) - kRadius;
    path_error = std::max(path_error, std::hypot(radial, d.z()));
    tool_error = std::max(tool_error, (live.trace.tool[i] - live.trace.desired[i]).norm());
  }
  const std::vector<double> latencies = live.bridge->TakeTeleopLatencies();
  const BridgeStats stats = live.bridge->stats();
  std::printf(
      "circle: %zu targets sent at 100 Hz, %llu received, %zu latencies: p50 %.2f ms, "
      "p99 %.2f ms, max %.2f ms; reference within %.2f mm of the circle, tool within "
      "%.3f mm of the reference\n",
      sent, static_cast<unsigned long long>(stats.target_samples), latencies.size(),
      Quantile(latencies, 0.5) * 1e3, Quantile(latencies, 0.99) * 1e3,
      Quantile(latencies, 1.0) * 1e3, path_error * 1e3, tool_error * 1e3);
  EXPECT_GE(stats.target_samples, sent * 9 / 10);  // best effort on loopback: hardly any lost
  EXPECT_GE(latencies.size(), sent * 8 / 10);
  for (const double l : latencies) {
    ASSERT_TRUE(std::isfinite(l));
    ASSERT_GT(l, 0.0);  // a sample moves the reference after it was stamped
  }
  // The approach's first-order lag (0.25 s at 1 rad/s) draws the circle 1.5 mm inside; the start
  // from rest and the jerk limit add a little.
  EXPECT_LT(path_error, 4e-3);
  EXPECT_LT(tool_error, 1e-3);  // the ideal plant follows the reference within 1 mm
  EXPECT_EQ(live.session.teleop_ownership().counters.busy, 0u);
}

// A twist stream at 50 Hz that stops: each sample holds 100 ms, and then the tool comes to rest
// within 0.25 s of the last sample; `header.frame_id` tool turns it with the tool.
TEST(DdsTeleopTest, ATwistStreamThatStopsBringsTheToolToRest) {
  Live live;
  TeleopClient client(kDomain);
  ASSERT_TRUE(client.WaitForSimulator(10.0));
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->sim_time > 0.3; }, 5.0));
  const Eigen::Vector3d p0 = live.tool();
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < 50; ++i, next += std::chrono::milliseconds(20)) {  // 1 s
    std::this_thread::sleep_until(next);
    client.SendTwist({0.0, 0.05, 0.0}, {0.0, 0.0, 0.0});
  }
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->teleop.at_rest; }, 3.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::size_t n = live.trace.size();
  // The tick that applied the last sample, and the first one after it where the tool is at rest
  // (below 2 mm/s, as the scripted test).
  std::size_t last = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (live.trace.applied[i] != live.trace.applied[i - 1]) last = i;
  }
  ASSERT_GT(last, 0u);
  double rest = -1.0;
  const double dt = live.scenario.control_period;
  for (std::size_t i = last + 1; i < n; ++i) {
    const double speed = (live.trace.tool[i] - live.trace.tool[i - 1]).norm() / dt;
    if (rest < 0.0 && live.trace.t[i] > live.trace.t[last] + 0.1 && speed < 2e-3) {
      rest = live.trace.t[i] - live.trace.t[last];
    }
  }
  const Eigen::Vector3d moved = live.tool() - p0;
  std::printf(
      "twist at 50 Hz for 1 s: moved %.1f mm in y (%.2f mm off the axis); at rest %.3f s "
      "after the last sample\n",
      moved.y() * 1e3, std::hypot(moved.x(), moved.z()) * 1e3, rest);
  EXPECT_GT(moved.y(), 0.04);  // about 1.1 s at 50 mm/s, less the ramps
  EXPECT_LT(moved.y(), 0.06);
  EXPECT_LT(std::hypot(moved.x(), moved.z()), 2e-3);
  ASSERT_GT(rest, 0.0);
  EXPECT_LT(rest, 0.25);
}

// `--twist-topic /cmd_vel`: unstamped geometry_msgs/Twist, as teleop_twist_keyboard publishes
// it (reliable, Cyclone's default writer QoS), drives the tool in the world frame.
TEST(DdsTeleopTest, AnUnstampedTwistTopicDrivesTheTool) {
  Live live("/cmd_vel");
  Participant p(kDomain);
  const dds_entity_t writer = p.Writer(&geometry_msgs_msg_dds__Twist__desc, "rt/cmd_vel", nullptr);
  ASSERT_TRUE(Participant::WaitMatched(writer, 10.0));
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->sim_time > 0.3; }, 5.0));
  const Eigen::Vector3d p0 = live.tool();
  geometry_msgs_msg_dds__Twist_ twist{};
  twist.linear = {0.0, 0.0, 0.05};
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < 30; ++i, next += std::chrono::milliseconds(20)) {  // 0.6 s
    std::this_thread::sleep_until(next);
    ASSERT_EQ(dds_write(writer, &twist), DDS_RETCODE_OK);
  }
  EXPECT_EQ(live.session.teleop_ownership().owner.rfind("dds/", 0), 0u);
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->teleop.at_rest; }, 3.0));
  const Eigen::Vector3d moved = live.tool() - p0;
  std::printf("/cmd_vel at 50 Hz for 0.6 s: the tool rose %.1f mm\n", moved.z() * 1e3);
  EXPECT_GT(moved.z(), 0.02);
  EXPECT_LT(moved.z(), 0.04);
  EXPECT_GE(live.bridge->stats().twist_samples, 27u);
}

// The owner, another process streaming twists, is killed with SIGKILL. While it owns the target
// a second source is refused and counted busy; after the kill its ownership ends (its 0.5 s
// liveliness lease, or 0.5 s after its last sample), the reference comes to rest within the
// limits, and the second source drives.
TEST(DdsTeleopTest, AKilledOwnerLetsGoAndASecondSourceTakesOver) {
  Live live;
  Child owner({HRISIM_TELEOP_CLIENT, std::to_string(kDomain), "0.0", "0.04", "0.0"});
  ASSERT_GT(owner.pid(), 0);
  ASSERT_TRUE(owner.WaitOutput("owner", 15.0)) << owner.Output();
  const std::string out = owner.Output();
  const std::size_t at = out.find("client ");
  ASSERT_NE(at, std::string::npos);
  const std::string owner_id = out.substr(at + 7, out.find('\n', at) - at - 7);
  EXPECT_EQ(live.session.teleop_ownership().owner, owner_id);

  TeleopClient second(kDomain);
  ASSERT_TRUE(second.WaitForSimulator(10.0));
  const Eigen::Vector3d here = live.tool();
  const std::uint64_t busy_before = live.session.teleop_ownership().counters.busy;
  for (int i = 0; i < 10; ++i) {
    second.SendTarget({here.x(), here.y(), here.z()}, {0.0, 0.0, 0.0, 0.0});
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  const hri::TeleopOwnership during = live.session.teleop_ownership();
  EXPECT_EQ(during.owner, owner_id);
  EXPECT_GE(during.counters.busy - busy_before, 8u) << "the second source was not refused";

  const std::size_t kill_tick = live.trace.size();
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_EQ(kill(owner.pid(), SIGKILL), 0);
  ASSERT_TRUE(WaitFor([&] { return live.session.teleop_ownership().owner.empty(); }, 3.0));
  const double let_go =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->teleop.at_rest; }, 3.0));
  const double rest =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  // No jump after the kill: the reference's acceleration within the 1 m/s^2 limit.
  const std::size_t n = live.trace.size();
  const double dt = live.scenario.control_period;
  double max_accel = 0.0;
  for (std::size_t i = kill_tick + 1; i + 1 < n; ++i) {
    const Eigen::Vector3d a =
        (live.trace.desired[i + 1] - 2.0 * live.trace.desired[i] + live.trace.desired[i - 1]) /
        (dt * dt);
    max_accel = std::max(max_accel, a.norm());
  }
  // The second source takes over.
  const auto asked = std::chrono::steady_clock::now();
  const bool took = WaitFor(
      [&] {
        second.SendTarget({here.x(), here.y(), here.z()}, {0.0, 0.0, 0.0, 0.0});
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        return live.session.teleop_ownership().owner == second.client_id();
      },
      3.0);
  const double took_after =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count();
  std::printf(
      "kill -9 of the owner: it let go %.0f ms later, the reference was at rest %.0f ms "
      "later (largest acceleration %.2f m/s^2); %llu samples of the second source were "
      "refused while it owned the target; the second source took over %.0f ms after "
      "asking\n",
      let_go * 1e3, rest * 1e3, max_accel,
      static_cast<unsigned long long>(during.counters.busy - busy_before), took_after * 1e3);
  // 0.5 s lease or timeout, plus Cyclone's lease check: measured 0.50 s, the bound four times it.
  EXPECT_LT(let_go, 2.0);
  EXPECT_LT(max_accel, 1.05);
  EXPECT_TRUE(took);
}

// rt/hrisim/tool_wrench carries the observer's estimate at the tool tip (world frame), at the
// joint-states rate; rt/hrisim/tool_wrench_tool the same in the tool frame.
TEST(DdsTeleopTest, TheToolWrenchTopicsCarryTheEstimate) {
  Live live;
  Participant p(kDomain);
  const auto reader_on = [&](const char* name) {
    const dds_entity_t topic = dds_create_topic(
        p.get(), &geometry_msgs_msg_dds__WrenchStamped__desc, name, nullptr, nullptr);
    detail_qos::History qos;
    return dds_create_reader(p.get(), topic, qos.get(), nullptr);
  };
  const dds_entity_t world = reader_on("rt/hrisim/tool_wrench");
  const dds_entity_t tool = reader_on("rt/hrisim/tool_wrench_tool");
  ASSERT_GT(world, 0);
  ASSERT_GT(tool, 0);
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->sim_time > 0.3; }, 5.0));
  hri::Push push;
  push.link = "tool";
  push.force = Eigen::Vector3d(10.0, 0.0, 0.0);
  push.duration = 2.0;
  push.start = -1.0;
  push.client_id = "test";
  ASSERT_EQ(live.session.SubmitPush(push).verdict, hri::PushVerdict::kAccepted);
  std::this_thread::sleep_for(std::chrono::milliseconds(1300));
  const auto newest = [](dds_entity_t reader, std::string& frame, int& count) {
    void* samples[64] = {};
    dds_sample_info_t infos[64];
    Eigen::Vector3d f = Eigen::Vector3d::Constant(NAN);
    count = 0;
    for (;;) {
      const dds_return_t k = dds_take(reader, samples, infos, 64, 64);
      if (k <= 0) break;
      for (int i = 0; i < k; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* m = static_cast<const geometry_msgs_msg_dds__WrenchStamped_*>(samples[i]);
        f = Eigen::Vector3d(m->wrench.force.x, m->wrench.force.y, m->wrench.force.z);
        frame = m->header.frame_id ? m->header.frame_id : "";
        ++count;
      }
      dds_return_loan(reader, samples, k);
    }
    return f;
  };
  std::string world_frame, tool_frame;
  int world_count = 0, tool_count = 0;
  const Eigen::Vector3d fw = newest(world, world_frame, world_count);
  const Eigen::Vector3d ft = newest(tool, tool_frame, tool_count);
  const Eigen::Matrix3d r = live.session.Latest()->tool_pose.linear();
  std::printf(
      "tool_wrench: %d samples, force (%.3f, %.3f, %.3f) N in %s for a 10 N push along x; "
      "tool frame |F| %.3f N\n",
      world_count, fw.x(), fw.y(), fw.z(), world_frame.c_str(), ft.norm());
  EXPECT_GT(world_count, 5);
  EXPECT_GT(tool_count, 5);
  EXPECT_EQ(world_frame, "world");
  EXPECT_EQ(tool_frame, "tool");
  EXPECT_LT((fw - push.force).norm(), 0.3);
  EXPECT_LT((r * ft - fw).norm(), 0.05);  // the same wrench, turned into the tool frame
}

// `hrisim target`: 0 once the tool is there, 1 on timeout or refusal, 2 for bad arguments.
TEST(DdsTeleopTest, HrisimTargetExitCodes) {
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {"--position", "0.5", "0"},
           {"--position", "0.5", "0", "abc"},
           {"--position", "4", "0", "0"},
           {"--position", "0.5", "0", "0.4", "--quat", "2", "0", "0", "0"},
           {"--position", "0.5", "0", "0.4", "--quat", "1", "0", "0", "0", "--rpy", "0", "0", "0"},
           {"--position", "0.5", "0", "0.4", "--timeout", "0"},
           {"--position", "0.5", "0", "0.4", "--domain", "300"}}) {
    std::vector<std::string> argv = {HRISIM_BINARY, "target"};
    argv.insert(argv.end(), bad.begin(), bad.end());
    Child child(argv);
    EXPECT_EQ(child.Wait(20.0), 2) << bad[bad.size() - 1] << ": " << child.Output();
  }
  {  // nobody there
    Child child({HRISIM_BINARY, "target", "--position", "0.5", "0", "0.4", "--domain", "65",
                 "--timeout", "1"});
    EXPECT_EQ(child.Wait(20.0), 1) << child.Output();
    EXPECT_NE(child.Output().find("no simulator"), std::string::npos) << child.Output();
  }
  Live live;
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->sim_time > 0.3; }, 5.0));
  const Eigen::Vector3d p0 = live.tool();
  const auto arg = [](double x) { return std::to_string(x); };
  {  // reached
    const Eigen::Vector3d goal = p0 + Eigen::Vector3d(0.0, 0.05, 0.05);
    Child child({HRISIM_BINARY, "target", "--position", arg(goal.x()), arg(goal.y()), arg(goal.z()),
                 "--domain", std::to_string(kDomain), "--timeout", "15", "--tolerance", "0.002"});
    EXPECT_EQ(child.Wait(30.0), 0) << child.Output();
    EXPECT_LT((live.tool() - goal).norm(), 0.002);
  }
  {  // timeout: 0.25 m at 0.25 m/s takes more than 1 s, and the 1.2 s include discovery
    const Eigen::Vector3d goal = live.tool() + Eigen::Vector3d(0.0, 0.25, 0.0);
    Child child({HRISIM_BINARY, "target", "--position", arg(goal.x()), arg(goal.y()), arg(goal.z()),
                 "--domain", std::to_string(kDomain), "--timeout", "1.2"});
    EXPECT_EQ(child.Wait(30.0), 1) << child.Output();
    EXPECT_NE(child.Output().find("timeout"), std::string::npos) << child.Output();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // its ownership lapses
  {  // refused: another source owns the target
    std::atomic<bool> stop{false};
    std::thread other([&] {
      hri::TeleopSample s;
      s.kind = hri::TeleopSample::Kind::kTwist;
      s.client_id = "local-other";
      while (!stop) {
        live.session.SubmitTeleop(s);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
    const Eigen::Vector3d goal = live.tool() + Eigen::Vector3d(0.0, 0.02, 0.0);
    Child child({HRISIM_BINARY, "target", "--position", arg(goal.x()), arg(goal.y()), arg(goal.z()),
                 "--domain", std::to_string(kDomain), "--timeout", "10"});
    const int code = child.Wait(30.0);
    stop = true;
    other.join();
    EXPECT_EQ(code, 1) << child.Output();
    EXPECT_NE(child.Output().find("refused: local-other owns the target"), std::string::npos)
        << child.Output();
  }
}

// `hrisim target` on case 1 (Bullet, friction), as the README shows it: the command exits 0 only
// once the reference rests on the target, so the tool ends within a millimetre of it after the
// command is gone; a target out of reach goes to the reachable point nearest it, said so, exit 0.
TEST(DdsTeleopTest, HrisimTargetLeavesTheToolOnItsTarget) {
  constexpr int kCaseDomain = 67;
  hri::LiveSession session(hri::LoadScenarioFile(hri::ResolveAssetPath("scenarios/case1.yaml")));
  DdsBridge bridge(session, DdsOptions{kCaseDomain, 100.0, 20.0, ""});
  session.Start(true);
  ASSERT_TRUE(WaitFor([&] { return session.Latest()->sim_time > 0.3; }, 5.0));
  const auto settled_at = [&](const Eigen::Vector3d& goal, const char* what) {
    // The command has gone: let the tool settle for 1.5 s of sim time, then measure.
    const double t0 = session.Latest()->sim_time;
    EXPECT_TRUE(WaitFor([&] { return session.Latest()->sim_time > t0 + 1.5; }, 15.0));
    const std::shared_ptr<const hri::Snapshot> s = session.Latest();
    const double tool = (s->tool_pose.translation() - goal).norm();
    const double reference = (s->desired_position - goal).norm();
    std::printf("%s: 1.5 s after the command, the tool %.3f mm and the reference %.4f mm from it\n",
                what, tool * 1e3, reference * 1e3);
    EXPECT_LT(tool, 1e-3) << what;
    EXPECT_LT(reference, 1e-5) << what;  // the printed target's rounding included
  };
  {
    const Eigen::Vector3d goal(0.5, 0.1, 0.4);
    Child child({HRISIM_BINARY, "target", "--position", "0.5", "0.1", "0.4", "--domain",
                 std::to_string(kCaseDomain), "--timeout", "30"});
    ASSERT_EQ(child.Wait(60.0), 0) << child.Output();
    EXPECT_NE(child.Output().find("the reference rests there"), std::string::npos)
        << child.Output();
    settled_at(goal, "reachable target");
  }
  {
    Child child({HRISIM_BINARY, "target", "--position", "1.2", "0", "0.4", "--domain",
                 std::to_string(kCaseDomain), "--timeout", "30"});
    ASSERT_EQ(child.Wait(60.0), 0) << child.Output();
    std::printf("%s", child.Output().c_str());
    EXPECT_NE(child.Output().find("moved to"), std::string::npos) << child.Output();
    EXPECT_NE(child.Output().find("the reachable point nearest the target"), std::string::npos)
        << child.Output();
    // The point it went to, as printed (6 significant digits: within a micrometre).
    Eigen::Vector3d clipped;
    const std::string& out = child.Output();
    const std::size_t at = out.find("the tool reached (");
    ASSERT_NE(at, std::string::npos) << out;
    ASSERT_EQ(std::sscanf(out.c_str() + at, "the tool reached (%lf, %lf, %lf)", &clipped.x(),
                          &clipped.y(), &clipped.z()),
              3)
        << out;
    EXPECT_GT((clipped - Eigen::Vector3d(1.2, 0.0, 0.4)).norm(), 0.1);
    settled_at(clipped, "target out of reach");
  }
  session.Stop();
}

}  // namespace
}  // namespace hrisim::net::test
