// Scripted teleoperation through a session: a square in the air (0.2 m sides) with a 45 degree
// turn of the tool and a push on the elbow during it, on the ideal plant and on Bullet, the tool
// against the generated reference and at each corner; a twist stream that stops; and the
// scenario's teleop block with its errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>

#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/session.h"

namespace hrisim::hri {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The tool pose of a scenario's initial configuration.
Eigen::Isometry3d InitialTool(const Scenario& s) {
  const control::RobotModel model = control::RobotModel::FromUrdfFile(s.robot.urdf);
  control::ModelData data;
  control::ForwardKinematics(model, data, s.robot.initial_q);
  return data.tip_pose_world;
}

struct SquareRun {
  double max_position = 0.0, max_orientation = 0.0;    // outside the push: m, rad
  double max_corner = 0.0;                             // tool to corner before each next command, m
  double push_position = 0.0, push_orientation = 0.0;  // during the push
  double max_joint_error = 0.0;                        // |q_d - q| during the push, rad
};

// The square: from the start to four corners 0.2 m apart at a constant height, the tool turned
// by 45 degrees about the vertical at the second and third corners and back at the fourth; a 12 N
// half-sine push up on the elbow from 6 s to 7.5 s.
SquareRun RunSquare(PlantKind plant) {
  Scenario s = LoadScenarioFile(ResolveAssetPath("scenarios/ideal_tracking.yaml"));
  s.name = "teleop_square";
  s.plant = plant;
  s.duration = 13.0;
  s.trajectory = Trajectory{};
  s.task.position = {true, true, true};  // the full pose: the null space is the elbow's
  s.task.orientation = true;
  s.scene.obstacles.clear();
  const Eigen::Isometry3d tool = InitialTool(s);
  const Eigen::Vector3d p0 = tool.translation();
  const Eigen::Quaterniond q0(tool.linear());
  const Eigen::Quaterniond turned = Eigen::AngleAxisd(45 * kDeg, Eigen::Vector3d::UnitZ()) * q0;
  const Eigen::Vector3d corners[4] = {
      p0 + Eigen::Vector3d(0.1, -0.1, 0.0), p0 + Eigen::Vector3d(0.1, 0.1, 0.0),
      p0 + Eigen::Vector3d(-0.1, 0.1, 0.0), p0 + Eigen::Vector3d(-0.1, -0.1, 0.0)};
  const Eigen::Quaterniond orientations[4] = {q0, turned, turned, q0};
  const double times[4] = {0.5, 3.0, 5.5, 8.0};
  Teleop teleop;
  for (int i = 0; i < 4; ++i) {
    TeleopCommand c;
    c.t = times[i];
    c.position = corners[i];
    c.orientation = orientations[i];
    teleop.commands.push_back(c);
  }
  s.teleop = teleop;
  ScriptedPush push;
  push.start = 6.0;
  push.duration = 1.5;
  push.link = "link_4";
  push.force = Eigen::Vector3d(0.0, 0.0, 12.0);
  push.profile = PushProfile::kHalfSine;
  s.pushes = {push};
  Session session(s);
  SquareRun run;
  const double ends[4] = {3.0, 5.5, 8.0, 13.0};  // each corner held until the next command
  for (long k = 0; k < session.total_ticks(); ++k) {
    session.Tick();
    const TickRecord& r = session.last();
    const bool pushed = r.t >= push.start && r.t < push.start + push.duration;
    const double e = r.position_error.norm();
    if (pushed) {
      run.push_position = std::max(run.push_position, e);
      run.push_orientation = std::max(run.push_orientation, r.orientation_error);
      run.max_joint_error = std::max(run.max_joint_error, r.joint_error.norm());
    } else {
      run.max_position = std::max(run.max_position, e);
      run.max_orientation = std::max(run.max_orientation, r.orientation_error);
    }
    for (int i = 0; i < 4; ++i) {
      if (std::abs(r.t - (ends[i] - 0.01)) < 1e-9) {
        run.max_corner = std::max(run.max_corner, (r.position - corners[i]).norm());
      }
    }
  }
  std::cout << (plant == PlantKind::kIdeal ? "ideal" : "bullet") << ": outside the push "
            << 1e3 * run.max_position << " mm, " << run.max_orientation / kDeg << " deg; during it "
            << 1e3 * run.push_position << " mm, " << run.push_orientation / kDeg
            << " deg, |q_d - q| up to " << run.max_joint_error << " rad; corners within "
            << 1e3 * run.max_corner << " mm\n";
  return run;
}

TEST(Teleop, ASquareInTheAirWithATurnAndAPushOnTheIdealPlant) {
  const SquareRun run = RunSquare(PlantKind::kIdeal);
  EXPECT_LT(run.max_position, 1e-3);
  EXPECT_LT(run.max_orientation, 1.0 * kDeg);
  EXPECT_LT(run.max_corner, 1e-3);
  EXPECT_GT(run.max_joint_error, 0.01);  // the push moved the elbow through the null space
}

TEST(Teleop, ASquareInTheAirWithATurnAndAPushOnBullet) {
  const SquareRun run = RunSquare(PlantKind::kBullet);
  EXPECT_LT(run.max_position, 3e-3);
  EXPECT_LT(run.max_orientation, 2.0 * kDeg);
  EXPECT_LT(run.max_corner, 3e-3);
}

TEST(Teleop, AScriptedTwistStreamThatStopsBringsTheToolToRest) {
  Scenario s = LoadScenarioFile(ResolveAssetPath("scenarios/ideal_tracking.yaml"));
  s.duration = 2.0;
  s.trajectory = Trajectory{};
  s.task.position = {true, true, true};
  Teleop teleop;
  for (int k = 0; k < 50; ++k) {  // 50 Hz for 1 s: 0.1 m/s along y
    TeleopCommand c;
    c.t = 0.2 + 0.02 * k;
    c.twist = true;
    c.linear = Eigen::Vector3d(0.0, 0.1, 0.0);
    teleop.commands.push_back(c);
  }
  s.teleop = teleop;
  Session session(s);
  const double last_sample = teleop.commands.back().t;
  Eigen::Vector3d before = session.last().position;
  double fastest = 0.0, rest = -1.0;
  for (long k = 0; k < session.total_ticks(); ++k) {
    session.Tick();
    const TickRecord& r = session.last();
    const double speed = (r.position - before).norm() / s.control_period;
    before = r.position;
    fastest = std::max(fastest, speed);
    if (r.t > last_sample && rest < 0.0 && speed < 2e-3) rest = r.t - last_sample;
    if (rest > 0.0 && r.t > last_sample + rest + 0.1) {
      EXPECT_LT(speed, 2e-3) << "t " << r.t;
    }
  }
  std::cout << "tool at rest (below 2 mm/s) " << rest << " s after the last twist sample; "
            << "fastest " << fastest << " m/s\n";
  EXPECT_NEAR(fastest, 0.1, 0.01);
  ASSERT_GT(rest, 0.0);
  EXPECT_LT(rest, 0.25);
}

// Taking control of case 1 at 2 s, during its first scripted lift (link_6, 1 s to 6 s): the lift
// fades out within 0.5 s and the later scripted pushes never act; a person's push on the elbow
// from 2.2 s for 1 s acts in full.
TEST(Teleop, TakingControlEndsTheScenariosPushesAndKeepsPeoples) {
  Scenario s = LoadScenarioFile(ResolveAssetPath("scenarios/case1.yaml"));
  s.duration = 21.0;  // past every scripted push's start but the last one
  Session session(s);
  while (session.time() < 2.0 - 1e-9) session.Tick();
  ASSERT_EQ(session.active_wrenches().size(), 1u);  // the lift
  const double lift = session.active_wrenches()[0].force.z();
  ASSERT_GT(lift, 0.0);
  session.TakeControl();
  Push person;
  person.link = "link_4";
  person.force = Eigen::Vector3d(0.0, 10.0, 0.0);
  person.start = 2.2;
  person.duration = 1.0;
  person.client_id = "person";
  ASSERT_EQ(session.arbiter().Submit(person, session.time()).verdict, PushVerdict::kAccepted);
  const std::uint64_t applied_at_take_over = session.arbiter().counters().applied;
  double lift_after_fade = 0.0, person_force = 0.0, other_after = 0.0;
  while (!session.done()) {
    session.Tick();
    const double t = session.last().t;
    for (const ActiveWrench& w : session.active_wrenches()) {
      const bool elbow_push = w.link_index == 3 && w.force.y() > 0.0 && t >= 2.2 && t < 3.2;
      if (elbow_push) {
        person_force = std::max(person_force, w.force.y());
      } else if (t >= 2.5) {
        (w.link_index == 5 ? lift_after_fade : other_after) += w.force.norm();
      }
    }
  }
  std::printf("lift %.2f N at the take-over; after 0.5 s: %.3g N; the person's push %.2f N\n",
              lift, lift_after_fade, person_force);
  EXPECT_EQ(lift_after_fade, 0.0);
  EXPECT_EQ(other_after, 0.0);
  EXPECT_DOUBLE_EQ(person_force, 10.0);
  EXPECT_EQ(session.arbiter().counters().applied, applied_at_take_over + 1);  // the person's
  EXPECT_FALSE(session.reflex());
}

TEST(Teleop, TheScenarioBlockAndItsErrors) {
  const std::string head = R"(name: t
duration: 5
plant: ideal
robot: {initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]}
)";
  const Scenario s = ParseScenario(head + R"(teleop:
  limits: {linear_velocity: 0.1, angular_velocity: 0.5}
  workspace: {min: [0.2, -0.5, 0.05], max: [0.8, 0.5, 0.8]}
  commands:
    - {t: 0.5, position: [0.5, 0.1, 0.3], orientation: [0, 1, 0, 0]}
    - {t: 2.0, twist: {linear: [0, 0, 0.05], frame: tool, hold: 0.2}}
)");
  ASSERT_TRUE(s.teleop.has_value());
  EXPECT_EQ(s.teleop->limits.linear_velocity, 0.1);
  EXPECT_EQ(s.teleop->limits.angular_velocity, 0.5);
  EXPECT_EQ(s.teleop->limits.linear_acceleration, control::MotionLimits{}.linear_acceleration);
  EXPECT_EQ(s.teleop->box.min(), Eigen::Vector3d(0.2, -0.5, 0.05));
  ASSERT_EQ(s.teleop->commands.size(), 2u);
  EXPECT_FALSE(s.teleop->commands[0].twist);
  EXPECT_TRUE(s.teleop->commands[0].orientation.has_value());
  EXPECT_TRUE(s.teleop->commands[1].twist);
  EXPECT_TRUE(s.teleop->commands[1].tool_frame);
  EXPECT_EQ(s.teleop->commands[1].hold, 0.2);
  EXPECT_TRUE(ParseScenario(head + "teleop:\n").teleop.has_value());  // the defaults
  // Without a task key teleoperation drives the whole pose; a task key still decides.
  EXPECT_EQ(s.task.rows(), 6);
  EXPECT_EQ(ParseScenario(head + "task: {axes: [x, y, rx, ry, rz]}\nteleop:\n").task.rows(), 5);
  EXPECT_EQ(ParseScenario(head + "trajectory: {}\n").task.rows(), 5);  // the planned default

  const auto error = [&head](const std::string& teleop) {
    try {
      ParseScenario(head + teleop);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("teleop: {limits: {linear_velocity: -1}}"),
            "teleop.limits.linear_velocity: -1 m/s must be > 0 m/s");
  EXPECT_EQ(error("teleop: {workspace: {min: [0, 0, 0], max: [1, 1, 0]}}"),
            "teleop.workspace.max: must exceed min on every axis");
  EXPECT_EQ(error("teleop: {commands: [{t: 1, position: [0.5, 0, 0.3]}, {t: 0.5, position: [0.5, "
                  "0, 0.3]}]}"),
            "teleop.commands[1].t: commands must be in time order");
  EXPECT_EQ(error("teleop: {commands: [{t: 1}]}"),
            "teleop.commands[0]: give either 'position' (a target, m) or 'twist', not both or "
            "neither");
  EXPECT_EQ(error("teleop: {commands: [{t: 1, twist: {linear: [0, 0, 1], frame: hand}}]}"),
            "teleop.commands[0].twist.frame: 'hand' is not one of world, tool");
  EXPECT_EQ(error("teleop: {commands: [{t: 1, position: [0.5, 0, 0.3], orientation: [2, 0, 0, "
                  "0]}]}"),
            "teleop.commands[0].orientation: norm 2 is not within 1e-3 of 1 (expected a unit "
            "quaternion w, x, y, z)");
  EXPECT_EQ(error("teleop: {comands: []}").substr(0, 52),
            "teleop.comands: unknown key (did you mean 'commands'");
  EXPECT_EQ(error("trajectory: {position: {delta: [0, 0.1, 0], start: 1, acceleration: 0.15}}\n"
                  "teleop:\n"),
            "teleop: give either 'trajectory' or 'teleop', not both");
}

}  // namespace
}  // namespace hrisim::hri
