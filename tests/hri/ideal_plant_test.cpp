// The ideal plant's integration: one RK4 step per 2 ms tick against two 1 ms substeps, on the 20 s
// benchmark scenario (no contacts, no pushes: the substep only sets the integration error).
#include <gtest/gtest.h>

#include <cstdio>

#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/session.h"

namespace hrisim::hri {
namespace {

std::vector<control::Vector7> Joints(const Scenario& scenario) {
  Session session(scenario);
  std::vector<control::Vector7> q;
  while (!session.done()) {
    session.Tick();
    q.push_back(session.last().q);
  }
  return q;
}

TEST(IdealPlant, OneRk4StepPerTickMatchesTwoSubsteps) {
  Scenario one = LoadScenarioFile(ResolveAssetPath("scenarios/ideal_long.yaml"));
  ASSERT_EQ(one.plant, PlantKind::kIdeal);
  ASSERT_EQ(one.physics_substeps, 1);
  ASSERT_TRUE(one.pushes.empty());
  Scenario two = one;
  two.physics_substeps = 2;
  const std::vector<control::Vector7> a = Joints(one);
  const std::vector<control::Vector7> b = Joints(two);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0, travel = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, (a[i] - b[i]).cwiseAbs().maxCoeff());
    travel = std::max(travel, (a[i] - a.front()).cwiseAbs().maxCoeff());
  }
  std::printf("20 s: largest |q(1 substep) - q(2 substeps)| = %.3g rad over %.3g rad of travel\n",
              worst, travel);
  EXPECT_GT(travel, 0.1);  // the arm really moved
  // RK4's local error is O(h^5): at h = 2 ms and these joint rates it stays near 1e-12 rad.
  EXPECT_LT(worst, 1e-10);
}

}  // namespace
}  // namespace hrisim::hri
