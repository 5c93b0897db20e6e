// The sweep file (hri/scenarios/sweep.h): ranges by step and by count, groups that vary together,
// the grid's order, seeded draws that repeat with their seed and follow their distribution, key
// paths that make missing mappings, and run scenarios that pass the scenario loader.
#include "hrisim/hri/scenarios/sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/simulation/session.h"

namespace hrisim::hri {
namespace {

const std::string kHead = R"(base: case1
set: {duration: 0.5, trajectory: {}, pushes: [{start: 0.1, duration: 0.2, link: link_4, force: [0, 0, 5]}]}
)";

TEST(Sweep, RangesByStepAndByCount) {
  const Sweep s = ParseSweep(kHead + R"(parameters:
  - {path: controller.Kq, range: {start: 0, stop: 1, step: 0.1}}
  - {path: controller.Dq, range: {start: 1, stop: 2, count: 3}}
  - {path: "pushes[0].start", range: {start: 0.4, stop: 0.1, step: -0.15}}
)",
                             "");
  ASSERT_EQ(s.parameters[0].values.size(), 11u);
  EXPECT_EQ(s.parameters[0].values[3], "0.3");  // not 0.30000000000000004
  EXPECT_EQ(s.parameters[0].values[10], "1");
  EXPECT_EQ(s.parameters[1].values, (std::vector<std::string>{"1", "1.5", "2"}));
  EXPECT_EQ(s.parameters[2].values, (std::vector<std::string>{"0.4", "0.25", "0.1"}));
  EXPECT_EQ(s.run_count(), 11 * 3 * 3);
  // The first parameter varies slowest.
  EXPECT_EQ(SweepRunValues(s, 0), (std::vector<std::string>{"0", "1", "0.4"}));
  EXPECT_EQ(SweepRunValues(s, 1), (std::vector<std::string>{"0", "1", "0.25"}));
  EXPECT_EQ(SweepRunValues(s, 3), (std::vector<std::string>{"0", "1.5", "0.4"}));
  EXPECT_EQ(SweepRunValues(s, 98), (std::vector<std::string>{"1", "2", "0.1"}));
  EXPECT_THROW(SweepRunValues(s, 99), ScenarioError);
}

TEST(Sweep, AGroupVariesTogether) {
  const Sweep s = ParseSweep(kHead + R"(parameters:
  - {path: "pushes[0].link", values: [link_4, link_6], group: where}
  - {path: controller.Kq, values: [0, 5]}
  - {path: "pushes[0].point", values: [[0, 0, 0.1], [0, 0, 0.05]], group: where}
)",
                             "");
  EXPECT_EQ(s.run_count(), 4);
  EXPECT_EQ(SweepRunValues(s, 1), (std::vector<std::string>{"link_4", "5", "[0, 0, 0.1]"}));
  EXPECT_EQ(SweepRunValues(s, 2), (std::vector<std::string>{"link_6", "0", "[0, 0, 0.05]"}));
  try {
    ParseSweep(kHead + R"(parameters:
  - {path: "pushes[0].link", values: [link_4, link_6], group: where}
  - {path: "pushes[0].point", values: [[0, 0, 0.1]], group: where}
)",
               "");
    FAIL() << "a group of unequal lists was taken";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(),
                 "parameters[1].values: group 'where' has 2 values in parameters[0], this one 1");
  }
}

TEST(Sweep, SeededDrawsRepeatAndFollowTheirDistribution) {
  const std::string text = kHead + R"(parameters:
  - {path: controller.Kq, uniform: [2, 4]}
  - {path: robot.model_mass_error, normal: {mean: 0.1, sd: 0.05}}
  - {path: "pushes[0].link", choice: [link_3, link_4, link_5]}
mode: random
count: 2000
seed: 5
)";
  const Sweep a = ParseSweep(text, "");
  const Sweep b = ParseSweep(text, "");
  const Sweep c = ParseSweep(text.substr(0, text.size() - 2) + "6\n", "");
  ASSERT_EQ(a.run_count(), 2000);
  double sum_u = 0.0, sum_n = 0.0, sum_n2 = 0.0;
  std::set<std::string> links;
  int differ = 0;
  for (long i = 0; i < a.run_count(); ++i) {
    const std::vector<std::string> v = SweepRunValues(a, i);
    EXPECT_EQ(v, SweepRunValues(b, i));
    differ += v != SweepRunValues(c, i);
    const double u = std::stod(v[0]), n = std::stod(v[1]);
    EXPECT_GE(u, 2.0);
    EXPECT_LT(u, 4.0);
    sum_u += u;
    sum_n += n;
    sum_n2 += n * n;
    links.insert(v[2]);
  }
  EXPECT_EQ(differ, 2000);
  const double n = 2000.0;
  // Means within 4 standard errors: uniform sd 2/sqrt(12), normal sd 0.05.
  EXPECT_NEAR(sum_u / n, 3.0, 4.0 * (2.0 / std::sqrt(12.0)) / std::sqrt(n));
  EXPECT_NEAR(sum_n / n, 0.1, 4.0 * 0.05 / std::sqrt(n));
  const double sd = std::sqrt(sum_n2 / n - (sum_n / n) * (sum_n / n));
  EXPECT_NEAR(sd, 0.05, 0.005);  // the standard error of an sd is sd / sqrt(2 n) = 0.0008
  EXPECT_EQ(links.size(), 3u);
}

TEST(Sweep, KeyPathsMakeMissingMappingsAndRunsPassTheLoader) {
  const Sweep s = ParseSweep(kHead + R"(parameters:
  - {path: robot.model_mass_error, values: [0.1]}
  - {path: "trajectory.position.delta", values: [[0.005, 0, 0]]}
  - {path: "scene.obstacles[1].position[2]", values: [0.09]}
)",
                             "");
  const std::string yaml = SweepRunYaml(s, 0);
  EXPECT_NE(yaml.find("model_mass_error: 0.1"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("position:"), std::string::npos) << yaml;
  const Scenario scenario = SweepRunScenario(s, 0);
  EXPECT_DOUBLE_EQ(scenario.robot.model_mass_error, 0.1);
  EXPECT_DOUBLE_EQ(scenario.duration, 0.5);
  EXPECT_DOUBLE_EQ(scenario.scene.obstacles.at(1).position.z(), 0.09);
  ASSERT_TRUE(scenario.trajectory.position.has_value());
  ASSERT_TRUE(scenario.trajectory.position->delta.has_value());
  EXPECT_DOUBLE_EQ(scenario.trajectory.position->delta->x(), 0.005);
  // The same file gives the same hash; another base text another.
  EXPECT_EQ(SweepHash(s), SweepHash(ParseSweep(s.source_text, "")));
  EXPECT_NE(SweepHash(s),
            SweepHash(ParseSweep(
                "base: case2\n" + s.source_text.substr(s.source_text.find('\n') + 1), "")));
}

// The figures the touch study checks, from ticks made to break them: a joint 0.05 rad past its
// upper limit, a NaN in dq, the tool on the table and on an obstacle.
TEST(Sweep, RunMetricsSeeLimitsNonFiniteStatesAndTheTable) {
  const Scenario scenario = LoadScenarioFile(ResolveAssetPath("scenarios/case1.yaml"));
  const control::RobotModel model = control::RobotModel::FromUrdfFile(scenario.robot.urdf);
  RunMetrics metrics(scenario);
  TickRecord r;
  r.q = scenario.robot.initial_q;
  metrics.Add(r);
  EXPECT_EQ(metrics.max_joint_limit_excess, 0.0);
  EXPECT_EQ(metrics.non_finite_ticks, 0);
  r.q[3] = model.upper_limits()[3] + 0.05;
  r.contact_pairs = {"tool/table"};
  metrics.Add(r);
  r.q = scenario.robot.initial_q;
  r.q[1] = model.lower_limits()[1] - 0.02;
  r.dq[2] = std::numeric_limits<double>::quiet_NaN();
  r.contact_pairs = {"tool/middle"};
  metrics.Add(r);
  EXPECT_NEAR(metrics.max_joint_limit_excess, 0.05, 1e-12);
  EXPECT_EQ(metrics.non_finite_ticks, 1);
  EXPECT_EQ(metrics.contact_pair_ticks.at("tool/table"), 1);
  EXPECT_EQ(metrics.contact_pair_ticks.at("tool/middle"), 1);
}

}  // namespace
}  // namespace hrisim::hri
