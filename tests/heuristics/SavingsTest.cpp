#include "heuristics/Savings.h"

#include <gtest/gtest.h>

#include "TestScenarios.h"
#include "generate/Generator.h"
#include "heuristics/NearestNeighbour.h"
#include "search/Improver.h"
#include "system/Random.h"
#include "system/Verifier.h"

namespace autowpt {
namespace {

using testing::iotd;
using testing::paperScenario;

TEST(Savings, IotdsOnTheDepotShareUavsAndTheImproverEmptiesRoutes) {
  // Every IoTD on the depot: every saving is 0. 300 IoTDs of 1 MB, storage 150 MB: 2 UAVs.
  std::vector<Iotd> iotds;
  for (int i = 0; i < 300; ++i) iotds.push_back(iotd("d" + std::to_string(i), 0.0, 0.0, 1.0));
  const Scenario s = paperScenario(std::move(iotds));
  const ProblemData problem(s);
  const Plan plan = heuristics::solveSavings(problem);
  EXPECT_TRUE(verifyPlan(s, evaluatePlan(problem, plan)).ok());
  EXPECT_EQ(plan.routes.size(), 2u);
  // One UAV per IoTD, improved: the routes it can empty go.
  Plan each;
  for (std::size_t i = 0; i < 300; ++i) each.routes.push_back(Route{{i}});
  search::ImproveOptions options;
  options.maxIterations = 3;
  const Plan improved = search::improvePlan(problem, each, options);
  const PlanReport before = evaluatePlan(problem, each), after = evaluatePlan(problem, improved);
  EXPECT_TRUE(verifyPlan(s, after).ok());
  EXPECT_EQ(improved.routes.size(), 2u);
  EXPECT_NEAR(after.totalEnergyJ, before.totalEnergyJ, 1e-9 * before.totalEnergyJ);
}

TEST(Savings, MergesTwoFarNeighboursIntoOneRoute) {
  // s_ab = 1000 + 1000.05 − 10 > 0: one UAV serves both.
  const Scenario s = paperScenario({iotd("a", 600, 800, 0.5), iotd("b", 610, 800, 0.5)});
  const Plan plan = heuristics::clarkeWright(ProblemData(s));
  ASSERT_EQ(plan.routes.size(), 1u);
  EXPECT_EQ(plan.routes[0].iotds.size(), 2u);
}

TEST(Savings, DoesNotMergeBeyondStorage) {
  Scenario s = paperScenario({iotd("a", 600, 800, 0.6), iotd("b", 610, 800, 0.6), iotd("c", 620, 800, 0.6)});
  s.uav.storageMb = 1.3;  // two fit, three do not
  const Plan plan = heuristics::solveSavings(ProblemData(s));
  EXPECT_EQ(plan.routes.size(), 2u);
  EXPECT_TRUE(verifyPlan(s, plan).ok());
}

TEST(Savings, DoesNotMergeBeyondTheBatteryIncludingHoverEnergy) {
  // a is 1000 m from the depot, b 1006.03 m. Alone b needs 15090.5 J + e_b (39.95 J at
  // 0.85 MB) = 15130.4 J; together 2016.03 m = 15120.2 J of flight, 15200.1 J with both hover
  // energies. A 15150 J battery would take the merged route only if hover were forgotten.
  Scenario s = paperScenario({iotd("a", 600, 800, 0.85), iotd("b", 610, 800, 0.85)});
  s.uav.batteryMah = 15150.0 / (3.6 * 7.4);
  validateScenario(s, "t");
  const Plan plan = heuristics::solveSavings(ProblemData(s));
  EXPECT_EQ(plan.routes.size(), 2u);
  EXPECT_TRUE(verifyPlan(s, plan).ok());
}

TEST(Savings, IsFeasibleOnRandomScenariosAndBeatsNearestOnAverage) {
  Rng rng(3);
  double savingsTotal = 0.0, nearestTotal = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    auto settings = generate::paperPreset();
    settings.n = rng.below(80);
    settings.uav.storageMb = rng.uniform() < 0.5 ? 3.0 : 150.0;
    settings.uav.batteryMah = rng.uniform() < 0.5 ? 900.0 : 2200.0;
    const Scenario scenario = generate::generateScenario(settings, static_cast<std::uint64_t>(trial));
    const ProblemData problem(scenario);
    const Plan plan = heuristics::solveSavings(problem);
    const Verification v = verifyPlan(scenario, plan);
    ASSERT_TRUE(v.ok()) << v.violations.front();
    EXPECT_EQ(plan.routes, heuristics::solveSavings(problem).routes);
    savingsTotal += evaluatePlan(problem, plan).totalEnergyJ;
    nearestTotal += evaluatePlan(problem, heuristics::solveNearestNeighbour(problem)).totalEnergyJ;
  }
  EXPECT_LT(savingsTotal, 0.95 * nearestTotal);
}

TEST(Savings, HandlesLargeScenariosWithNeighbourPairs) {
  auto settings = generate::paperPreset();
  settings.n = 1500;
  const Scenario scenario = generate::generateScenario(settings, 2);
  const ProblemData problem(scenario);
  const Plan plan = heuristics::solveSavings(problem);
  EXPECT_TRUE(verifyPlan(scenario, plan).ok());
  EXPECT_LT(evaluatePlan(problem, plan).totalEnergyJ,
            evaluatePlan(problem, heuristics::solveNearestNeighbour(problem)).totalEnergyJ);
}

}  // namespace
}  // namespace autowpt
