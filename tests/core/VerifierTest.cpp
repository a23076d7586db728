#include "system/Verifier.h"

#include <gtest/gtest.h>

#include "TestScenarios.h"

namespace autowpt {
namespace {

using testing::iotd;
using testing::paperScenario;

// depot (0,0) → d1 (300,400) → d2 (300,0) → depot: 500 + 400 + 300 = 1200 m.
// Flight 75 W / 10 m/s · 1200 m = 9000 J. Hover (docs/system-model.md): 0.85 MB → 39.951433 J,
// 0.2 MB → 9.400337 J. Route energy 9049.351770 J.
constexpr double kRouteMetres = 1200.0;
constexpr double kFlightJ = 75.0 / 10.0 * kRouteMetres;
constexpr double kHoverD1 = 39.951433, kHoverD2 = 9.400337;
constexpr double kTotalJ = kFlightJ + kHoverD1 + kHoverD2;

Scenario twoIotds() {
  return paperScenario({iotd("d1", 300, 400, 0.85), iotd("d2", 300, 0, 0.2)});
}

PlanReport reportOf(const Scenario& s, std::vector<std::vector<std::size_t>> routes) {
  const ProblemData problem(s);
  Plan plan;
  for (auto& r : routes) plan.routes.push_back(Route{r});
  return evaluatePlan(problem, plan);
}

bool mentions(const Verification& v, const std::string& text) {
  for (const auto& line : v.violations)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

TEST(Verifier, AcceptsAFeasiblePlanAndItsFiguresMatchAHandComputation) {
  const Scenario s = twoIotds();
  const PlanReport report = reportOf(s, {{0, 1}});
  EXPECT_NEAR(report.totalDistanceM, kRouteMetres, 1e-9);
  EXPECT_NEAR(report.flightEnergyJ, kFlightJ, 1e-9);
  EXPECT_NEAR(report.hoverEnergyJ, kHoverD1 + kHoverD2, 1e-5);
  EXPECT_NEAR(report.totalEnergyJ, kTotalJ, 1e-5);
  EXPECT_NEAR(report.routes[0].dataMb, 1.05, 1e-12);
  const double hoverSeconds = report.routes[0].stops[0].wptSeconds + report.routes[0].stops[0].collectSeconds +
                              report.routes[0].stops[1].wptSeconds + report.routes[0].stops[1].collectSeconds;
  EXPECT_NEAR(report.routes[0].durationS, kRouteMetres / 10.0 + hoverSeconds, 1e-9);
  EXPECT_NEAR(hoverSeconds * 50.5, kHoverD1 + kHoverD2, 1e-5);  // a = b = 50.5 W here
  const Verification v = verifyPlan(s, report);
  EXPECT_TRUE(v.ok()) << v.violations.front();
}

TEST(Verifier, AcceptsOneUavPerIotd) {
  const Scenario s = twoIotds();
  const PlanReport report = reportOf(s, {{1}, {0}});
  EXPECT_NEAR(report.totalDistanceM, 600.0 + 1000.0, 1e-9);
  EXPECT_EQ(report.uavCount, 2);
  EXPECT_TRUE(verifyPlan(s, report).ok());
}

TEST(Verifier, CatchesAMissingIotd) {
  const Scenario s = twoIotds();
  const Verification v = verifyPlan(s, reportOf(s, {{0}}));
  ASSERT_FALSE(v.ok());
  EXPECT_TRUE(mentions(v, "\"d2\" is not served")) << v.violations.front();
}

TEST(Verifier, CatchesADuplicateIotd) {
  const Scenario s = twoIotds();
  const Verification v = verifyPlan(s, reportOf(s, {{0, 1}, {0}}));
  ASSERT_FALSE(v.ok());
  EXPECT_TRUE(mentions(v, "\"d1\" is served more than once"));
}

TEST(Verifier, CatchesStorageOverflow) {
  Scenario s = twoIotds();
  s.uav.storageMb = 1.0;  // each IoTD fits alone, both (1.05 MB) do not
  const Verification v = verifyPlan(s, reportOf(s, {{0, 1}}));
  ASSERT_FALSE(v.ok());
  EXPECT_TRUE(mentions(v, "more than its storage of 1 MB")) << v.violations.front();
  EXPECT_TRUE(verifyPlan(s, reportOf(s, {{0}, {1}})).ok());
}

TEST(Verifier, CatchesBatteryOverflow) {
  Scenario s = twoIotds();
  // 8000 J: d1 alone needs 7500 + 39.95 J, d2 alone 4500 + 9.40 J, both together 9049.35 J.
  s.uav.batteryMah = 8000.0 / (3.6 * 7.4);
  validateScenario(s, "test");
  const Verification v = verifyPlan(s, reportOf(s, {{0, 1}}));
  ASSERT_FALSE(v.ok());
  EXPECT_TRUE(mentions(v, "more than its battery")) << v.violations.front();
  EXPECT_TRUE(verifyPlan(s, reportOf(s, {{0}, {1}})).ok());
}

TEST(Verifier, CatchesEveryWrongFigure) {
  const Scenario s = twoIotds();
  const PlanReport good = reportOf(s, {{0, 1}});
  struct Case {
    const char* mentions;
    void (*spoil)(PlanReport&);
  };
  const Case cases[] = {
      {"total_energy_j", [](PlanReport& r) { r.totalEnergyJ += 1.0; }},
      {"flight_energy_j", [](PlanReport& r) { r.flightEnergyJ *= 0.99; }},
      {"hover_energy_j", [](PlanReport& r) { r.hoverEnergyJ = 0.0; }},
      {"total_distance_m", [](PlanReport& r) { r.totalDistanceM -= 10.0; }},
      {"uav_count", [](PlanReport& r) { r.uavCount = 3; }},
      {"UAV 1 distance_m", [](PlanReport& r) { r.routes[0].distanceM = 1000.0; }},
      {"UAV 1 energy_j", [](PlanReport& r) { r.routes[0].energyJ += 0.01; }},
      {"UAV 1 data_mb", [](PlanReport& r) { r.routes[0].dataMb = 2.0; }},
      {"UAV 1 duration_s", [](PlanReport& r) { r.routes[0].durationS = 1.0; }},
      {"t_wpt_s", [](PlanReport& r) { r.routes[0].stops[1].wptSeconds *= 2.0; }},
      {"t_collect_s", [](PlanReport& r) { r.routes[0].stops[0].collectSeconds = 0.0; }},
      {"stop 2 (IoTD \"d2\") energy_j", [](PlanReport& r) { r.routes[0].stops[1].energyJ = 1.0; }},
  };
  for (const Case& c : cases) {
    PlanReport bad = good;
    c.spoil(bad);
    const Verification v = verifyPlan(s, bad);
    ASSERT_FALSE(v.ok()) << c.mentions;
    EXPECT_TRUE(mentions(v, c.mentions)) << c.mentions << " / " << v.violations.front();
  }
}

TEST(Verifier, ToleratesOnlyRoundOffInFigures) {
  const Scenario s = twoIotds();
  PlanReport report = reportOf(s, {{0, 1}});
  report.totalEnergyJ *= 1.0 + 1e-12;
  EXPECT_TRUE(verifyPlan(s, report).ok());
  report.totalEnergyJ *= 1.0 + 1e-5;
  EXPECT_FALSE(verifyPlan(s, report).ok());
}

TEST(Verifier, RejectsARouteWithoutIotds) {
  const Scenario s = twoIotds();
  const Verification v = verifyPlan(s, reportOf(s, {{0, 1}, {}}));
  EXPECT_TRUE(mentions(v, "UAV 2 serves no IoTD"));
}

TEST(Verifier, AcceptsTheEmptyPlanOfAnEmptyScenario) {
  const Scenario s = paperScenario({});
  const PlanReport report = reportOf(s, {});
  EXPECT_EQ(report.uavCount, 0);
  EXPECT_EQ(report.totalEnergyJ, 0.0);
  EXPECT_TRUE(verifyPlan(s, report).ok());
}

TEST(Verifier, ChecksFeasibilityOfABarePlan) {
  Scenario s = twoIotds();
  s.uav.storageMb = 1.0;
  Plan plan;
  plan.routes = {Route{{0, 1}}};
  EXPECT_FALSE(verifyPlan(s, plan).ok());
  plan.routes = {Route{{0}}, Route{{1}}};
  EXPECT_TRUE(verifyPlan(s, plan).ok());
}

}  // namespace
}  // namespace autowpt
