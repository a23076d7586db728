#include "heuristics/NearestNeighbour.h"

#include <gtest/gtest.h>

#include "TestScenarios.h"
#include "generate/Generator.h"
#include "system/Random.h"
#include "system/Verifier.h"

namespace autowpt {
namespace {

using testing::iotd;
using testing::paperScenario;

TEST(NearestNeighbour, FliesAlongALineInOrder) {
  const Scenario s = paperScenario({iotd("c", 300, 0, 1), iotd("a", 100, 0, 1), iotd("b", 200, 0, 1)});
  const Plan plan = heuristics::solveNearestNeighbour(ProblemData(s));
  ASSERT_EQ(plan.routes.size(), 1u);
  EXPECT_EQ(plan.routes[0].iotds, (std::vector<std::size_t>{1, 2, 0}));
}

TEST(NearestNeighbour, StartsANewUavWhenStorageIsFull) {
  Scenario s = paperScenario({iotd("c", 300, 0, 1), iotd("a", 100, 0, 1), iotd("b", 200, 0, 1)});
  s.uav.storageMb = 2.0;
  const Plan plan = heuristics::solveNearestNeighbour(ProblemData(s));
  ASSERT_EQ(plan.routes.size(), 2u);
  EXPECT_EQ(plan.routes[0].iotds, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(plan.routes[1].iotds, (std::vector<std::size_t>{0}));
}

TEST(NearestNeighbour, SkipsTheNearestIotdWhenItCouldNotReturnFromIt) {
  // From a (400, 0) the nearest is b (800, 300), 500 m away, but depot→a→b→depot is 1754.4 m
  // = 13158 J + 18.8 J hover > 13000 J. c (400, 600) is 600 m away and depot→a→c→depot is
  // 1721.1 m = 12908 J + 18.8 J, which fits. b then flies alone (1708.8 m, 12825 J).
  Scenario s = paperScenario({iotd("a", 400, 0, 0.2), iotd("b", 800, 300, 0.2), iotd("c", 400, 600, 0.2)});
  s.uav.batteryMah = 13000.0 / (3.6 * 7.4);
  validateScenario(s, "t");
  const Plan plan = heuristics::solveNearestNeighbour(ProblemData(s));
  ASSERT_EQ(plan.routes.size(), 2u);
  EXPECT_EQ(plan.routes[0].iotds, (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(plan.routes[1].iotds, (std::vector<std::size_t>{1}));
}

TEST(NearestNeighbour, AlwaysGivesAVerifiedPlan) {
  Rng rng(11);
  for (int trial = 0; trial < 150; ++trial) {
    auto settings = generate::paperPreset();
    settings.n = rng.below(60);
    settings.uav.storageMb = rng.uniform() < 0.5 ? 3.0 : 150.0;            // tight or loose
    settings.uav.batteryMah = rng.uniform() < 0.5 ? 900.0 : 2200.0;        // ≈24 kJ or 58.6 kJ
    const Scenario s = generate::generateScenario(settings, trial);
    const Plan plan = heuristics::solveNearestNeighbour(ProblemData(s));
    const Verification v = verifyPlan(s, plan);
    ASSERT_TRUE(v.ok()) << v.violations.front();
    EXPECT_EQ(plan.routes.size() == 0, s.iotds.empty());
  }
}

TEST(NearestNeighbour, IsDeterministic) {
  const Scenario s = generate::generateScenario(generate::paperPreset(), 3);
  const ProblemData problem(s);
  EXPECT_EQ(heuristics::solveNearestNeighbour(problem).routes, heuristics::solveNearestNeighbour(problem).routes);
}

}  // namespace
}  // namespace autowpt
