// The online reference generator: limits on speed, acceleration and jerk hold at every step (so
// the acceleration is continuous), the velocity is the position's derivative and the angular
// velocity the orientation's (finite differences of the integrated pose), targets are reached
// without overshoot, a twist that stops comes to rest, and targets outside the workspace are
// moved into it with a message.
#include "hrisim/control/online_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <numbers>
#include <random>

#include "hrisim/control/joint_trajectory.h"

namespace hrisim::control {
namespace {

constexpr double kDt = 0.002;  // s, the control period

PoseReference Start() {
  PoseReference start;
  start.position = Eigen::Vector3d(0.5, -0.1, 0.3);
  start.rotation = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return start;
}

// The rotation vector taking a to b, world frame.
Eigen::Vector3d Turn(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::AngleAxisd aa(b * a.transpose());
  return aa.angle() * aa.axis();
}

// Runs `steps` steps (calling `before(k, t)` first at each) and checks the limits and the
// derivatives at every step; returns the largest speed seen.
struct RunFigures {
  double max_speed = 0.0, max_angular_speed = 0.0;
  double max_velocity_mismatch = 0.0, max_angular_mismatch = 0.0;
};
RunFigures Drive(OnlineReference& g, int steps, double& t,
                 const std::function<void(int, double)>& before = nullptr) {
  const MotionLimits& l = g.limits();
  RunFigures run;
  PoseReference last = g.reference();
  for (int k = 0; k < steps; ++k) {
    t += kDt;
    if (before) before(k, t);
    const PoseReference r = g.Step(t, kDt);
    // Limits, with room for rounding only.
    EXPECT_LE(r.velocity.norm(), l.linear_velocity * (1 + 1e-9)) << "t " << t;
    EXPECT_LE(r.acceleration.norm(), l.linear_acceleration * (1 + 1e-9)) << "t " << t;
    EXPECT_LE((r.acceleration - last.acceleration).norm() / kDt, l.linear_jerk * (1 + 1e-6))
        << "t " << t;
    EXPECT_LE(r.angular_velocity.norm(), l.angular_velocity * (1 + 1e-9)) << "t " << t;
    EXPECT_LE(r.angular_acceleration.norm(), l.angular_acceleration * (1 + 1e-9)) << "t " << t;
    EXPECT_LE((r.angular_acceleration - last.angular_acceleration).norm() / kDt,
              l.angular_jerk * (1 + 1e-6))
        << "t " << t;
    // The velocity is the derivative of the position: the mean of the two ends' velocities
    // matches the finite difference to O(jerk dt^2).
    const Eigen::Vector3d fd = (r.position - last.position) / kDt;
    run.max_velocity_mismatch =
        std::max(run.max_velocity_mismatch, (fd - 0.5 * (r.velocity + last.velocity)).norm());
    const Eigen::Vector3d wfd = Turn(last.rotation, r.rotation) / kDt;
    run.max_angular_mismatch =
        std::max(run.max_angular_mismatch,
                 (wfd - 0.5 * (r.angular_velocity + last.angular_velocity)).norm());
    EXPECT_NEAR((r.rotation.transpose() * r.rotation - Eigen::Matrix3d::Identity()).norm(), 0.0,
                1e-12);
    run.max_speed = std::max(run.max_speed, r.velocity.norm());
    run.max_angular_speed = std::max(run.max_angular_speed, r.angular_velocity.norm());
    last = r;
  }
  return run;
}

TEST(OnlineReference, ReachesAFarTargetWithinTheLimitsWithoutOvershoot) {
  OnlineReference g(Start());
  const Eigen::Vector3d from = Start().position;
  const Eigen::Vector3d target = from + Eigen::Vector3d(0.0, 0.3, 0.0);
  const Eigen::Quaterniond turned(
      Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitZ()) * Start().rotation);
  const auto result = g.SetTarget(target, turned);
  ASSERT_TRUE(result.has_value());
  EXPECT_FALSE(result->clipped) << result->message;
  double t = 0.0, overshoot = 0.0;
  const RunFigures run = Drive(g, 2000, t, [&](int, double) {
    overshoot = std::max(overshoot, (g.reference().position - from).y() - 0.3);
  });
  // It cruises at the speed limit, and gets there: 0.3 m at 0.25 m/s, then the approach.
  EXPECT_GT(run.max_speed, 0.99 * g.limits().linear_velocity);
  EXPECT_LT((g.reference().position - target).norm(), 1e-4);
  EXPECT_LT(Turn(g.reference().rotation, turned.toRotationMatrix()).norm(), 1e-4);
  EXPECT_LT(overshoot, 1e-6);
  // For a constant jerk j over a step, the finite difference is the ends' mean velocity minus
  // j dt^2 / 12: the bound with the jerk limit.
  EXPECT_LE(run.max_velocity_mismatch, 1.001 * g.limits().linear_jerk * kDt * kDt / 12);
  EXPECT_LT(run.max_angular_mismatch, 1e-4);
  // 4 s after the target: at rest on it.
  Drive(g, 500, t);
  EXPECT_TRUE(g.at_rest());
}

TEST(OnlineReference, ANewTargetMidMotionKeepsTheAccelerationContinuous) {
  OnlineReference g(Start());
  const Eigen::Quaterniond q(Start().rotation);
  ASSERT_TRUE(g.SetTarget(Start().position + Eigen::Vector3d(0.2, 0.0, 0.0), q));
  double t = 0.0;
  // Every 0.3 s the target jumps to another corner of a square; the limits hold throughout
  // (Drive checks the jerk, so the acceleration never jumps).
  const Eigen::Vector3d corners[4] = {{0.2, 0.0, 0.0}, {0.2, 0.2, 0.0}, {0.0, 0.2, 0.0}, {0, 0, 0}};
  Drive(g, 1200, t, [&](int k, double) {
    if (k % 150 == 0) {
      ASSERT_TRUE(g.SetTarget(Start().position + corners[(k / 150) % 4], q));
    }
  });
}

TEST(OnlineReference, ATwistStreamThatStopsComesToRest) {
  OnlineReference g(Start());
  double t = 0.0;
  // 50 Hz samples of 0.1 m/s along x and 0.3 rad/s about z, each holding 100 ms, for 1 s.
  double last_sample = 0.0;
  const RunFigures run = Drive(g, 500, t, [&](int k, double now) {
    if (k % 10 == 0) {
      ASSERT_TRUE(
          g.SetTwist(Eigen::Vector3d(0.1, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, 0.3), now + 0.1));
      last_sample = now;
    }
  });
  EXPECT_NEAR(run.max_speed, 0.1, 1e-6);
  EXPECT_NEAR(run.max_angular_speed, 0.3, 1e-6);
  EXPECT_NEAR(g.reference().velocity.x(), 0.1, 1e-6);  // steady while the stream lasts
  // The stream stops: the last sample holds 100 ms, then the reference brakes.
  double rest_time = -1.0;
  Drive(g, 500, t, [&](int, double now) {
    const PoseReference& r = g.reference();
    if (rest_time < 0.0 && r.velocity.norm() < 1e-3 && r.angular_velocity.norm() < 1e-2) {
      rest_time = now - last_sample;
    }
  });
  ASSERT_GT(rest_time, 0.0);
  EXPECT_LT(rest_time, 0.25) << "at rest " << rest_time << " s after the last sample";
  EXPECT_TRUE(g.at_rest());
  RecordProperty("rest_after_last_sample_s", std::to_string(rest_time));
  std::cout << "at rest " << rest_time << " s after the last twist sample\n";
}

// The wrist centre (joint 6's origin, where the last three axes meet) is fixed in the tool frame:
// ComputeArmReach's offset, taken at q = 0, holds at any configuration (checked against the
// forward kinematics at 50 random ones).
TEST(OnlineReference, TheWristCentreIsFixedInTheToolFrame) {
  const RobotModel model =
      RobotModel::FromUrdfFile(std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf");
  const ArmReach arm = ComputeArmReach(model);
  EXPECT_GT(arm.wrist_radius, 0.7);
  EXPECT_LT(arm.wrist_radius, arm.radius);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> angle(-2.0, 2.0);
  ModelData data;
  double worst = 0.0;
  for (int k = 0; k < 50; ++k) {
    Vector7 q;
    for (int i = 0; i < 7; ++i) q[i] = angle(random);
    ForwardKinematics(model, data, q);
    const Eigen::Vector3d predicted =
        data.tip_pose_world.translation() + data.tip_pose_world.linear() * arm.wrist_in_tool;
    worst = std::max(worst, (predicted - data.link_pose_world[5].translation()).norm());
    // ... and its distance from the shoulder never exceeds the stretched arm's.
    EXPECT_LE((data.link_pose_world[5].translation() - arm.shoulder).norm(),
              arm.wrist_radius + 1e-9);
  }
  EXPECT_LT(worst, 1e-12);
}

// A target whose wrist would lie beyond the wrist sphere (the tool pointing down, the arm near
// full stretch) is moved so that the wrist lies on the sphere, and the message says why.
TEST(OnlineReference, ATargetThatStretchesTheArmIsMovedBack) {
  Workspace w;
  w.reach_centre = Eigen::Vector3d(0.0, 0.0, 0.31);
  w.reach_radius = 1.0;
  w.wrist_in_tool = Eigen::Vector3d(0.0, 0.0, -0.2);  // 0.2 m behind the tip along the tool axis
  w.wrist_radius = 0.7;
  const Eigen::Matrix3d down = Start().rotation;  // tool z along world -z
  const Eigen::Vector3d target(0.75, 0.0, 0.2);   // wrist at (0.75, 0, 0.4): 0.755 m
  std::string why;
  const Eigen::Vector3d moved = ClipToWorkspace(w, target, down, why);
  const Eigen::Vector3d wrist = moved + down * w.wrist_in_tool;
  EXPECT_NEAR((wrist - w.reach_centre).norm(), 0.7, 1e-9);
  EXPECT_LT((target - w.reach_centre).norm(), w.reach_radius);  // the tip alone was in reach
  EXPECT_NE(why.find("the wrist would be 0.755 m from the shoulder; it stays within 0.7 m"),
            std::string::npos)
      << why;
  // With the tool pointing away from the shoulder the wrist is nearer: the same target stays.
  const Eigen::Matrix3d outward =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_LT(((target + outward * w.wrist_in_tool) - w.reach_centre).norm(), 0.7);
  EXPECT_LT((ClipToWorkspace(w, target, outward, why) - target).norm(), 1e-12);
  EXPECT_TRUE(why.empty()) << why;
}

TEST(OnlineReference, TargetsOutsideTheWorkspaceAreMovedIntoItAndSaySo) {
  Workspace w;
  w.box = Eigen::AlignedBox3d(Eigen::Vector3d(0.2, -0.5, 0.05), Eigen::Vector3d(0.8, 0.5, 0.8));
  w.reach_centre = Eigen::Vector3d(0.0, 0.0, 0.31);
  w.reach_radius = 0.9;
  OnlineReference g(Start(), MotionLimits{}, w);
  const Eigen::Quaterniond q(Start().rotation);
  auto r = g.SetTarget(Eigen::Vector3d(0.5, 0.0, -0.2), q);  // under the table
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->clipped);
  EXPECT_NEAR(r->position.z(), 0.05, 1e-12);
  EXPECT_NE(r->message.find("outside the workspace box"), std::string::npos) << r->message;
  r = g.SetTarget(Eigen::Vector3d(2.0, 0.0, 0.31), q);  // beyond reach
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->clipped);
  EXPECT_NEAR((r->position - w.reach_centre).norm(), 0.8, 1e-9);  // the box's x = 0.8 is nearer
  EXPECT_NE(r->message.find("from the shoulder; the arm reaches 0.9 m"), std::string::npos)
      << r->message;
  double t = 0.0;
  Drive(g, 3000, t);
  EXPECT_LT((g.reference().position - r->position).norm(), 1e-4);
  // Refused: non-finite values and a quaternion that is not of unit length.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(g.SetTarget(Eigen::Vector3d(nan, 0, 0), q).has_value());
  EXPECT_FALSE(g.SetTarget(Eigen::Vector3d(0.5, 0, 0.3), Eigen::Quaterniond(2, 0, 0, 0)));
  EXPECT_FALSE(g.SetTwist(Eigen::Vector3d(0, nan, 0), Eigen::Vector3d::Zero(), 1.0));
}

TEST(OnlineReference, ATwistOutOfTheWorkspaceStopsAtItsEdge) {
  Workspace w;
  w.box = Eigen::AlignedBox3d(Eigen::Vector3d(0.2, -0.5, 0.05), Eigen::Vector3d(0.8, 0.5, 0.8));
  OnlineReference g(Start(), MotionLimits{}, w);
  double t = 0.0, lowest = 1.0;
  Drive(g, 2000, t, [&](int, double now) {
    g.SetTwist(Eigen::Vector3d(0.0, 0.0, -0.25), Eigen::Vector3d::Zero(), now + 0.1);
    lowest = std::min(lowest, g.reference().position.z());
  });
  EXPECT_GT(lowest, 0.05 - 1e-3);  // the box's floor, within a millimetre
  EXPECT_LT(g.reference().position.z(), 0.06);
}

TEST(OnlineReference, RefusesBadLimits) {
  MotionLimits bad;
  bad.linear_jerk = 0.0;
  EXPECT_THROW(OnlineReference(Start(), bad), std::invalid_argument);
  Workspace empty;
  empty.box = Eigen::AlignedBox3d(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 0, 0));
  EXPECT_THROW(OnlineReference(Start(), MotionLimits{}, empty), std::invalid_argument);
}

}  // namespace
}  // namespace hrisim::control
