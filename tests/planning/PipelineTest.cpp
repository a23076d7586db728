// The planning pipeline's time limit, the auto portfolio and stop requests: every plan verified,
// the limit kept within a generous factor, the portfolio's choices a function of N and the
// limit alone, and a stop request answered with the best plan so far.

#include <gtest/gtest.h>

#include <atomic>

#include "generate/Generator.h"
#include "generate/Presets.h"
#include "heuristics/NearestNeighbour.h"
#include "planning/Pipeline.h"
#include "system/InputError.h"
#include "system/Verifier.h"

using namespace autowpt;

namespace {

Scenario paperScenario(std::size_t n, std::uint64_t seed) {
  generate::GeneratorSettings settings = generate::paperPreset();
  settings.n = n;
  return generate::generateScenario(settings, seed);
}

planning::PlanRequest autoRequest() {
  planning::PlanRequest request;
  request.solver = "auto";
  request.options.threads = 1;
  return request;
}

}  // namespace

TEST(Pipeline, AutoIsTheDefaultSolverAndItsDefaultLimitGrowsWithN) {
  EXPECT_EQ(planning::PlanRequest{}.solver, "auto");
  EXPECT_DOUBLE_EQ(planning::defaultTimeLimitSeconds(10), 0.2);
  EXPECT_DOUBLE_EQ(planning::defaultTimeLimitSeconds(100), 0.25);
  EXPECT_DOUBLE_EQ(planning::defaultTimeLimitSeconds(500), 1.25);
  EXPECT_DOUBLE_EQ(planning::defaultTimeLimitSeconds(1000), 2.5);
  EXPECT_DOUBLE_EQ(planning::defaultTimeLimitSeconds(100000), 5.0);
}

TEST(Pipeline, TheSavingsStartTakesAsManyShapesAsItsShareOfTheLimitAllows) {
  const planning::AutoOptions rule;
  // 4e-5 s an IoTD and 5e-6 s an IoTD and shape: at N = 100, 0.15 of 0.113 s buys 25 shapes
  // (stride 10), of 0.313 s 85 (stride 3), of 1 s all 240.
  EXPECT_EQ(planning::autoSavingsStride(100, 0.113, 1, rule), 10u);
  EXPECT_EQ(planning::autoSavingsStride(100, 0.313, 1, rule), 3u);
  EXPECT_EQ(planning::autoSavingsStride(100, 1.0, 1, rule), 1u);
  // Two threads buy twice the shapes (51; the fixed part is not shared); under 8 shapes are no
  // start at all: at N = 2000 the fixed part leaves one thread 7 shapes of 0.15 s, two 14.
  EXPECT_EQ(planning::autoSavingsStride(100, 0.113, 2, rule), 5u);
  EXPECT_EQ(planning::autoSavingsStride(2000, 1.0, 1, rule), 0u);
  EXPECT_EQ(planning::autoSavingsStride(2000, 1.03, 2, rule), 18u);
  EXPECT_EQ(planning::autoSavingsStride(100000, 1.0, 1, rule), 0u);
  // A share of 0 is nearest alone.
  planning::AutoOptions nearestOnly;
  nearestOnly.savingsShare = 0.0;
  EXPECT_EQ(planning::autoSavingsStride(100, 10.0, 1, nearestOnly), 0u);
  // More time never buys fewer shapes.
  std::size_t previous = 1000;
  for (double limit : {0.1, 0.2, 0.5, 1.0, 2.0, 5.0}) {
    const std::size_t stride = planning::autoSavingsStride(500, limit, 1, rule);
    if (stride == 0) continue;
    EXPECT_LE(stride, previous);
    previous = stride;
  }
}

TEST(Pipeline, AutoWithAnIterationCountIsTheSamePlanEveryTimeAndHasNoClock) {
  const Scenario s = paperScenario(120, 7);
  const ProblemData problem(s);
  planning::PlanRequest request = autoRequest();
  request.improveIterations = 300;
  const Plan a = planning::planProblem(problem, request);
  const Plan b = planning::planProblem(problem, request);
  EXPECT_TRUE(verifyPlan(s, a).ok());
  EXPECT_FALSE(a.timeLimitS.has_value());  // the iteration count bounds the search, not a clock
  ASSERT_EQ(a.routes.size(), b.routes.size());
  for (std::size_t r = 0; r < a.routes.size(); ++r) EXPECT_EQ(a.routes[r].iotds, b.routes[r].iotds);
  EXPECT_EQ(a.solver.rfind("auto:", 0), 0u) << a.solver;
  // Never worse than its nearest-neighbour start.
  EXPECT_LE(evaluatePlan(problem, a).totalEnergyJ, evaluatePlan(problem, heuristics::solveNearestNeighbour(problem)).totalEnergyJ);
}

TEST(Pipeline, TheTimeLimitHoldsWithinAGenerousFactorForAutoAndForAFixedSolver) {
  const Scenario s = paperScenario(400, 3);
  const ProblemData problem(s);
  // nearest's construction takes milliseconds, so the limit is the search's (savings' own time
  // would be the sanitizer build's more than the limit's).
  for (const char* solver : {"auto", "nearest"}) {
    planning::PlanRequest request = autoRequest();
    request.solver = solver;
    request.timeLimitSeconds = 0.4;
    const Plan plan = planning::planProblem(problem, request);
    EXPECT_TRUE(verifyPlan(s, plan).ok()) << solver;
    ASSERT_TRUE(plan.timeLimitS.has_value());
    EXPECT_DOUBLE_EQ(*plan.timeLimitS, 0.4);
    // The whole planning, verification included: not a timing figure, only far from runaway
    // (auto's savings start is sized for a release build; under the sanitizers it runs slower).
    EXPECT_LT(plan.computeMs, 10 * 400.0) << solver;
    // The limit is spent, not left: the search ran until near it.
    EXPECT_GT(plan.computeMs, 0.2 * 400.0) << solver;
    EXPECT_FALSE(plan.interrupted);
  }
}

TEST(Pipeline, AStopRequestEndsTheSearchWithAVerifiedPlanMarkedInterrupted) {
  const Scenario s = paperScenario(300, 11);
  const ProblemData problem(s);
  std::atomic<bool> stop{true};  // asked before the search begins: it must end at once
  for (const char* solver : {"auto", "savings"}) {
    planning::PlanRequest request = autoRequest();
    request.solver = solver;
    request.timeLimitSeconds = 600.0;
    request.stop = &stop;
    const Plan plan = planning::planProblem(problem, request);
    EXPECT_TRUE(verifyPlan(s, plan).ok()) << solver;
    EXPECT_TRUE(plan.interrupted) << solver;
    EXPECT_LT(plan.computeMs, 60'000.0) << solver;  // not the 600 s it was given
  }
}

TEST(Pipeline, ContradictoryOptionsAreRefusedByName) {
  planning::PlanRequest request = autoRequest();
  request.improveSeconds = 2.0;
  EXPECT_THROW(planning::checkPlanRequest(request), InputError);
  for (double bad : {0.0, -1.0, std::nan(""), 1e9}) {
    planning::PlanRequest timed = autoRequest();
    timed.timeLimitSeconds = bad;
    try {
      planning::checkPlanRequest(timed);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--time-limit"), std::string::npos) << e.what();
    }
  }
}
