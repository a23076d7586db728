// No-fly zones through the whole core (issue 48): a scenario with zones is refused with one line
// where a stop is inside one or within its clearance (naming both) or walled in; every planner
// flies round them, its plan file states each detour's waypoints, and the independent verifier
// checks every segment; a hand case priced exactly; and a property test of random fields with
// random zones (concave, holed, touching, overlapping) through every classical planner.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>

#include "PropertyScenarios.h"
#include "TestScenarios.h"
#include "geometry/ClearPaths.h"
#include "io/PlanJson.h"
#include "io/ScenarioJson.h"
#include "planning/Pipeline.h"
#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt {
namespace {

using testing::iotd;
using testing::paperScenario;

NoFlyZone box(double x0, double y0, double x1, double y1, std::string name) {
  return {std::move(name), {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, {}};
}

std::string refusal(const Scenario& s) {
  try {
    validateScenario(s, "field.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool mentions(const Verification& v, const std::string& text) {
  for (const auto& line : v.violations)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

// A wall between the depot (0, 0) and an IoTD at (200, 0): the box x 90…110, y −50…50.
Scenario walled(double clearanceM) {
  Scenario s = paperScenario({iotd("far", 200, 0, 0.5)});
  s.area.reset();
  s.noFlyZones = {box(90, -50, 110, 50, "tower")};
  s.clearanceM = clearanceM;
  return s;
}

TEST(NoFlyZones, AStopInsideAZoneOrItsClearanceIsRefusedNamingBoth) {
  Scenario s = walled(5.0);
  EXPECT_EQ(refusal(s), "");
  s.iotds[0].position = {100, 0};
  EXPECT_NE(refusal(s).find("iotds[0]"), std::string::npos) << refusal(s);
  EXPECT_NE(refusal(s).find("inside no-fly zone \"tower\""), std::string::npos) << refusal(s);
  EXPECT_NE(refusal(s).find("\"far\""), std::string::npos) << refusal(s);
  s.iotds[0].position = {113, 0};  // 3 m from the edge at x = 110
  EXPECT_NE(refusal(s).find("3.00 m from no-fly zone \"tower\", within its clearance of 5 m"), std::string::npos) << refusal(s);
  s.iotds[0].position = {115, 0};  // exactly on the clearance's boundary: allowed
  EXPECT_EQ(refusal(s), "");
  s.depot = {88, 10};
  EXPECT_NE(refusal(s).find("depot"), std::string::npos) << refusal(s);
}

TEST(NoFlyZones, MalformedZonesAndAWalledInStopAreRefused) {
  Scenario s = walled(5.0);
  s.noFlyZones[0].outer = {{0, 0}, {10, 10}, {10, 0}, {0, 10}};  // a bow tie
  EXPECT_NE(refusal(s).find("no_fly_zones[0]"), std::string::npos) << refusal(s);
  EXPECT_NE(refusal(s).find("crosses or touches itself"), std::string::npos) << refusal(s);
  s = walled(5.0);
  s.noFlyZones[0].outer = {{0, 0}, {10, 0}, {20, 0}};
  EXPECT_NE(refusal(s).find("no_fly_zones[0]"), std::string::npos) << refusal(s);
  s = walled(-1.0);
  EXPECT_NE(refusal(s).find("clearance_m"), std::string::npos) << refusal(s);
  s = walled(5.0);
  s.noFlyZones[0].outer[1].x = 1e12;
  EXPECT_NE(refusal(s).find("no_fly_zones[0].polygon[1] x"), std::string::npos) << refusal(s);
  s = walled(5.0);
  s.distanceRule = DistanceRule::RoundedEuclidean;
  EXPECT_NE(refusal(s).find("cvrplib-rounded"), std::string::npos) << refusal(s);
  // A ring of four boxes round the IoTD with no gap wider than twice the clearance.
  s = walled(5.0);
  s.noFlyZones = {box(180, -20, 220, -12, "south"), box(180, 12, 220, 20, "north"), box(180, -20, 188, 20, "west"),
                  box(212, -20, 220, 20, "east")};
  EXPECT_NE(refusal(s).find("cannot be reached from the depot"), std::string::npos) << refusal(s);
  // The same ring with a gap in the east wall wider than the clearance twice over: reachable.
  s.noFlyZones[3] = box(212, -20, 220, -11, "east");
  s.noFlyZones.push_back(box(212, 11, 220, 20, "east 2"));
  EXPECT_EQ(refusal(s), "");
}

TEST(NoFlyZones, ALegRoundAWallIsPricedByItsPathAndTheVerifierChecksTheWaypoints) {
  // No clearance: the path round the box is exactly through its corners (100 ± 10, ±50).
  const Scenario s = walled(0.0);
  ASSERT_EQ(refusal(s), "");
  const ProblemData problem(s);
  const double leg = std::hypot(90, 50) + 20 + std::hypot(90, 50);
  EXPECT_NEAR(problem.distanceToDepot(0), leg, 1e-9);
  Plan plan;
  plan.routes = {Route{{0}}};
  const PlanReport report = evaluatePlan(problem, plan);
  EXPECT_NEAR(report.totalDistanceM, 2 * leg, 1e-9);
  ASSERT_EQ(report.routes[0].via.size(), 2u);
  EXPECT_EQ(report.routes[0].via[0].size(), 2u);
  EXPECT_TRUE(verifyPlan(s, report).ok());
  EXPECT_TRUE(verifyPlan(s, plan).ok());
  // Through the file and back.
  const PlanReport read = io::readPlanJson(io::writePlanJson(s, report), "plan.json", s);
  EXPECT_EQ(read.routes[0].via, report.routes[0].via);
  EXPECT_TRUE(verifyPlan(s, read).ok());

  // The same figures with the waypoints left out: the straight legs cross the tower.
  PlanReport straight = report;
  straight.routes[0].via.clear();
  const Verification crossing = verifyPlan(s, straight);
  EXPECT_TRUE(mentions(crossing, "through no-fly zone \"tower\"")) << crossing.violations.front();
  EXPECT_TRUE(mentions(crossing, "distance_m is stated as"));
  // A waypoint moved into the tower, and one that lengthens the leg without saying so.
  PlanReport inside = report;
  inside.routes[0].via[0][0] = {100, 0};
  EXPECT_TRUE(mentions(verifyPlan(s, inside), "through no-fly zone"));
  PlanReport longer = report;
  longer.routes[0].via[1].insert(longer.routes[0].via[1].begin(), Point{150, 80});
  const Verification unstated = verifyPlan(s, longer);
  EXPECT_FALSE(mentions(unstated, "through no-fly zone"));
  EXPECT_TRUE(mentions(unstated, "distance_m is stated as"));
  // Waypoints stated for a field without zones: its straight figures would not be what is flown.
  Scenario open = s;
  open.noFlyZones.clear();
  EXPECT_TRUE(mentions(verifyPlan(open, report), "states detour waypoints, but the scenario has no no-fly zones"));
  // A clearance the leg along the tower's wall would break.
  Scenario tighter = s;
  tighter.clearanceM = 1.0;
  EXPECT_TRUE(mentions(verifyPlan(tighter, report), "within its clearance of 1 m"));
}

TEST(NoFlyZones, AGeodeticScenarioWithZonesRoundTripsThroughItsFile) {
  Scenario s = walled(5.0);
  const std::string text = io::writeScenarioJson(s);
  EXPECT_NE(text.find("\"no_fly_zones\""), std::string::npos);
  EXPECT_EQ(io::readScenarioJson(text, "field.json"), s);
  const std::string geodetic = R"({"format": "autowpt-scenario", "version": 1, "depot": {"lat": 28.185, "lon": 112.936},
    "uav": {"speed_mps": 10.0, "altitude_m": 20.0, "flight_power_w": 250.0, "hover_power_w": 194.94, "wpt_power_w": 0.5,
            "collect_power_w": 0.5, "battery_mah": 5700.0, "battery_voltage_v": 22.8, "storage_mb": 500.0},
    "radio": {"bandwidth_hz": 2000000.0, "noise_dbm": -110.0, "ref_gain_db": -30.0, "eh_efficiency": 0.5},
    "iotds": [{"id": "d1", "lat": 28.185, "lon": 112.940, "data_mb": 20}],
    "clearance_m": 10,
    "no_fly_zones": [{"name": "school", "polygon": [{"lat": 28.184, "lon": 112.938}, {"lat": 28.184, "lon": 112.9385},
                                                     {"lat": 28.186, "lon": 112.9385}, {"lat": 28.186, "lon": 112.938}]}]})";
  const Scenario g = io::readScenarioJson(geodetic, "geo.json");
  ASSERT_EQ(g.noFlyZones.size(), 1u);
  EXPECT_EQ(g.noFlyZones[0].geo.size(), 1u);
  EXPECT_GT(g.noFlyZones[0].outer[0].x, 150.0);  // about 196 m east of the depot
  EXPECT_EQ(io::readScenarioJson(io::writeScenarioJson(g), "geo.json"), g);
  const ProblemData problem(g);
  EXPECT_GT(problem.distanceToDepot(0), g.distance(g.depot, g.iotds[0].position) + 1.0);  // the school is in the way
  try {
    io::readScenarioJson(std::string(geodetic).replace(geodetic.find("\"lat\": 28.184"), 13, "\"lat\": 98.184"), "geo.json");
    ADD_FAILURE() << "a latitude of 98 was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_fly_zones[0].polygon[0].lat"), std::string::npos) << e.what();
  }
}

// --- property test -------------------------------------------------------------------------

/// propertyScenario(index) with 1–5 random zones: star polygons (concave), squares with a square
/// hole, pairs of boxes sharing an edge or a corner, overlapping ones; a clearance of 0 or up to
/// 2 % of the area's side; IoTDs inside or within the clearance dropped. Empty when the depot
/// ends up inside (the caller draws the next).
std::optional<Scenario> zonedScenario(std::size_t index) {
  Scenario s = testing::propertyScenario(index, 20261224);
  Rng rng(777 + index);
  const double side = s.area->widthM, height = s.area->heightM;
  s.clearanceM = rng.uniform() < 0.3 ? 0.0 : rng.uniform(0.0, 0.02) * side;
  const std::size_t zones = 1 + rng.below(5);
  for (std::size_t z = 0; z < zones; ++z) {
    const Point c{rng.uniform(0.0, side), rng.uniform(0.0, height)};
    const double r = rng.uniform(0.03, 0.15) * side;
    NoFlyZone zone;
    zone.name = "zone " + std::to_string(z);
    switch (rng.below(3)) {
      case 0: {  // a star: corners at increasing angles, radii drawn (concave)
        const std::size_t corners = 3 + rng.below(10);
        for (std::size_t k = 0; k < corners; ++k) {
          const double angle = 2.0 * M_PI * (static_cast<double>(k) + rng.uniform(0.0, 0.8)) / static_cast<double>(corners);
          const double radius = r * rng.uniform(0.3, 1.0);
          zone.outer.push_back({c.x + radius * std::cos(angle), c.y + radius * std::sin(angle)});
        }
        break;
      }
      case 1:  // a square with a square courtyard
        zone.outer = {{c.x - r, c.y - r}, {c.x + r, c.y - r}, {c.x + r, c.y + r}, {c.x - r, c.y + r}};
        zone.holes = {{{c.x - r / 2, c.y - r / 2}, {c.x + r / 2, c.y - r / 2}, {c.x + r / 2, c.y + r / 2}, {c.x - r / 2, c.y + r / 2}}};
        break;
      default: {  // two boxes touching along an edge (or at a corner), the second a zone of its own
        zone = box(c.x - r, c.y - r, c.x, c.y, zone.name);
        const double shift = rng.uniform() < 0.5 ? 0.0 : r;  // r: they share only the corner (c.x, c.y)
        s.noFlyZones.push_back(box(c.x, c.y - r + shift, c.x + r, c.y + shift, zone.name + "b"));
        break;
      }
    }
    s.noFlyZones.push_back(std::move(zone));
  }
  for (const NoFlyZone& zone : s.noFlyZones)
    if (geometry::distanceToZone(s.depot, zone) <= s.clearanceM) return std::nullopt;
  std::vector<Iotd> kept;
  for (const Iotd& d : s.iotds) {
    bool clear = true;
    for (const NoFlyZone& zone : s.noFlyZones) clear = clear && geometry::distanceToZone(d.position, zone) > s.clearanceM;
    if (clear) kept.push_back(d);
  }
  s.iotds = kept;
  return s;
}

TEST(NoFlyZones, EveryClassicalPlannerFliesRoundRandomZonesAndEveryPlanVerifies) {
  constexpr std::size_t kValid = 150;
  std::size_t index = 0, planned = 0, detours = 0, refused = 0;
  std::map<std::string, int> refusals;
  for (; planned < kValid; ++index) {
    ASSERT_LT(index, 40 * kValid) << "too few drawn scenarios pass validation";
    const std::optional<Scenario> drawn = zonedScenario(index);
    if (!drawn) continue;
    const Scenario& s = *drawn;
    try {
      validateScenario(s, s.name);
    } catch (const InputError& e) {
      ++refused;
      const std::string what = e.what();
      ++refusals[what.find("no_fly_zones") != std::string::npos ? "zone shape" : what.find("reached") != std::string::npos ? "walled in" : "other"];
      continue;
    }
    ++planned;
    if (const char* dump = std::getenv("PROPERTY_DUMP"); dump && std::to_string(index) == dump) {
      std::cout << io::writeScenarioJson(s);
      return;
    }
    EXPECT_EQ(io::readScenarioJson(io::writeScenarioJson(s), s.name), s) << s.name;
    const ProblemData problem(s);
    for (const char* solver : {"nearest", "savings", "auto"})
      for (const bool improve : {false, true}) {
        if (std::string(solver) == "auto" && !improve) continue;
        planning::PlanRequest request;
        request.solver = solver;
        request.options.seed = index;
        if (improve) request.improveIterations = 30;
        const std::string what = s.name + " " + solver + (improve ? " improved" : "");
        if (std::getenv("PROPERTY_TRACE")) std::cerr << "zoned " << index << " " << what << "\n";
        Plan plan;
        ASSERT_NO_THROW(plan = planning::planProblem(problem, request)) << what;
        const PlanReport report = evaluatePlan(problem, plan);
        const Verification fromFile = verifyPlan(s, io::readPlanJson(io::writePlanJson(s, report), "plan.json", s));
        ASSERT_TRUE(fromFile.ok()) << what << ": " << fromFile.violations.front();
        const Verification bare = verifyPlan(s, plan);
        ASSERT_TRUE(bare.ok()) << what << ": " << bare.violations.front();
        for (const RouteReport& route : report.routes)
          for (const auto& leg : route.via) detours += leg.empty() ? 0 : 1;
      }
  }
  // The zones were in the way often enough for the test to mean something.
  EXPECT_GT(detours, 200u);
  std::cout << "planned " << planned << " of " << index << " drawn (" << refused << " refused: ";
  for (const auto& [why, count] : refusals) std::cout << why << " " << count << " ";
  std::cout << "), " << detours << " detouring legs\n";
}

}  // namespace
}  // namespace autowpt
