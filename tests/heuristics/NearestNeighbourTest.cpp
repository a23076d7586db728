#include "heuristics/NearestNeighbour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

namespace autowpt {
namespace {

/// The nearest-neighbour rule written plainly: a scan over every IoTD per step.
Plan nearestByScan(const ProblemData& problem) {
  const std::size_t n = problem.size();
  std::vector<bool> served(n, false);
  std::size_t count = 0;
  Plan plan;
  while (count < n) {
    Route route;
    double battery = problem.batteryJ(), storage = problem.storageBits();
    Point at = problem.depot();
    for (;;) {
      std::size_t best = n;
      double bestDistance = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i) {
        if (served[i] || problem.dataBits(i) > storage) continue;
        const double d = problem.scenario().distance(at, problem.position(i));
        if (d >= bestDistance) continue;
        if (battery - (problem.flightJoulesPerMetre() * (d + problem.distanceToDepot(i)) + problem.hoverEnergy(i)) < 0.0) continue;
        best = i;
        bestDistance = d;
      }
      if (best == n) break;
      served[best] = true;
      ++count;
      route.iotds.push_back(best);
      battery -= problem.flightJoulesPerMetre() * bestDistance + problem.hoverEnergy(best);
      storage -= problem.dataBits(best);
      at = problem.position(best);
    }
    plan.routes.push_back(std::move(route));
  }
  return plan;
}

TEST(NearestNeighbour, TheGridIndexChoosesExactlyAsAScanOverEveryIotd) {
  // Random fields, loose and tight UAVs, points on a lattice (many equal distances: ties go to
  // the lower index either way) and CVRPLIB-style rounded distances.
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    auto settings = generate::paperPreset();
    settings.n = 50 + 40 * seed;
    if (seed % 3 == 1) {
      settings.uav.storageMb = 6.0;
      settings.uav.batteryMah = 1100.0;
    }
    Scenario s = generate::generateScenario(settings, seed);
    if (seed % 4 == 0)
      for (Iotd& d : s.iotds) d.position = {std::round(d.position.x / 100.0) * 100.0, std::round(d.position.y / 100.0) * 100.0};
    if (seed % 4 == 2) s.distanceRule = DistanceRule::RoundedEuclidean;
    const ProblemData p(s);
    const Plan grid = heuristics::solveNearestNeighbour(p);
    EXPECT_EQ(grid.routes, nearestByScan(p).routes) << "seed " << seed;
    EXPECT_TRUE(verifyPlan(s, grid).ok()) << seed;
  }
}

TEST(NearestNeighbour, TheBlocksSkipOnlyWhatCannotBeChosenOnLargeFields) {
  // Fields of thousands of IoTDs, so the grid has many 8 × 8 blocks: empty ones, ones whose
  // least datum does not fit (a small store), and ones wholly beyond the best distance, with
  // the depot in a corner and in the middle.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    auto settings = generate::paperPreset();
    settings.n = 2500 * seed;
    if (seed == 2) settings.uav.storageMb = 4.0;
    Scenario s = generate::generateScenario(settings, 100 + seed);
    if (seed == 3) s.depot = {500.0, 500.0};
    const ProblemData p(s);
    EXPECT_EQ(heuristics::solveNearestNeighbour(p).routes, nearestByScan(p).routes) << "seed " << seed;
  }
}

}  // namespace
}  // namespace autowpt
