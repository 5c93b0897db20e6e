// Touch tests: the arm of case 1, held at its start pose or during its motion, takes a touch on
// links 3 to 7 or on the tool tip (forces of 5, 20 and 50 N along x, y, z; torques of 0.5, 1 and
// 3 N m about x, y, z; step and half-sine profiles, 1 and 3 s long), on both plants. Every touch
// must leave the joints inside their limits, stay finite, keep the tool off the table, trip no
// reflex, and leave the tool within the paper's case 1 bounds (20 mm, 3 deg) 2 s after the touch
// ends. Pairs of 40 N pushes in sequence on Bullet (every pair of the six world directions; on
// links 4 and 6 during the motion, on link 4 held) must pass the same checks. The held arm stands
// among case 1's obstacles; the moving arm runs case 1's motion and scripted pushes over the bare
// table (a touch that holds the tool down while the path crosses an obstacle steers it into that
// obstacle, whatever the controller does). The single touches are the shipped sweep files
// assets/sweeps/touch_study.yaml and touch_study_moving.yaml, run by the sweep runner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "hrisim/hri/reports/sweep_results.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/scenarios/sweep.h"
#include "hrisim/hri/simulation/session.h"

namespace hrisim::hri {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kPositionBound = 0.020;   // m, the paper's case 1 result
constexpr double kOrientationBound = 3.0;  // deg
constexpr double kSettleTime = 2.0;        // s after the touch ends
constexpr double kLimitTolerance = 0.01;   // rad a hard stop may give (Bullet's constraint ERP)
constexpr double kHeldStart = 0.5;         // s: touch start on the held arm
constexpr double kMotionStart = 6.0;       // s: touch start during case 1's motion

struct Touch {
  std::string target;  // link_3 .. link_7, or tool
  bool torque = false;
  double magnitude = 0.0;
  int axis = 0;  // 0 x, 1 y, 2 z (world)
  PushProfile profile = PushProfile::kStep;
  double duration = 1.0;
};

struct Outcome {
  bool finite = true;
  double limit_excess = 0.0;        // rad past the nearest limit, worst joint and tick (0 inside)
  long tool_contact_ticks = 0;      // tool on the table
  long obstacle_contact_ticks = 0;  // tool on an obstacle (reported, not a failure)
  std::string reflex;
  double max_position_error = 0.0, max_orientation_error = 0.0;  // m, deg
  double settled_position_error = 0.0, settled_orientation_error = 0.0;
  bool passed() const {
    return finite && limit_excess <= kLimitTolerance && tool_contact_ticks == 0 && reflex.empty() &&
           settled_position_error <= kPositionBound &&
           settled_orientation_error <= kOrientationBound;
  }
};

// Case 1 on `plant`; held: no motion and none of its scripted pushes, the touch at 0.5 s.
Scenario TouchScenario(const Scenario& case1, PlantKind plant, bool held, const Touch& touch) {
  Scenario s = case1;
  s.plant = plant;
  s.expect = Expectations();
  const double start = held ? kHeldStart : kMotionStart;
  if (held) {
    s.trajectory = Trajectory();
    s.pushes.clear();
  } else {
    s.scene.obstacles.clear();
  }
  s.duration = start + touch.duration + kSettleTime;
  ScriptedPush push;
  push.start = start;
  push.duration = touch.duration;
  push.profile = touch.profile;
  const control::RobotModel model = control::RobotModel::FromUrdfFile(case1.robot.urdf);
  if (touch.target == "tool") {
    push.link = model.joints()[control::kDof - 1].link_name;
    push.point = model.last_link_to_tip().translation();
  } else {
    push.link = touch.target;
    push.point = model.joints()[model.LinkIndex(touch.target)].link_inertia.com;
  }
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v[touch.axis] = touch.magnitude;
  (touch.torque ? push.torque : push.force) = v;
  s.pushes.push_back(push);
  return s;
}

Outcome RunTouch(const Scenario& scenario, double touch_end) {
  Outcome o;
  Session session(scenario);
  const control::Vector7 lower = session.model().lower_limits();
  const control::Vector7 upper = session.model().upper_limits();
  while (!session.done()) {
    session.Tick();
    const TickRecord& r = session.last();
    if (!r.q.allFinite() || !r.dq.allFinite() || !r.tau.allFinite()) o.finite = false;
    for (int i = 0; i < control::kDof; ++i) {
      o.limit_excess = std::max({o.limit_excess, r.q[i] - upper[i], lower[i] - r.q[i]});
    }
    if (r.tool_contact) {
      const bool table = std::find(r.contact_pairs.begin(), r.contact_pairs.end(),
                                   std::string("tool/table")) != r.contact_pairs.end();
      (table ? o.tool_contact_ticks : o.obstacle_contact_ticks) += 1;
    }
    const double e_p = std::hypot(r.position_error.x(), r.position_error.y());
    const double e_o = r.orientation_error * kRadToDeg;
    o.max_position_error = std::max(o.max_position_error, e_p);
    o.max_orientation_error = std::max(o.max_orientation_error, e_o);
    if (r.t >= touch_end + kSettleTime - 0.1) {  // the last 0.1 s
      o.settled_position_error = std::max(o.settled_position_error, e_p);
      o.settled_orientation_error = std::max(o.settled_orientation_error, e_o);
    }
  }
  if (session.reflex()) o.reflex = session.reflex()->name;
  return o;
}

// Two 40 N pushes in sequence on one link (the first 2.5 s long, the second 2 s long and 1 s
// after it), every pair of the six world directions: the second push meets an arm the first has
// moved and an observer and null space still settling from it.
void SequenceSweep(PlantKind plant, bool held, const std::vector<std::string>& links) {
  const Scenario case1 = LoadScenarioFile(ResolveAssetPath("scenarios/case1.yaml"));
  constexpr double kMagnitude = 40.0, kFirst = 2.5, kGap = 1.0, kSecond = 2.0;
  int runs = 0, failed = 0;
  double worst = 0.0;
  for (const std::string& link : links) {
    for (int first = 0; first < 6; ++first) {
      for (int second = 0; second < 6; ++second) {
        Scenario s =
            TouchScenario(case1, plant, held,
                          Touch{link, false, kMagnitude, first / 2, PushProfile::kStep, kFirst});
        s.pushes.back().force *= first % 2 == 0 ? 1.0 : -1.0;
        ScriptedPush next = s.pushes.back();
        next.start += kFirst + kGap;
        next.duration = kSecond;
        next.force = Eigen::Vector3d::Zero();
        next.force[second / 2] = second % 2 == 0 ? kMagnitude : -kMagnitude;
        s.pushes.push_back(next);
        s.duration = next.start + next.duration + kSettleTime;
        const Outcome o = RunTouch(s, next.start + next.duration);
        ++runs;
        worst = std::max(worst, o.max_position_error);
        if (!o.passed()) {
          ++failed;
          ADD_FAILURE() << link << " "
                        << "+-"[first % 2] << "xyz"[first / 2] << " then "
                        << "+-"[second % 2] << "xyz"[second / 2] << ": reflex '" << o.reflex
                        << "', past a limit by " << o.limit_excess << " rad, tool on the table "
                        << o.tool_contact_ticks << " ticks, after 2 s "
                        << o.settled_position_error * 1e3 << " mm / " << o.settled_orientation_error
                        << " deg";
        }
      }
    }
  }
  std::printf("%s, %s: %d pairs of pushes, %d failed; worst %.2f mm\n",
              plant == PlantKind::kBullet ? "bullet" : "ideal",
              held ? "held at the start pose" : "during case 1's motion", runs, failed,
              worst * 1e3);
}

// Case 1 with its obstacles, 40 N along +x on the elbow for 2.5 s from 6 s, then 40 N for 2 s from
// 9.5 s. z is free in case 1's task, so the first push lowers the tool by some 20 cm (to the
// tool floor); the scripted lifts cannot raise it over the middle box in time and the path runs it
// into the box's side. The observer reads the contact as an external torque and the task law
// compensates it. With the rotors folded into their links (the heavier arm) the
// contact force grows until joint 3 (100 N m) stays at its limit and the reflex trips; with the
// geared drives the arm rides it out to the scenario's end. Without the box nothing trips.
TEST(TouchTest, ElbowPushesInSequenceLowerTheToolIntoTheBox) {
  const Scenario case1 = LoadScenarioFile(ResolveAssetPath("scenarios/case1.yaml"));
  for (const control::DriveModel form :
       {control::DriveModel::kGeared, control::DriveModel::kFolded}) {
    Scenario s = case1;
    s.robot.drive_model = form;
    s.expect = Expectations();
    for (const auto& [start, duration] : {std::pair{6.0, 2.5}, std::pair{9.5, 2.0}}) {
      ScriptedPush push;
      push.start = start;
      push.duration = duration;
      push.link = "link_4";
      push.force = Eigen::Vector3d(40.0, 0.0, 0.0);
      s.pushes.push_back(push);
    }
    Session session(s);
    double first_box_contact = -1.0;
    while (!session.done() && !session.reflex()) {
      session.Tick();
      const TickRecord& r = session.last();
      const bool box = std::find(r.contact_pairs.begin(), r.contact_pairs.end(),
                                 std::string("tool/middle")) != r.contact_pairs.end();
      if (box && first_box_contact < 0.0) first_box_contact = r.t;
    }
    const char* name = control::DriveModelName(form);
    std::printf("%s drives, with the box: tool on the box from %.3f s; %s\n", name,
                first_box_contact,
                session.reflex() ? control::DescribeReflex(*session.reflex()).c_str()
                                 : "no reflex to the end");
    ASSERT_GE(first_box_contact, 0.0) << name;
    if (form == control::DriveModel::kGeared) {
      EXPECT_FALSE(session.reflex()) << control::DescribeReflex(*session.reflex());
      EXPECT_TRUE(session.done());
      continue;
    }
    ASSERT_TRUE(session.reflex());
    const control::Reflex& reflex = *session.reflex();
    EXPECT_EQ(reflex.name, "torque_saturation");
    EXPECT_EQ(reflex.joint, 2);
    EXPECT_GT(reflex.t - first_box_contact, 0.5);  // the force builds up against the box

    Scenario no_box = s;
    std::erase_if(no_box.scene.obstacles,
                  [](const physics::ObstacleDesc& o) { return o.name == "middle"; });
    ASSERT_EQ(no_box.scene.obstacles.size(), case1.scene.obstacles.size() - 1);
    const Outcome o = RunTouch(no_box, 11.5);
    std::printf("%s drives, without the box: reflex '%s', max %.2f mm / %.2f deg\n", name,
                o.reflex.c_str(), o.max_position_error * 1e3, o.max_orientation_error);
    EXPECT_TRUE(o.passed()) << "reflex '" << o.reflex << "', tool on the table "
                            << o.tool_contact_ticks << " ticks";
  }
}

// The README's example, `hrisim push --link tool --force 5 0 0 --point 0 0 0.05 --torque 0 0 1
// --duration 2.5` (the tool frame is link_7's), on both plants, held and during the motion.
TEST(TouchTest, ReadmePushExample) {
  const Scenario case1 = LoadScenarioFile(ResolveAssetPath("scenarios/case1.yaml"));
  for (const PlantKind plant : {PlantKind::kBullet, PlantKind::kIdeal}) {
    for (const bool held : {true, false}) {
      Touch touch{"tool", false, 5.0, 0, PushProfile::kStep, 2.5};
      Scenario s = TouchScenario(case1, plant, held, touch);
      ScriptedPush& push = s.pushes.back();
      push.link = "link_7";
      push.point = Eigen::Vector3d(0.0, 0.0, 0.05);
      push.torque = Eigen::Vector3d(0.0, 0.0, 1.0);
      const Outcome o = RunTouch(s, push.start + push.duration);
      std::printf("README push, %s, %s: max %.2f mm / %.2f deg, after 2 s %.3f mm / %.3f deg\n",
                  plant == PlantKind::kBullet ? "bullet" : "ideal", held ? "held" : "moving",
                  o.max_position_error * 1e3, o.max_orientation_error,
                  o.settled_position_error * 1e3, o.settled_orientation_error);
      EXPECT_TRUE(o.passed()) << "reflex '" << o.reflex << "', past a limit by " << o.limit_excess
                              << ", tool on the table " << o.tool_contact_ticks;
    }
  }
}

// The touches are the shipped studies assets/sweeps/touch_study.yaml (the arm held at its start
// pose among case 1's obstacles) and touch_study_moving.yaml (during case 1's motion over the bare
// table), both plants each, run by the sweep runner: each run must end normally, pass the study's
// checks (no reflex; the tool within 20 mm and 3 deg of its reference at the end, 2 s after the
// touch), stay finite, stay within 0.01 rad of the joint limits and keep the tool off the table.
void StudyThroughTheSweepRunner(const std::string& file, const char* what) {
  const Sweep sweep = LoadSweepFile(ResolveAssetPath("sweeps/" + file));
  const auto column = [&](const std::string& name) {
    const auto at = std::find(sweep.collect.begin(), sweep.collect.end(), name);
    EXPECT_NE(at, sweep.collect.end()) << name << " is not collected";
    return static_cast<std::size_t>(at - sweep.collect.begin());
  };
  const std::size_t table = column("tool_table_contact_ticks");
  const std::size_t limits = column("max_joint_limit_excess_rad");
  const std::size_t finite = column("non_finite_ticks");
  const std::size_t worst_position = column("max_position_error_m");
  const std::size_t worst_orientation = column("max_orientation_error_deg");
  ASSERT_EQ(sweep.run_count(), 864);  // 6 places, 18 loads, 2 lengths, 2 profiles, 2 plants
  int failed = 0;
  double worst = 0.0, worst_angle = 0.0, worst_excess = 0.0;
  for (long i = 0; i < sweep.run_count(); ++i) {
    const SweepRunResult r = RunSweepRun(sweep, i);
    std::string values;
    for (const std::string& v : SweepRunValues(sweep, i)) values += " " + v;
    const bool ok = r.status == "ok" && r.passed && r.reflexes.empty() && r.figures[table] == 0.0 &&
                    r.figures[limits] <= kLimitTolerance && r.figures[finite] == 0.0;
    if (!ok) {
      ++failed;
      std::string checks;
      for (const std::string& c : r.failed_checks) checks += " " + c;
      ADD_FAILURE() << what << " run " << i << " (" << values << "): " << r.status << " "
                    << r.message << ", failed checks:" << checks << ", tool on the table "
                    << r.figures[table] << " ticks, past a limit by " << r.figures[limits]
                    << " rad, non-finite ticks " << r.figures[finite];
    }
    worst = std::max(worst, r.figures[worst_position]);
    worst_angle = std::max(worst_angle, r.figures[worst_orientation]);
    worst_excess = std::max(worst_excess, r.figures[limits]);
  }
  std::printf("%s (%s): %ld runs, %d failed; worst %.2f mm, %.2f deg; past a limit by %.4f rad\n",
              what, file.c_str(), sweep.run_count(), failed, worst * 1e3, worst_angle,
              worst_excess);
}

TEST(TouchTest, HeldStudyThroughTheSweepRunner) {
  StudyThroughTheSweepRunner("touch_study.yaml", "touches on the held arm, both plants");
}
TEST(TouchTest, MovingStudyThroughTheSweepRunner) {
  StudyThroughTheSweepRunner("touch_study_moving.yaml",
                             "touches during case 1's motion, both plants");
}
TEST(TouchTest, BulletPushesInSequenceHeld) { SequenceSweep(PlantKind::kBullet, true, {"link_4"}); }
TEST(TouchTest, BulletPushesInSequenceDuringMotion) {
  SequenceSweep(PlantKind::kBullet, false, {"link_4", "link_6"});
}

}  // namespace
}  // namespace hrisim::hri
