// The clients' reading of rt/hrisim/status without a DDS participant: the sample as `hrisim push`
// and `hrisim target` read it (text printable and bounded), the answer to a push, and when a
// target counts as reached or refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "dds_samples.h"
#include "hrisim/net/dds_client.h"

namespace hrisim::net {
namespace {

TEST(StatusReading, TextIsPrintableAndBoundedAndNumbersAreCopied) {
  std::string scenario = "case1";
  std::string message = "moved \x1b]0;owned\x07 to\n(0.5, 0, 0.4)";
  std::string recording(3000, 'r');
  recording.replace(1023, 2, "\xc3\xa9");  // an é across the 1024-byte cut
  hrisim_msgs_msg_dds__Status_ s{};
  s.scenario = scenario.data();
  s.mode = nullptr;
  s.teleop_message = message.data();
  s.recording = recording.data();
  s.sim_time = 1.25;
  s.tool_pose.orientation = {0.0, 1.0, 0.0, 0.0};  // x, y, z, w
  const StatusView v = detail::StatusFromSample(s);
  EXPECT_EQ(v.scenario, "case1");
  EXPECT_EQ(v.mode, "");
  EXPECT_EQ(v.teleop_message, "moved \\x1b]0;owned\\x07 to\\x0a(0.5, 0, 0.4)");
  EXPECT_EQ(v.recording, std::string(1023, 'r'));  // cut before the é, not inside it
  EXPECT_EQ(v.sim_time, 1.25);
  EXPECT_EQ(v.tool_orientation[0], 0.0);  // w first
  EXPECT_EQ(v.tool_orientation[2], 1.0);
}

StatusView WithAcks(std::vector<PushAckView> acks) {
  StatusView v;
  v.acks = std::move(acks);
  return v;
}

TEST(StatusReading, APushIsAnsweredByItsOwnAcksARejectionFirst) {
  const PushAckView applied{"cli-1", 2, "accepted", true, 1.5, 7};
  const PushAckView accepted{"cli-1", 2, "accepted", false, 0.0, 0};
  const PushAckView rejected{"cli-1", 2, "rate_limited", false, 0.0, 0};
  const PushAckView other_seq{"cli-1", 3, "unknown_link", false, 0.0, 0};
  const PushAckView other_client{"cli-9", 2, "unknown_link", false, 0.0, 0};
  EXPECT_EQ(AnswerOf(WithAcks({}), "cli-1", 2).state, PushAnswer::State::kNone);
  EXPECT_EQ(AnswerOf(WithAcks({other_seq, other_client}), "cli-1", 2).state,
            PushAnswer::State::kNone);
  EXPECT_EQ(AnswerOf(WithAcks({accepted}), "cli-1", 2).state, PushAnswer::State::kAccepted);
  const PushAnswer a = AnswerOf(WithAcks({accepted, applied, other_client}), "cli-1", 2);
  EXPECT_EQ(a.state, PushAnswer::State::kApplied);
  EXPECT_EQ(a.ack.applied_sim_time, 1.5);
  const PushAnswer r = AnswerOf(WithAcks({applied, rejected}), "cli-1", 2);
  EXPECT_EQ(r.state, PushAnswer::State::kRejected);
  EXPECT_EQ(r.ack.verdict, "rate_limited");
}

constexpr const char* kMe = "dds/000000000000000000000001";

// A simulator's status holding `goal` for kMe, the tool `off` m beside it, at rest.
StatusView Holding(const std::array<double, 3>& goal, double off) {
  StatusView v;
  v.mode = "running";
  v.teleop_owner = kMe;
  v.teleop_target = goal;
  v.desired_position = goal;
  v.tool_position = {goal[0] + off, goal[1], goal[2]};
  v.tool_orientation = v.desired_orientation = {0.0, 1.0, 0.0, 0.0};
  v.teleop_at_rest = true;
  return v;
}

TEST(StatusReading, ATargetIsReachedWithinTheTolerancesOnUnitQuaternionsOnly) {
  const std::array<double, 3> goal{0.5, 0.1, 0.4};
  const std::array<double, 4> down{0.0, 1.0, 0.0, 0.0};
  std::string note;
  TargetWatch far(kMe, goal, down, 0.005, 0.035);
  EXPECT_EQ(far.Update(Holding(goal, 0.006), note), TargetWatch::State::kWaiting);
  EXPECT_NEAR(far.distance(), 0.006, 1e-12);
  EXPECT_EQ(far.Update(Holding(goal, 0.004), note), TargetWatch::State::kReached);
  EXPECT_FALSE(far.clipped());
  EXPECT_EQ(note, "");
  // A status whose quaternions are not rotations (NaN, or twice the length) reaches nothing
  // (min(1, |dot|) alone reads both as 0 rad from the target).
  for (const std::array<double, 4>& bad :
       {std::array<double, 4>{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 0.0},
        std::array<double, 4>{0.0, 2.0, 0.0, 0.0}}) {
    TargetWatch watch(kMe, goal, down, 0.005, 0.035);
    StatusView v = Holding(goal, 0.0);
    v.tool_orientation = bad;
    EXPECT_EQ(watch.Update(v, note), TargetWatch::State::kWaiting);
    v = Holding(goal, 0.0);
    v.desired_orientation = bad;
    EXPECT_EQ(watch.Update(v, note), TargetWatch::State::kWaiting);
  }
  EXPECT_TRUE(std::isnan(QuaternionAngle({1.0, 0.0, 0.0, 0.0}, {1.0, 2e-3, 0.0, 0.0})));
  EXPECT_NEAR(QuaternionAngle({1.0, 0.0, 0.0, 0.0}, {0.0, 1.0, 0.0, 0.0}), std::numbers::pi, 1e-12);
}

TEST(StatusReading, AClippedTargetIsSaidOnceAndItsGoalIsTheClippedPoint) {
  const std::array<double, 3> asked{1.5, 0.0, 0.4}, clipped{0.9, 0.0, 0.4};
  TargetWatch watch(kMe, asked, std::nullopt, 0.005, 0.035);
  StatusView v = Holding(clipped, 0.01);
  v.teleop_message = "moved to the nearest reachable point";
  std::string note;
  EXPECT_EQ(watch.Update(v, note), TargetWatch::State::kWaiting);
  EXPECT_EQ(note, "moved to the nearest reachable point");
  note.clear();
  EXPECT_EQ(watch.Update(Holding(clipped, 0.0), note), TargetWatch::State::kReached);
  EXPECT_EQ(note, "");
  EXPECT_TRUE(watch.clipped());
  EXPECT_EQ(watch.goal(), clipped);
}

// Refused after six statuses (0.3 s) naming another owner; statuses naming this client before its
// target is in place are no refusal; a reflex refuses at once.
TEST(StatusReading, OnlyAnotherOwnerOrAReflexRefusesATarget) {
  const std::array<double, 3> goal{0.5, 0.1, 0.4};
  std::string note;
  TargetWatch mine(kMe, goal, std::nullopt, 0.005, 0.035);
  StatusView pending;
  pending.teleop_owner = kMe;  // the admission took it; no tick has applied it yet
  for (int i = 0; i < 12; ++i) EXPECT_EQ(mine.Update(pending, note), TargetWatch::State::kWaiting);
  TargetWatch other(kMe, goal, std::nullopt, 0.005, 0.035);
  StatusView busy;
  busy.teleop_owner = "browser-1";
  for (int i = 0; i < 5; ++i) EXPECT_EQ(other.Update(busy, note), TargetWatch::State::kWaiting);
  EXPECT_EQ(other.Update(busy, note), TargetWatch::State::kBusy);
  TargetWatch owned(kMe, goal, std::nullopt, 0.005, 0.035);
  EXPECT_EQ(owned.Update(Holding(goal, 0.01), note), TargetWatch::State::kWaiting);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(owned.Update(busy, note), TargetWatch::State::kWaiting);
  StatusView reflex;
  reflex.mode = "reflex";
  EXPECT_EQ(owned.Update(reflex, note), TargetWatch::State::kReflex);
}

}  // namespace
}  // namespace hrisim::net
