// The push arbiter: the same safety rules for every source (validation, clamps, expiry, caps).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "hrisim/hri/simulation/push.h"

namespace hrisim::hri {
namespace {

const control::RobotModel& Model() {
  static const control::RobotModel model =
      control::RobotModel::FromUrdfFile(std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf");
  return model;
}

Push Valid() {
  Push p;
  p.link = "link_4";
  p.point = Eigen::Vector3d(0.0, 0.0, 0.1);
  p.force = Eigen::Vector3d(0.0, 0.0, 40.0);
  p.start = 1.0;
  p.duration = 2.0;
  p.client_id = "a";
  return p;
}

TEST(PushArbiter, ValidPushActsDuringItsIntervalOnlyAndExpires) {
  PushArbiter arbiter(Model());
  ASSERT_EQ(arbiter.Submit(Valid(), 0.0).verdict, PushVerdict::kAccepted);
  std::vector<ActiveWrench> w;
  arbiter.Collect(0.5, w);
  EXPECT_TRUE(w.empty());
  arbiter.Collect(1.5, w);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].link_index, 3);
  EXPECT_DOUBLE_EQ(w[0].force.z(), 40.0);
  arbiter.Collect(3.0, w);
  EXPECT_TRUE(w.empty());
  EXPECT_EQ(arbiter.active_count(), 0u);
  EXPECT_EQ(arbiter.counters().applied, 1u);
}

TEST(PushArbiter, RejectsBadInputByReason) {
  PushArbiter arbiter(Model());
  Push p = Valid();
  p.force.x() = std::nan("");
  EXPECT_EQ(arbiter.Submit(p, 0).verdict, PushVerdict::kNonFinite);
  p = Valid();
  p.link = "link_9";
  const SubmitResult unknown = arbiter.Submit(p, 0);
  EXPECT_EQ(unknown.verdict, PushVerdict::kUnknownLink);
  EXPECT_NE(unknown.message.find("link_9"), std::string::npos);
  p = Valid();
  p.link = "base_link";
  EXPECT_EQ(arbiter.Submit(p, 0).verdict, PushVerdict::kUnknownLink);
  p = Valid();
  p.point = Eigen::Vector3d(0.0, 0.31, 0.0);
  EXPECT_EQ(arbiter.Submit(p, 0).verdict, PushVerdict::kPointTooFar);
  for (double d : {0.0, -1.0, 5.01}) {
    p = Valid();
    p.duration = d;
    EXPECT_EQ(arbiter.Submit(p, 0).verdict, PushVerdict::kBadDuration) << d;
  }
  p = Valid();
  p.client_id = std::string(65, 'x');
  EXPECT_EQ(arbiter.Submit(p, 0).verdict, PushVerdict::kOversizedString);
  const PushCounters c = arbiter.counters();
  EXPECT_EQ(c.accepted, 0u);
  EXPECT_EQ(c.rejected_total(), 8u);
  EXPECT_EQ(c.rejected[static_cast<int>(PushVerdict::kBadDuration)], 3u);
}

TEST(PushArbiter, ClampsForceAndTorqueToTheLimits) {
  PushArbiter arbiter(Model());
  Push p = Valid();
  p.force = Eigen::Vector3d(300.0, 0.0, 400.0);  // 500 N
  p.torque = Eigen::Vector3d(0.0, 50.0, 0.0);
  const SubmitResult r = arbiter.Submit(p, 0.0);
  ASSERT_EQ(r.verdict, PushVerdict::kAccepted);
  EXPECT_TRUE(r.force_clamped);
  EXPECT_TRUE(r.torque_clamped);
  std::vector<ActiveWrench> w;
  arbiter.Collect(1.5, w);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NEAR(w[0].force.norm(), 150.0, 1e-9);
  EXPECT_NEAR(w[0].force.x() / w[0].force.z(), 0.75, 1e-12);  // direction kept
  EXPECT_NEAR(w[0].torque.norm(), 20.0, 1e-9);
  EXPECT_EQ(arbiter.counters().force_clamped, 1u);
}

// Found by tests/fuzz/fuzz_push: norm() of such a force is inf, and the clamp made it zero.
// A clamped vector is never longer than the limit, not even by rounding (scaling alone leaves
// several in a hundred an ulp above it), so that a recorded push reads back within the bounds.
TEST(PushArbiter, AClampedVectorIsNeverLongerThanTheLimit) {
  std::uint64_t state = 12345;
  auto uniform = [&state] {  // xorshift64*, in [-1000, 1000)
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return static_cast<double>((state * 2685821657736338717ull) >> 11) * 0x1.0p-53 * 2000.0 -
           1000.0;
  };
  int clamped = 0;
  for (int i = 0; i < 100000; ++i) {
    Eigen::Vector3d v(uniform(), uniform(), uniform());
    const Eigen::Vector3d before = v;
    if (!ClampNorm(v, 150.0)) continue;
    ++clamped;
    ASSERT_LE(v.norm(), 150.0) << before.transpose();
    ASSERT_GT(v.norm(), 150.0 * (1.0 - 1e-15)) << before.transpose();
    ASSERT_GT(v.normalized().dot(before.normalized()), 1.0 - 1e-15);
  }
  EXPECT_GT(clamped, 90000);  // nearly all of the cube lies outside the 150 N ball
}

TEST(PushArbiter, ClampsHugeFiniteForcesAlongTheirDirection) {
  PushArbiter arbiter(Model());
  Push p = Valid();
  const double big = std::numeric_limits<double>::max();
  p.force = Eigen::Vector3d(big, 0.0, big);
  p.torque = Eigen::Vector3d(0.0, -1e200, 0.0);
  const SubmitResult r = arbiter.Submit(p, 0.0);
  ASSERT_EQ(r.verdict, PushVerdict::kAccepted);
  EXPECT_TRUE(r.force_clamped);
  EXPECT_TRUE(r.torque_clamped);
  std::vector<ActiveWrench> w;
  arbiter.Collect(1.5, w);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NEAR(w[0].force.x(), 150.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(w[0].force.z(), 150.0 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(w[0].torque.y(), -20.0, 1e-12);
  p.point = Eigen::Vector3d(1e300, 0.0, 0.0);
  const SubmitResult far = arbiter.Submit(p, 0.0);
  EXPECT_EQ(far.verdict, PushVerdict::kPointTooFar);
  EXPECT_EQ(far.message.find("inf"), std::string::npos) << far.message;
}

TEST(PushArbiter, EndClientRemovesItsPushesAtOnce) {
  PushArbiter arbiter(Model());
  Push a = Valid(), b = Valid();
  b.client_id = "b";
  arbiter.Submit(a, 0.0);
  arbiter.Submit(b, 0.0);
  arbiter.EndClient("a");
  std::vector<ActiveWrench> w;
  arbiter.Collect(1.5, w);
  EXPECT_EQ(w.size(), 1u);
}

// A client's pushes end gently: one in force fades along half a cosine, one to come is dropped,
// and a push inserted from another admission under the same key number stays.
TEST(PushArbiter, FadeOutClientFadesPushesInForceAndDropsThoseToCome) {
  PushArbiter arbiter(Model());
  Push now = Valid();
  now.client_id = "script";
  ASSERT_EQ(arbiter.Submit(now, 0.0).verdict, PushVerdict::kAccepted);  // 1 s to 3 s
  Push later = now;
  later.start = 5.0;
  ASSERT_EQ(arbiter.Submit(later, 0.0).verdict, PushVerdict::kAccepted);
  AdmittedPush other;  // another admission's client with the same key number
  PushAdmission admission(Model());
  Push person = Valid();
  person.client_id = "person";
  ASSERT_EQ(admission.Admit(person, 0.0, other).verdict, PushVerdict::kAccepted);
  arbiter.Insert(other, 0.0);
  std::vector<ActiveWrench> w;
  arbiter.Collect(1.5, w);
  ASSERT_EQ(w.size(), 2u);
  arbiter.FadeOutClient("script", 1.5, 0.5);
  const auto script_force = [&](double t) {
    arbiter.Collect(t, w);
    double f = 0.0;
    for (const ActiveWrench& a : w) f += a.force.z();
    return f - (t < 3.0 ? 40.0 : 0.0);  // less the other client's push, unchanged
  };
  EXPECT_NEAR(script_force(1.5), 40.0, 1e-9);
  EXPECT_NEAR(script_force(1.625), 40.0 * 0.5 * (1.0 + std::cos(M_PI * 0.25)), 1e-9);
  EXPECT_NEAR(script_force(1.75), 20.0, 1e-9);
  EXPECT_NEAR(script_force(1.99), 40.0 * 0.5 * (1.0 + std::cos(M_PI * 0.98)), 1e-9);
  EXPECT_NEAR(script_force(2.0), 0.0, 1e-9);
  EXPECT_EQ(arbiter.active_count(), 1u);      // the other client's
  EXPECT_NEAR(script_force(5.5), 0.0, 1e-9);  // the push to come was dropped
  EXPECT_EQ(arbiter.active_count(), 0u);
  EXPECT_EQ(arbiter.counters().applied, 2u);
}

TEST(PushArbiter, CapsClientsAndRatePerClient) {
  PushLimits limits;
  limits.max_clients = 3;
  PushArbiter arbiter(Model(), limits);
  for (int i = 0; i < 3; ++i) {
    Push p = Valid();
    p.client_id = "c" + std::to_string(i);
    EXPECT_EQ(arbiter.Submit(p, 0.0).verdict, PushVerdict::kAccepted);
  }
  Push extra = Valid();
  extra.client_id = "c3";
  EXPECT_EQ(arbiter.Submit(extra, 0.0).verdict, PushVerdict::kTooManyClients);
  // One client flooding at one instant: the burst of 20 passes, the rest is rate limited.
  int accepted = 0, limited = 0;
  Push flood = Valid();
  flood.client_id = "c0";
  for (int i = 0; i < 100; ++i) {
    const PushVerdict v = arbiter.Submit(flood, 0.0).verdict;
    accepted += v == PushVerdict::kAccepted;
    limited += v == PushVerdict::kRateLimited;
  }
  EXPECT_EQ(limited, 100 - accepted);
  EXPECT_LE(accepted, 20);
  EXPECT_GE(accepted, 15);
}

// With the default limits (README, "Limits": 16 clients pushing at once): 16 clients with pushes
// in force are taken, the 17th is refused with the reason and the cap in its message, and it is
// taken once one of the 16 has no push in force any more.
TEST(PushArbiter, SixteenClientsPushAtOnceByDefault) {
  EXPECT_EQ(PushLimits{}.max_clients, 16u);
  PushArbiter arbiter(Model());
  for (int i = 0; i < 16; ++i) {
    Push p = Valid();  // from t = 1 s to 3 s
    p.client_id = "c" + std::to_string(i);
    if (i == 0) p.duration = 0.5;  // c0's push is over at 1.5 s
    EXPECT_EQ(arbiter.Submit(p, 0.0).verdict, PushVerdict::kAccepted) << p.client_id;
  }
  Push seventeenth = Valid();
  seventeenth.client_id = "c16";
  const SubmitResult refused = arbiter.Submit(seventeenth, 0.5);
  EXPECT_EQ(refused.verdict, PushVerdict::kTooManyClients);
  EXPECT_EQ(refused.message, "at most 16 clients may push at once");
  EXPECT_STREQ(VerdictName(refused.verdict), "too_many_clients");
  EXPECT_EQ(arbiter.counters().rejected[static_cast<int>(PushVerdict::kTooManyClients)], 1u);
  // An existing client may push again while at the cap.
  Push again = Valid();
  again.client_id = "c5";
  EXPECT_EQ(arbiter.Submit(again, 0.5).verdict, PushVerdict::kAccepted);
  // c0's push is over at 1.5 s: the 17th client takes its place.
  EXPECT_EQ(arbiter.Submit(seventeenth, 1.6).verdict, PushVerdict::kAccepted);
}

// The bucket refills at max_rate_per_client (200/s by default): emptied at t = 0, it gives one push
// per 5 ms after, and the whole burst of 20 back after 0.1 s; a bucket that never refilled, or
// refilled at once, fails here.
TEST(PushArbiter, TheRateLimitRefillsAtItsRate) {
  PushArbiter arbiter(Model());
  Push p = Valid();
  p.duration = 0.001;  // short pushes: the client cap plays no part
  const auto burst = [&](double now) {
    int accepted = 0;
    while (arbiter.Submit(p, now).verdict == PushVerdict::kAccepted && accepted < 1000) ++accepted;
    return accepted;
  };
  EXPECT_EQ(burst(0.0), 20);
  EXPECT_EQ(burst(0.0), 0);
  EXPECT_EQ(burst(0.004), 0);   // 0.8 of a push refilled
  EXPECT_EQ(burst(0.0051), 1);  // one
  EXPECT_EQ(burst(0.0302), 5);  // 25 ms later: five
  EXPECT_EQ(burst(1.0), 20);    // full again, and no more than the burst
}

TEST(PushArbiter, ProfilesRiseAndFall) {
  EXPECT_DOUBLE_EQ(ProfileFactor(PushProfile::kStep, 0.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(ProfileFactor(PushProfile::kStep, 1.0, 1.0), 0.0);
  EXPECT_NEAR(ProfileFactor(PushProfile::kHalfSine, 0.5, 1.0), 1.0, 1e-15);
  EXPECT_NEAR(ProfileFactor(PushProfile::kHalfSine, 0.25, 1.0), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(ProfileFactor(PushProfile::kRamp, 0.15, 3.0), 0.5, 1e-12);
  EXPECT_NEAR(ProfileFactor(PushProfile::kRamp, 1.5, 3.0), 1.0, 1e-12);
  EXPECT_NEAR(ProfileFactor(PushProfile::kRamp, 2.85, 3.0), 0.5, 1e-12);
}

}  // namespace
}  // namespace hrisim::hri
