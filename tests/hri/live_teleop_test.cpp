// Live teleoperation through the live session: the admission's rules (one owner, the ownership
// timeout, dropped samples), taking control of a moving scenario without a jump, an owner that
// goes, Reset giving the script back, and the tool wrench estimate against a known push. Real
// time on the ideal plant (the ownership clock is the wall clock).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/hri/simulation/teleop_input.h"

namespace hrisim::hri {
namespace {

using namespace std::chrono_literals;

Scenario IdealTracking() {
  return LoadScenarioFile(ResolveAssetPath("scenarios/ideal_tracking.yaml"));
}

bool WaitFor(const std::function<bool()>& done, double timeout) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return done();
}

// The reference and the tool at every tick, written by the sim thread into preallocated slots.
struct TickTrace {
  static constexpr std::size_t kCapacity = 20000;  // 40 s at 2 ms
  std::vector<double> t = std::vector<double>(kCapacity);
  std::vector<Eigen::Vector3d> desired = std::vector<Eigen::Vector3d>(kCapacity);
  std::vector<Eigen::Vector3d> tool = std::vector<Eigen::Vector3d>(kCapacity);
  std::vector<char> live = std::vector<char>(kCapacity);
  std::vector<char> has_target = std::vector<char>(kCapacity);
  std::atomic<std::size_t> count{0};

  void Attach(LiveSession& session) {
    session.AddTickObserver([this](const Session& s) {
      const std::size_t i = count.load(std::memory_order_relaxed);
      if (i >= kCapacity) return;
      t[i] = s.last().t;
      desired[i] = s.last().desired_position;
      tool[i] = s.last().position;
      live[i] = s.teleop().live ? 1 : 0;
      has_target[i] = s.teleop().target.has_value() ? 1 : 0;
      count.store(i + 1, std::memory_order_release);
    });
  }
};

TeleopSample Target(const std::string& client, const Eigen::Vector3d& p) {
  TeleopSample s;
  s.kind = TeleopSample::Kind::kTarget;
  s.position = p;
  s.client_id = client;
  return s;
}

TeleopSample TakeControl(const std::string& client) {
  TeleopSample s;
  s.kind = TeleopSample::Kind::kTakeControl;
  s.client_id = client;
  return s;
}

TEST(TeleopAdmission, OneOwnerUntilHalfASecondAfterItsLastSample) {
  TeleopAdmission admission;
  const Eigen::Vector3d p(0.5, 0.0, 0.4);
  TeleopResult a = admission.Admit(Target("a", p), 10.0);
  EXPECT_EQ(a.verdict, TeleopVerdict::kAccepted);
  EXPECT_TRUE(a.took_ownership);
  EXPECT_EQ(admission.Owner(10.0), "a");
  // b is refused while a owns it, and the refusal names a.
  TeleopResult b = admission.Admit(Target("b", p), 10.3);
  EXPECT_EQ(b.verdict, TeleopVerdict::kBusy);
  EXPECT_NE(b.message.find("a owns the target"), std::string::npos) << b.message;
  // a's next sample refreshes its ownership: b is still refused 0.4 s after it.
  EXPECT_EQ(admission.Admit(Target("a", p), 10.4).verdict, TeleopVerdict::kAccepted);
  EXPECT_EQ(admission.Admit(Target("b", p), 10.8).verdict, TeleopVerdict::kBusy);
  // 0.5 s after a's last sample, b takes over.
  EXPECT_EQ(admission.Owner(10.95), "");
  b = admission.Admit(Target("b", p), 10.95);
  EXPECT_EQ(b.verdict, TeleopVerdict::kAccepted);
  EXPECT_TRUE(b.took_ownership);
  // End lets go at once; only the owner can be ended.
  EXPECT_FALSE(admission.End("a"));
  EXPECT_TRUE(admission.End("b"));
  EXPECT_EQ(admission.Owner(11.0), "");
  EXPECT_EQ(admission.counters().busy, 2u);
  EXPECT_EQ(admission.counters().takeovers, 2u);
  EXPECT_EQ(admission.counters().accepted, 3u);
}

TEST(TeleopAdmission, NonFiniteAndOversizedSamplesAreDroppedAndCounted) {
  TeleopAdmission admission;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  TeleopSample s = Target("a", Eigen::Vector3d(nan, 0, 0.4));
  EXPECT_EQ(admission.Admit(s, 0.0).verdict, TeleopVerdict::kNonFinite);
  s = Target("a", Eigen::Vector3d(4.0, 0, 0.4));
  TeleopResult r = admission.Admit(s, 0.0);
  EXPECT_EQ(r.verdict, TeleopVerdict::kOversized);
  EXPECT_NE(r.message.find("beyond 3 m"), std::string::npos) << r.message;
  s = Target("a", Eigen::Vector3d(0.5, 0, 0.4));
  s.orientation = Eigen::Vector4d(2, 0, 0, 0);
  EXPECT_EQ(admission.Admit(s, 0.0).verdict, TeleopVerdict::kOversized);
  TeleopSample twist;
  twist.kind = TeleopSample::Kind::kTwist;
  twist.client_id = "a";
  twist.linear = Eigen::Vector3d(3.0, 0, 0);
  r = admission.Admit(twist, 0.0);
  EXPECT_EQ(r.verdict, TeleopVerdict::kOversized);
  EXPECT_NE(r.message.find("linear: 3 m/s is beyond 2 m/s"), std::string::npos) << r.message;
  twist.linear = Eigen::Vector3d(0.1, 0, 0);
  twist.angular = Eigen::Vector3d(0, 0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(admission.Admit(twist, 0.0).verdict, TeleopVerdict::kNonFinite);
  twist.client_id = std::string(200, 'x');
  twist.angular.setZero();
  EXPECT_EQ(admission.Admit(twist, 0.0).verdict, TeleopVerdict::kOversized);
  EXPECT_EQ(admission.counters().dropped, 6u);
  EXPECT_EQ(admission.counters().accepted, 0u);
  EXPECT_EQ(admission.Owner(0.0), "");  // a dropped sample owns nothing
}

// (0, 0, 0, 0) keeps the orientation; a quaternion so small that its norm underflows to 0 is not
// that, and no rotation either (the session would drop it after the admission took it).
TEST(TeleopAdmission, OnlyAnExactZeroQuaternionKeepsTheOrientation) {
  TeleopAdmission admission;
  TeleopSample s = Target("a", Eigen::Vector3d(0.5, 0, 0.4));
  EXPECT_EQ(admission.Admit(s, 0.0).verdict, TeleopVerdict::kAccepted);
  s.orientation = Eigen::Vector4d(-0.0, 0.0, -0.0, 0.0);
  EXPECT_EQ(admission.Admit(s, 0.0).verdict, TeleopVerdict::kAccepted);
  s.orientation = Eigen::Vector4d(1e-300, 0, 0, 0);
  ASSERT_EQ(s.orientation.norm(), 0.0);
  const TeleopResult r = admission.Admit(s, 0.0);
  EXPECT_EQ(r.verdict, TeleopVerdict::kOversized);
  EXPECT_NE(r.message.find("its norm is 0"), std::string::npos) << r.message;
  s.orientation = Eigen::Vector4d(0.0, 1.009, 0.0, 0.0);  // within the 0.01 tolerance
  EXPECT_EQ(admission.Admit(s, 0.0).verdict, TeleopVerdict::kAccepted);
  s.orientation = Eigen::Vector4d(0.0, 1.011, 0.0, 0.0);
  EXPECT_EQ(admission.Admit(s, 0.0).verdict, TeleopVerdict::kOversized);
}

// Taking control of ideal_tracking in the middle of its 0.3 m line: the reference goes on from
// where the plan was, with the velocity it had, and comes to rest within the limits; the scenario
// never counts as finished afterwards, and Reset gives the script back.
TEST(LiveTeleop, TakingControlMidMotionContinuesTheReferenceWithoutAJump) {
  const Scenario scenario = IdealTracking();
  LiveSession live(scenario);
  TickTrace trace;
  trace.Attach(live);
  live.Start(true);
  // The line starts at 1 s and cruises from 2 s (0.15 m/s^2 to 0.0316 m/s...).
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time > 3.0; }, 10.0));
  const TeleopResult r = live.SubmitTeleop(TakeControl("local-a"));
  ASSERT_EQ(r.verdict, TeleopVerdict::kAccepted) << r.message;
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->teleop.live; }, 2.0));
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->teleop.at_rest; }, 3.0));
  const std::shared_ptr<const Snapshot> held = live.Latest();
  EXPECT_TRUE(held->teleop.active);
  EXPECT_FALSE(held->finished);
  const std::size_t n = trace.count.load(std::memory_order_acquire);
  std::size_t handover = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (trace.live[i] && !trace.live[i - 1]) handover = i;
  }
  ASSERT_GT(handover, 2u);
  // Velocity before the hand-over, and the largest acceleration of the reference around it.
  const double dt = scenario.control_period;
  const double speed_before =
      (trace.desired[handover - 1] - trace.desired[handover - 2]).norm() / dt;
  // On the constrained rows (x, y) the online reference starts from the plan's state; on the
  // free row (z) from the measured tool, a few micrometres off the plan on the ideal plant.
  double max_accel = 0.0, stop_time = -1.0;
  for (std::size_t i = handover - 1; i + 1 < n; ++i) {
    Eigen::Vector3d a =
        (trace.desired[i + 1] - 2.0 * trace.desired[i] + trace.desired[i - 1]) / (dt * dt);
    if (i == handover - 1 || i == handover) a.z() = 0.0;  // the step onto the measured z
    max_accel = std::max(max_accel, a.norm());
    const double v = (trace.desired[i + 1] - trace.desired[i]).norm() / dt;
    if (stop_time < 0.0 && v < 1e-5) stop_time = trace.t[i] - trace.t[handover];
  }
  const double z_step = std::abs(
      (trace.desired[handover] - 2.0 * trace.desired[handover - 1] + trace.desired[handover - 2])
          .z());
  double max_error = 0.0;
  for (std::size_t i = handover; i < n; ++i) {
    max_error = std::max(max_error, (trace.desired[i] - trace.tool[i]).norm());
  }
  std::cout << "hand-over at t = " << trace.t[handover] << " s at " << speed_before * 1e3
            << " mm/s; largest reference acceleration after it " << max_accel
            << " m/s^2 (limit 1); at rest " << stop_time << " s later; tool within "
            << max_error * 1e3 << " mm of the reference; the free z row stepped " << z_step * 1e6
            << " um onto the measured tool\n";
  EXPECT_GT(speed_before, 0.02);  // it was moving: the line cruises at about 32 mm/s
  // The online reference is jerk-limited from the plan's state: no jump, the acceleration within
  // the generator's limit (1 m/s^2; 5 % for the finite difference of a 2 ms sampled curve).
  EXPECT_LT(max_accel, 1.05);
  EXPECT_LT(z_step, 1e-4);  // no visible jump: well under 0.1 mm
  EXPECT_GT(stop_time, 0.0);
  EXPECT_LT(stop_time, 0.5);   // 32 mm/s brakes at 1 m/s^2 in 32 ms plus the jerk ramps
  EXPECT_LT(max_error, 1e-3);  // the ideal plant follows the reference within 1 mm

  live.Reset();
  ASSERT_TRUE(
      WaitFor([&] { return live.Latest()->sim_time < 0.5 && !live.Latest()->teleop.live; }, 5.0));
  EXPECT_FALSE(live.Latest()->teleop.active);  // the script's trajectory again
  live.Stop();
}

// A second source is refused while the first owns the target; when the owner goes (End), the
// reference comes to rest within the limits short of its target, and the other source may drive.
// The owner renews its target until it goes, so that neither its ownership (0.5 s after its last
// sample) nor its target lapses by itself: only End lets go.
TEST(LiveTeleop, TheOwnerGoesAndTheReferenceComesToRestWithoutAJump) {
  const Scenario scenario = IdealTracking();
  LiveSession live(scenario);
  TickTrace trace;
  trace.Attach(live);
  live.Start(true);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time > 0.2; }, 5.0));
  const Eigen::Vector3d start = live.Latest()->desired_position;
  const Eigen::Vector3d far = start + Eigen::Vector3d(0.0, 0.0, 0.25);  // 1 s at 0.25 m/s
  ASSERT_EQ(live.SubmitTeleop(Target("owner", far)).verdict, TeleopVerdict::kAccepted);
  const TeleopResult busy = live.SubmitTeleop(Target("other", start));
  EXPECT_EQ(busy.verdict, TeleopVerdict::kBusy);
  EXPECT_EQ(live.teleop_ownership().owner, "owner");
  EXPECT_EQ(live.teleop_ownership().counters.busy, 1u);
  // Let it cruise (0.08 m, at full speed: 0.25 m/s), renewing its target, then the owner goes.
  ASSERT_TRUE(WaitFor(
      [&] {
        EXPECT_EQ(live.SubmitTeleop(Target("owner", far)).verdict, TeleopVerdict::kAccepted);
        return (live.Latest()->desired_position - start).z() > 0.08;
      },
      30.0));  // 0.4 s at the limits; ten times the ownership timeout and more
  live.EndTeleopClient("owner");
  EXPECT_EQ(live.teleop_ownership().owner, "");  // at once: its last sample was just taken
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->teleop.at_rest; }, 30.0));
  const std::shared_ptr<const Snapshot> rest = live.Latest();
  EXPECT_FALSE(rest->teleop.target.has_value());
  const double stopped_at = (rest->desired_position - start).z();
  // The tick that took the End: the first whose target is gone.
  const std::size_t n = trace.count.load(std::memory_order_acquire);
  std::size_t end_tick = n;
  bool had_target = false;
  for (std::size_t i = 0; i < n && end_tick == n; ++i) {
    if (trace.has_target[i]) had_target = true;
    if (had_target && !trace.has_target[i]) end_tick = i;
  }
  ASSERT_TRUE(had_target);
  ASSERT_LT(end_tick, n) << "the target was never let go of";
  const double went_at = (trace.desired[end_tick] - start).z();
  // From full speed v = 0.25 m/s the generator brakes at a = 1 m/s^2 after a jerk ramp of
  // a / j = 25 ms (j = 40 m/s^3): it stops within v^2 / (2 a) + v a / j = 37.5 mm.
  const double braking = 0.25 * 0.25 / 2.0 + 0.25 * 1.0 / 40.0;
  std::cout << "the owner went at " << went_at << " m (t = " << trace.t[end_tick]
            << " s); the reference stopped " << stopped_at
            << " m from its start, its target 0.25 m away\n";
  EXPECT_GT(went_at, 0.08);
  EXPECT_LT(stopped_at - went_at, braking);
  EXPECT_GT(stopped_at - went_at, 0.0);
  // No jump anywhere: the reference's acceleration stays within the limit.
  const double dt = scenario.control_period;
  double max_accel = 0.0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector3d a =
        (trace.desired[i + 1] - 2.0 * trace.desired[i] + trace.desired[i - 1]) / (dt * dt);
    max_accel = std::max(max_accel, a.norm());
  }
  EXPECT_LT(max_accel, 1.05);
  // Now the other source drives.
  const TeleopResult other = live.SubmitTeleop(Target("other", start));
  EXPECT_EQ(other.verdict, TeleopVerdict::kAccepted) << other.message;
  EXPECT_TRUE(other.took_ownership);
  // Another scenario counts its own refusals: the busy count starts from zero.
  EXPECT_EQ(live.teleop_ownership().counters.busy, 1u);
  live.ChangeScenario(LoadScenarioFile(ResolveAssetPath("scenarios/case2.yaml")));
  EXPECT_EQ(live.teleop_ownership().counters.busy, 0u);
  EXPECT_EQ(live.teleop_ownership().counters.dropped, 0u);
  live.Stop();
}

// A target beyond the reach is clipped to the nearest reachable point, the answer and the
// snapshot say so in words, and the tool goes there.
TEST(LiveTeleop, AnUnreachableTargetIsClippedAndReported) {
  LiveSession live(IdealTracking());
  live.Start(true);
  const TeleopResult r = live.SubmitTeleop(Target("a", Eigen::Vector3d(1.6, 0.0, 0.4)));
  ASSERT_EQ(r.verdict, TeleopVerdict::kAccepted);
  EXPECT_TRUE(r.clipped);
  EXPECT_NE(r.message.find("the arm reaches"), std::string::npos) << r.message;
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->teleop.clipped == 1; }, 2.0));
  const std::shared_ptr<const Snapshot> s = live.Latest();
  EXPECT_EQ(s->teleop.message, r.message);
  ASSERT_TRUE(s->teleop.target.has_value());
  EXPECT_LT((*s->teleop.target - r.position).norm(), 1e-9);
  live.Stop();
}

// A twist at the full 0.25 m/s straight out from the shoulder runs into the workspace's wrist
// sphere and stops there, before the stretched arm's joint speeds trip a reflex.
TEST(LiveTeleop, AFullSpeedTwistOutwardStopsBeforeTheArmIsStretched) {
  LiveSession live(IdealTracking());
  live.Start(true);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time > 0.2; }, 5.0));
  TeleopSample twist;
  twist.kind = TeleopSample::Kind::kTwist;
  twist.linear = Eigen::Vector3d(0.25, 0.0, 0.0);
  twist.client_id = "stick";
  // 3 s of sim time (0.75 m: far beyond the reach), a twist every 20 ms of wall clock (each holds
  // 100 ms); the sim time waited for up to 30 s.
  const double t0 = live.Latest()->sim_time;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (live.Latest()->sim_time < t0 + 3.0 && std::chrono::steady_clock::now() < deadline) {
    ASSERT_EQ(live.SubmitTeleop(twist).verdict, TeleopVerdict::kAccepted);
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_GE(live.Latest()->sim_time, t0 + 3.0);
  const std::shared_ptr<const Snapshot> s = live.Latest();
  ASSERT_TRUE(s->teleop.live);
  EXPECT_FALSE(s->reflex.has_value()) << s->reflex->name;
  const Eigen::Vector3d shoulder = s->link_poses[1].translation();
  const double wrist = (s->link_poses[5].translation() - shoulder).norm();
  const double stretched = control::ComputeArmReach(*live.model()).wrist_radius;
  std::cout << "the wrist stopped " << wrist << " m from the shoulder ("
            << 100.0 * wrist / stretched
            << " % of the stretched arm), the tool at x = " << s->tool_pose.translation().x()
            << " m; the fastest joint " << s->dq.cwiseAbs().maxCoeff() << " rad/s at the end\n";
  EXPECT_LT(wrist / stretched, 0.951);
  EXPECT_GT(wrist / stretched, 0.9);  // it did go out to the edge
  live.Stop();
}

// While a reflex holds the arm no teleoperation sample is taken (a reset clears it).
TEST(LiveTeleop, NoTeleoperationWhileAReflexHoldsTheArm) {
  Scenario scenario = IdealTracking();
  // 0.3 m in 0.3 s asks joint 1 for more than its speed limit: the joint_velocity reflex trips.
  PositionMotion fast;
  fast.delta = Eigen::Vector3d(0.0, 0.3, 0.0);
  fast.start = 0.2;
  fast.acceleration = 20.0;
  fast.duration = 0.3;
  scenario.trajectory.position = fast;
  LiveSession live(scenario);
  live.Start(true);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->reflex.has_value(); }, 5.0));
  const TeleopResult r = live.SubmitTeleop(TakeControl("late"));
  EXPECT_EQ(r.verdict, TeleopVerdict::kReflex);
  EXPECT_NE(r.message.find("reflex"), std::string::npos) << r.message;
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(live.Latest()->teleop.live);
  EXPECT_EQ(live.teleop_ownership().owner, "");
  live.Stop();
}

// The tool wrench is the observer's estimate mapped to the tip: with a known push on the tool of
// the ideal plant (an exact model), it reads the push force once the observer has converged.
TEST(LiveTeleop, TheToolWrenchEstimateMatchesAPushAtTheTool) {
  LiveSession live(IdealTracking());
  live.Start(true);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time > 0.2; }, 5.0));
  Push push;
  push.link = "tool";
  push.force = Eigen::Vector3d(0.0, 12.0, -6.0);
  push.duration = 2.0;
  push.start = -1.0;
  push.client_id = "test";
  ASSERT_EQ(live.SubmitPush(push).verdict, PushVerdict::kAccepted);
  const double t0 = live.Latest()->sim_time;
  // K_I = 10 1/s: after 1 s the observer is within e^-10 of the step.
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time > t0 + 1.2; }, 5.0));
  const std::shared_ptr<const Snapshot> s = live.Latest();
  const ToolWrench w = EstimatedToolWrench(*s, *live.model());
  std::cout << "tool force estimate " << w.force.transpose() << " N for a push of "
            << push.force.transpose() << " N; torque " << w.torque.transpose() << " N m\n";
  // The push acts at link_7's origin ("tool" names link_7): its moment about the tool tip is
  // r x F with r from the tip to that origin.
  const Eigen::Vector3d r = s->link_poses[6].translation() - s->tool_pose.translation();
  const Eigen::Vector3d moment = r.cross(push.force);
  std::cout << "expected moment about the tip " << moment.transpose() << " N m\n";
  EXPECT_LT((w.force - push.force).norm(), 0.3);  // 2.2 % of 13.4 N
  EXPECT_LT((w.torque - moment).norm(), 0.05);
  live.Stop();
}

}  // namespace
}  // namespace hrisim::hri
