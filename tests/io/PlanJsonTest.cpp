#include "io/PlanJson.h"

#include <gtest/gtest.h>

#include "generate/Generator.h"
#include "heuristics/NearestNeighbour.h"
#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt {
namespace {

TEST(PlanJson, RoundTripsEveryFigure) {
  generate::GeneratorSettings settings = generate::paperPreset();
  settings.n = 60;
  const Scenario s = generate::generateScenario(settings, 5);
  const ProblemData problem(s);
  Plan plan = heuristics::solveNearestNeighbour(problem);
  plan.computeMs = 1.25;
  const PlanReport report = evaluatePlan(problem, plan);
  const std::string text = io::writePlanJson(s, report);
  const PlanReport back = io::readPlanJson(text, "p.json", s);
  EXPECT_EQ(back.uavCount, report.uavCount);
  EXPECT_EQ(back.totalEnergyJ, report.totalEnergyJ);  // shortest round-trip doubles: exact
  EXPECT_EQ(back.computeMs, 1.25);
  ASSERT_EQ(back.routes.size(), report.routes.size());
  for (std::size_t r = 0; r < back.routes.size(); ++r) {
    EXPECT_EQ(back.routes[r].distanceM, report.routes[r].distanceM);
    ASSERT_EQ(back.routes[r].stops.size(), report.routes[r].stops.size());
    for (std::size_t k = 0; k < back.routes[r].stops.size(); ++k)
      EXPECT_EQ(back.routes[r].stops[k].iotd, report.routes[r].stops[k].iotd);
  }
  EXPECT_TRUE(verifyPlan(s, back).ok());
}

TEST(PlanJson, RejectsAPlanForAnotherScenario) {
  generate::GeneratorSettings settings = generate::paperPreset();
  settings.n = 5;
  const Scenario a = generate::generateScenario(settings, 1);
  Scenario b = a;
  b.name = "other";
  const ProblemData problem(a);
  const std::string text = io::writePlanJson(a, evaluatePlan(problem, heuristics::solveNearestNeighbour(problem)));
  EXPECT_THROW(io::readPlanJson(text, "p.json", b), InputError);
}

}  // namespace
}  // namespace autowpt
