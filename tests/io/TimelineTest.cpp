#include "io/Timeline.h"

#include <gtest/gtest.h>

#include <cmath>

#include "TestScenarios.h"

namespace autowpt {
namespace {

using testing::iotd;
using testing::paperScenario;

// Depot (0,0) → a (300,400) → b (300,0) → depot: 500 + 400 + 300 m at 10 m/s.
TEST(Timeline, FollowsEachRouteAndEndsWithItsEnergyAndDuration) {
  const Scenario s = paperScenario({iotd("a", 300, 400, 1.0), iotd("b, with a comma", 300, 0, 0.5)});
  const ProblemData problem(s);
  const PlanReport report = evaluatePlan(problem, Plan{{Route{{0, 1}}}, "hand", "", 0, {}, false});
  const auto timelines = io::routeTimelines(problem, report);
  ASSERT_EQ(timelines.size(), 1u);
  const io::RouteTimeline& t = timelines[0];
  ASSERT_EQ(t.stops.size(), 2u);
  const ServiceTimes& a = problem.service(0);
  EXPECT_NEAR(t.stops[0].arrivalS, 50.0, 1e-9);
  EXPECT_NEAR(t.stops[0].departureS, 50.0 + a.wptSeconds + a.collectSeconds, 1e-9);
  EXPECT_NEAR(t.stops[1].arrivalS, t.stops[0].departureS + 40.0, 1e-9);
  EXPECT_NEAR(t.stops[0].energyUsedJ, 500 * problem.flightJoulesPerMetre() + a.energyJ, 1e-6);
  EXPECT_NEAR(t.returnS, report.routes[0].durationS, 1e-9);
  EXPECT_NEAR(t.energyUsedJ, report.routes[0].energyJ, 1e-6);
  EXPECT_NEAR(t.batteryLeftJ, problem.batteryJ() - report.routes[0].energyJ, 1e-6);
  EXPECT_NEAR(t.storageLeftBits, problem.storageBits() - problem.dataBits(0) - problem.dataBits(1), 1e-3);
  // The CSV quotes an id with a comma, so every row keeps its ten columns.
  const std::string csv = io::writeTimelineCsv(problem, report);
  EXPECT_NE(csv.find("\"b, with a comma\""), std::string::npos) << csv;
}

TEST(Timeline, AnUnlimitedBatteryStillCountsTheEnergyUsed) {
  Scenario s = paperScenario({iotd("a", 300, 400, 1.0)});
  s.uav.batteryMah = std::numeric_limits<double>::infinity();
  const ProblemData problem(s);
  const PlanReport report = evaluatePlan(problem, Plan{{Route{{0}}}, "hand", "", 0, {}, false});
  const io::RouteTimeline t = io::routeTimelines(problem, report)[0];
  EXPECT_NEAR(t.energyUsedJ, report.routes[0].energyJ, 1e-6);
  EXPECT_TRUE(std::isinf(t.batteryLeftJ));
  EXPECT_NE(io::writeTimelineCsv(problem, report).find("1,1,a,50.000,"), std::string::npos);
}

}  // namespace
}  // namespace autowpt
