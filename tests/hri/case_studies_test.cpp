// The paper's three case studies on the Bullet plant: each passes its expect block, contacts happen
// without the pushes, the observer follows the ground truth, runs are deterministic, and joint
// friction leaves e_q short of zero.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/session.h"

namespace hrisim::hri {
namespace {

Scenario Load(const std::string& name) {
  return LoadScenarioFile(ResolveAssetPath("scenarios/" + name + ".yaml"));
}

struct CaseRun {
  std::vector<double> t, joint_error, observer_error;
  std::vector<bool> push_active;
  RunMetrics metrics;
  std::string hash;
  explicit CaseRun(const Scenario& s) : metrics(s) {}
};

CaseRun RunCase(const Scenario& scenario) {
  CaseRun run(scenario);
  Session session(scenario);
  while (!session.done()) {
    session.Tick();
    const TickRecord& r = session.last();
    run.metrics.Add(r);
    run.t.push_back(r.t);
    run.joint_error.push_back(r.joint_error.norm());
    run.observer_error.push_back((r.gamma + r.tau_ext).norm());
  }
  run.hash = run.metrics.trajectory_hash();
  return run;
}

double At(const CaseRun& run, const std::vector<double>& values, double time) {
  std::size_t i = 0;
  while (i + 1 < run.t.size() && run.t[i] < time - 1e-9) ++i;
  return values[i];
}

// e_q at the end of each quiet window after a push, relative to its value when the push ended.
std::vector<std::pair<double, double>> ReturnRatios(const Scenario& s, const CaseRun& run,
                                                    double min_window) {
  std::vector<ScriptedPush> pushes = s.pushes;
  std::sort(pushes.begin(), pushes.end(),
            [](const ScriptedPush& a, const ScriptedPush& b) { return a.start < b.start; });
  std::vector<std::pair<double, double>> ratios;  // (push end, ratio)
  for (std::size_t i = 0; i < pushes.size(); ++i) {
    const double end = pushes[i].start + pushes[i].duration;
    const double next = i + 1 < pushes.size() ? pushes[i + 1].start : s.duration;
    if (next - end < min_window) continue;
    ratios.emplace_back(end, At(run, run.joint_error, next) / At(run, run.joint_error, end));
  }
  return ratios;
}

void ExpectPasses(const Scenario& s, const CaseRun& run) {
  for (const Check& c : run.metrics.Checks()) {
    EXPECT_TRUE(c.passed) << s.name << ": " << c.name << " = " << c.value << " (limit " << c.limit
                          << ")";
  }
  std::printf(
      "%s: max planar error %.3g m, max orientation error %.3g deg, final |e_q| %.3g rad, "
      "tool contact ticks %ld\n",
      s.name.c_str(), run.metrics.max_position_error,
      run.metrics.max_orientation_error * 180 / std::numbers::pi, run.metrics.final_joint_error,
      run.metrics.tool_contact_ticks);
}

// The case as shipped (residual friction on) passes its expect block, and e_q comes back from its
// largest value (friction keeps a rest: the paper's remark); without friction it returns after
// each push to below 0.3 of its value.
void ExpectReturns(const std::string& name, double min_window, std::size_t min_windows) {
  const Scenario s = Load(name);
  const CaseRun run = RunCase(s);
  ExpectPasses(s, run);
  const double largest = *std::max_element(run.joint_error.begin(), run.joint_error.end());
  std::printf("%s: largest |e_q| %.3f rad, final %.3f rad\n", name.c_str(), largest,
              run.joint_error.back());
  EXPECT_LT(run.joint_error.back(), 0.5 * largest);
  EXPECT_GT(run.joint_error.back(), 1e-3);  // but not to zero
  Scenario smooth = s;
  smooth.robot.joint_friction = false;
  const CaseRun free_run = RunCase(smooth);
  const auto ratios = ReturnRatios(smooth, free_run, min_window);
  ASSERT_GE(ratios.size(), min_windows);
  for (const auto& [end, ratio] : ratios) {
    std::printf("%s without friction: push ending at %.1f s: e_q falls to %.2g of its value\n",
                name.c_str(), end, ratio);
    EXPECT_LT(ratio, 0.3) << "after the push ending at " << end << " s";
  }
}

TEST(CaseStudies, CaseOnePassesAndJointErrorReturnsAfterEachPush) {
  ExpectReturns("case1", 0.5, 2);
}

TEST(CaseStudies, CaseTwoPassesAndJointErrorStays) {
  const Scenario s = Load("case2");
  const CaseRun run = RunCase(s);
  ExpectPasses(s, run);
  const auto ratios = ReturnRatios(s, run, 1.0);
  ASSERT_GE(ratios.size(), 4u);
  for (const auto& [end, ratio] : ratios) {
    std::printf("case2: push ending at %.1f s: e_q at %.2f of its value\n", end, ratio);
    // With K_q = 0 nothing pulls the arm back: e_q keeps most of what the push gave it (it drifts
    // only while the null-space motion coasts to a stop); with K_q = 5 it falls below 0.3.
    EXPECT_GT(ratio, 0.2) << "after the push ending at " << end << " s";
  }
}

TEST(CaseStudies, CaseThreePassesAndJointErrorReturns) { ExpectReturns("case3", 0.5, 1); }

TEST(CaseStudies, WithoutThePushesTheToolHitsTheObstacles) {
  for (const char* name : {"case1", "case2", "case3"}) {
    Scenario s = Load(name);
    s.pushes.clear();
    s.expect = Expectations();
    const CaseRun run = RunCase(s);
    std::printf("%s without pushes: %ld tool contact ticks\n", name,
                run.metrics.tool_contact_ticks);
    EXPECT_GT(run.metrics.tool_contact_ticks, 100) << name;
  }
}

// Without friction: with it, gamma also takes the friction torque, which tau_ext does not hold.
TEST(CaseStudies, ObserverFollowsTheGroundTruthOutsidePushOnsets) {
  Scenario s = Load("case1");
  s.robot.joint_friction = false;
  const CaseRun run = RunCase(s);
  double sum = 0.0, worst = 0.0;
  long n = 0;
  for (std::size_t i = 0; i < run.t.size(); ++i) {
    // Skip every tick within 0.5 s (5 observer time constants) of a change of a push force: its
    // rise and fall (the whole push for a half sine) and the 0.5 s that follow.
    bool near_change = false;
    for (const ScriptedPush& p : s.pushes) {
      const double end = p.start + p.duration;
      const double edge = p.profile == PushProfile::kRamp ? std::min(0.3, p.duration / 3.0) : 0.0;
      const double t = run.t[i];
      if (p.profile == PushProfile::kHalfSine) {
        near_change = near_change || (t >= p.start && t < end + 0.5);
      } else {
        near_change = near_change || (t >= p.start && t < p.start + edge + 0.5) ||
                      (t >= end - edge && t < end + 0.5);
      }
    }
    if (near_change) continue;
    sum += run.observer_error[i] * run.observer_error[i];
    worst = std::max(worst, run.observer_error[i]);
    ++n;
  }
  const double rms = std::sqrt(sum / static_cast<double>(n));
  std::printf(
      "case1: |gamma + tau_ext| outside push onsets: RMS %.3g N m, max %.3g N m (%ld ticks)\n", rms,
      worst, n);
  // Pushes of 6 N at lever arms of about 0.5 m give torques of about 3 N m: the observer tracks
  // them to a few percent once its 0.1 s transient has passed.
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(worst, 0.3);
}

TEST(CaseStudies, RunningACaseTwiceGivesTheSameTrajectoryHash) {
  const Scenario s = Load("case1");
  const std::string first = RunCase(s).hash, second = RunCase(s).hash;
  EXPECT_EQ(first, second);
  std::printf("case1 trajectory_hash %s\n", first.c_str());
}

TEST(CaseStudies, JointFrictionKeepsErrorsBoundedButJointErrorShortOfZero) {
  // The residual link-side friction of the torque-controlled arm (5 % of the identified set, the
  // shipped case 1): the task errors stay within the paper's bounds and no reflex fires, but the
  // null space sticks short of q_d, far from the frictionless return.
  const Scenario s = Load("case1");
  ASSERT_TRUE(s.robot.joint_friction);
  Scenario smooth = s;
  smooth.robot.joint_friction = false;
  const CaseRun rough = RunCase(s), free_run = RunCase(smooth);
  std::printf(
      "case1 with %.0f %% friction: max planar error %.3g m, max orientation %.3g deg, final "
      "|e_q| %.3g rad (without friction %.3g m, %.3g deg, %.3g rad)\n",
      100.0 * s.robot.friction_scale, rough.metrics.max_position_error,
      rough.metrics.max_orientation_error * 180 / std::numbers::pi, rough.metrics.final_joint_error,
      free_run.metrics.max_position_error,
      free_run.metrics.max_orientation_error * 180 / std::numbers::pi,
      free_run.metrics.final_joint_error);
  EXPECT_LT(rough.metrics.max_position_error, 0.02);
  EXPECT_LT(rough.metrics.max_orientation_error * 180 / std::numbers::pi, 3.0);
  EXPECT_TRUE(rough.metrics.reflexes.empty());
  EXPECT_GT(rough.metrics.final_joint_error, 10.0 * free_run.metrics.final_joint_error);
}

}  // namespace
}  // namespace hrisim::hri
