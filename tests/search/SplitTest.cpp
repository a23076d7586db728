// The optimal split (search/Split.h) against brute force over every cut of small tours, with
// storage and battery both binding, and its guarantee on whole plans.

#include "search/Split.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "TestScenarios.h"
#include "generate/Generator.h"
#include "generate/Presets.h"
#include "heuristics/NearestNeighbour.h"
#include "system/Random.h"
#include "system/Verifier.h"

namespace autowpt::testing {
namespace {

/// A random field of `n` IoTDs whose storage holds about `perRoute` of them and whose battery
/// binds about as often.
Scenario tightScenario(std::size_t n, double perRoute, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Iotd> iotds;
  for (std::size_t i = 0; i < n; ++i)
    iotds.push_back(iotd("i" + std::to_string(i), rng.uniform(-400.0, 400.0), rng.uniform(-400.0, 400.0), rng.uniform(0.5, 2.0)));
  Scenario s = paperScenario(std::move(iotds));
  s.uav.storageMb = 1.25 * perRoute;
  return s;
}

/// Every cut of the tour (2^(n−1) of them): the least energy of those whose routes are all
/// feasible by the verifier's own rules.
double bruteForce(const ProblemData& problem, const std::vector<std::size_t>& tour) {
  const std::size_t n = tour.size();
  double best = std::numeric_limits<double>::infinity();
  for (std::uint64_t cuts = 0; cuts < (1ULL << (n - 1)); ++cuts) {
    Plan plan;
    plan.routes.emplace_back();
    for (std::size_t k = 0; k < n; ++k) {
      if (k > 0 && (cuts >> (k - 1) & 1)) plan.routes.emplace_back();
      plan.routes.back().iotds.push_back(tour[k]);
    }
    const PlanReport report = evaluatePlan(problem, plan);
    if (verifyPlan(problem.scenario(), report).ok()) best = std::min(best, report.totalEnergyJ);
  }
  return best;
}

TEST(Split, IsOptimalOverEveryCutOfSmallTours) {
  int batteryBound = 0, storageBound = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const std::size_t n = 4 + seed % 9;  // 4 … 12 IoTDs
    Scenario s = tightScenario(n, 2.0 + static_cast<double>(seed % 4), seed);
    // Every third scenario: a battery that binds before the storage does.
    if (seed % 3 == 0) {
      s.uav.storageMb = 1e6;
      const ProblemData loose(s);
      double hardest = 0.0;  // the dearest IoTD alone
      for (std::size_t i = 0; i < n; ++i)
        hardest = std::max(hardest, 2.0 * loose.distanceToDepot(i) * loose.flightJoulesPerMetre() + loose.hoverEnergy(i));
      s.uav.batteryMah *= hardest * (1.1 + 0.3 * static_cast<double>(seed % 5)) / loose.batteryJ();
    }
    const ProblemData problem(s);
    std::vector<std::size_t> tour(n);
    for (std::size_t k = 0; k < n; ++k) tour[k] = k;
    Rng rng(seed * 77);
    for (std::size_t k = n - 1; k > 0; --k) std::swap(tour[k], tour[rng.below(k + 1)]);
    const double expected = bruteForce(problem, tour);
    if (!std::isfinite(expected)) continue;  // an IoTD that fits no route alone: not a scenario
    Plan split;
    split.routes = search::splitTour(problem, tour);
    const PlanReport report = evaluatePlan(problem, split);
    ASSERT_TRUE(verifyPlan(s, report).ok()) << "seed " << seed;
    EXPECT_NEAR(report.totalEnergyJ, expected, 1e-6 * expected) << "seed " << seed;
    std::vector<std::size_t> order;  // the tour itself, cut: nothing reordered
    for (const Route& r : split.routes) order.insert(order.end(), r.iotds.begin(), r.iotds.end());
    EXPECT_EQ(order, tour);
    (seed % 3 == 0 ? batteryBound : storageBound) += split.routes.size() > 1;
  }
  EXPECT_GT(batteryBound, 5);  // both limits really cut routes
  EXPECT_GT(storageBound, 10);
}

TEST(Split, NeverRaisesAPlansEnergy) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    auto settings = generate::paperPreset();
    settings.n = 150;
    const Scenario s = generate::generateScenario(settings, seed);
    const ProblemData problem(s);
    const Plan plan = heuristics::solveNearestNeighbour(problem);
    const Plan split = search::splitPlan(problem, plan);
    const PlanReport before = evaluatePlan(problem, plan), after = evaluatePlan(problem, split);
    EXPECT_TRUE(verifyPlan(s, after).ok());
    EXPECT_LE(after.totalEnergyJ, before.totalEnergyJ * (1.0 + 1e-12)) << "seed " << seed;
  }
}

TEST(Split, IotdsOnTheDepotTakeAsFewUavsAsTheStorageAllows) {
  std::vector<Iotd> iotds;
  for (int i = 0; i < 30; ++i) iotds.push_back(iotd("d" + std::to_string(i), 0.0, 0.0, 1.0));
  Scenario s = paperScenario(std::move(iotds));
  s.uav.storageMb = 10.0;
  const ProblemData problem(s);
  std::vector<std::size_t> tour(30);
  for (std::size_t k = 0; k < 30; ++k) tour[k] = k;
  EXPECT_EQ(search::splitTour(problem, tour).size(), 3u);  // ties go to fewer routes
}

}  // namespace
}  // namespace autowpt::testing
