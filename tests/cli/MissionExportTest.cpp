// plan --qgc: the QGroundControl missions read back and checked waypoint by waypoint against
// the plan file and the scenario (positions mapped back to the scenario frame, hold times,
// altitude, speed), for a planar scenario placed with --origin and a geodetic one.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "cli/RunCli.h"
#include "system/Geodesy.h"

namespace autowpt::testing {
namespace {

using nlohmann::json;

/// Every mission file of `folder` against the plan and the scenario's IoTD positions (east,
/// north of the depot, metres), with `origin` the depot's WGS84 position.
void expectMissionsFlyThePlan(const std::string& folder, const json& scenario, const json& plan,
                              const std::map<std::string, Point>& fromDepot, GeoPoint origin, Point depotLocal = {0, 0}) {
  const double altitude = scenario["uav"]["altitude_m"], speed = scenario["uav"]["speed_mps"];
  for (const json& route : plan["routes"]) {
    const std::string file = folder + "/uav-" + std::to_string(route["uav"].get<int>()) + ".plan";
    ASSERT_TRUE(std::filesystem::is_regular_file(file)) << file;
    const json mission = json::parse(slurp(file));
    EXPECT_EQ(mission["fileType"], "Plan");
    EXPECT_EQ(mission["version"], 1);
    EXPECT_EQ(mission["mission"]["version"], 2);
    EXPECT_EQ(mission["mission"]["firmwareType"], 12);
    EXPECT_EQ(mission["mission"]["vehicleType"], 2);
    EXPECT_DOUBLE_EQ(mission["mission"]["cruiseSpeed"].get<double>(), speed);
    const json& home = mission["mission"]["plannedHomePosition"];
    EXPECT_NEAR(home[0].get<double>(), origin.latDeg, 1e-12);
    EXPECT_NEAR(home[1].get<double>(), origin.lonDeg, 1e-12);
    const json& items = mission["mission"]["items"];
    const json& stops = route["stops"];
    // takeoff, speed, one waypoint per stop (after its leg's detour waypoints), the way home's
    // detour, return to launch
    std::size_t detours = route.contains("return_via") ? route["return_via"].size() : 0;
    for (const json& stop : stops) detours += stop.contains("via") ? stop["via"].size() : 0;
    ASSERT_EQ(items.size(), stops.size() + detours + 3) << file;
    for (std::size_t k = 0; k < items.size(); ++k) {
      EXPECT_EQ(items[k]["type"], "SimpleItem");
      EXPECT_EQ(items[k]["doJumpId"], k + 1);
      EXPECT_EQ(items[k]["params"].size(), 7u);
    }
    EXPECT_EQ(items[0]["command"], 22);
    EXPECT_DOUBLE_EQ(items[0]["params"][6].get<double>(), altitude);
    EXPECT_EQ(items[1]["command"], 178);
    EXPECT_DOUBLE_EQ(items[1]["params"][1].get<double>(), speed);
    EXPECT_EQ(items.back()["command"], 20);
    // A detour's waypoint: no hold, at the stated position (the scenario frame is east/north of
    // the depot for these scenarios).
    std::size_t item = 2;
    auto expectDetour = [&](const json& via) {
      for (const json& p : via) {
        const json& waypoint = items[item++];
        EXPECT_EQ(waypoint["command"], 16);
        EXPECT_EQ(waypoint["params"][0].get<double>(), 0.0);
        const Point at = geodesy::toLocal({waypoint["params"][4].get<double>(), waypoint["params"][5].get<double>()}, origin);
        EXPECT_NEAR(at.x, p[0].get<double>() - depotLocal.x, 0.01);
        EXPECT_NEAR(at.y, p[1].get<double>() - depotLocal.y, 0.01);
      }
    };
    for (std::size_t s = 0; s < stops.size(); ++s) {
      if (stops[s].contains("via")) expectDetour(stops[s]["via"]);
      const json& waypoint = items[item++];
      const json& stop = stops[s];
      EXPECT_EQ(waypoint["command"], 16);
      EXPECT_EQ(waypoint["frame"], 3);  // altitude relative to home
      EXPECT_DOUBLE_EQ(waypoint["params"][6].get<double>(), altitude);
      EXPECT_DOUBLE_EQ(waypoint["Altitude"].get<double>(), altitude);
      EXPECT_NEAR(waypoint["params"][0].get<double>(), stop["t_wpt_s"].get<double>() + stop["t_collect_s"].get<double>(), 1e-9);
      const Point at = geodesy::toLocal({waypoint["params"][4].get<double>(), waypoint["params"][5].get<double>()}, origin);
      const Point want = fromDepot.at(stop["id"].get<std::string>());
      EXPECT_NEAR(at.x, want.x, 0.01) << stop["id"];
      EXPECT_NEAR(at.y, want.y, 0.01) << stop["id"];
    }
    if (route.contains("return_via")) expectDetour(route["return_via"]);
    EXPECT_EQ(item + 1, items.size());
  }
}

TEST(MissionExport, PlanarScenarioPlacedAtTheOriginFliesEveryStopOfThePlan) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json"), planFile = dir.file("p.json"), folder = dir.file("missions");
  ASSERT_EQ(runCli({"generate", "--n", "60", "--seed", "5", "--set", "uav.battery_mah=1500", "-o", scenarioFile}).exitCode, 0);
  const CliResult r = runCli({"plan", scenarioFile, "--solver", "savings", "-o", planFile, "--qgc", folder, "--origin", "28.18,112.94"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json scenario = json::parse(slurp(scenarioFile)), plan = json::parse(slurp(planFile));
  ASSERT_GE(plan["routes"].size(), 2u);
  std::map<std::string, Point> fromDepot;
  const double depotX = scenario["depot"]["x_m"], depotY = scenario["depot"]["y_m"];
  for (const json& d : scenario["iotds"]) fromDepot[d["id"]] = {d["x_m"].get<double>() - depotX, d["y_m"].get<double>() - depotY};
  expectMissionsFlyThePlan(folder, scenario, plan, fromDepot, {28.18, 112.94});
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(folder)) ++files;
  EXPECT_EQ(files, plan["routes"].size());
}

TEST(MissionExport, GeodeticScenarioUsesItsOwnCoordinates) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("f.json"), planFile = dir.file("p.json"), folder = dir.file("q");
  ASSERT_EQ(runCli({"generate", "--preset", "field", "--n", "30", "-o", scenarioFile}).exitCode, 0);
  ASSERT_EQ(runCli({"plan", scenarioFile, "--solver", "savings", "-o", planFile, "--qgc", folder}).exitCode, 0);
  const json scenario = json::parse(slurp(scenarioFile)), plan = json::parse(slurp(planFile));
  const GeoPoint depot{scenario["depot"]["lat"], scenario["depot"]["lon"]};
  std::map<std::string, Point> fromDepot;
  for (const json& d : scenario["iotds"]) fromDepot[d["id"]] = geodesy::toLocal({d["lat"], d["lon"]}, depot);
  expectMissionsFlyThePlan(folder, scenario, plan, fromDepot, depot);
  // A geodetic scenario places itself: --origin would contradict it.
  const CliResult both = runCli({"plan", scenarioFile, "--solver", "savings", "-o", planFile, "--qgc", folder, "--origin", "1,2"});
  EXPECT_EQ(both.exitCode, 2);
  EXPECT_NE(both.err.find("--origin"), std::string::npos) << both.err;
}

TEST(MissionExport, AFieldWithNoFlyZonesFliesItsDetoursAndFencesEveryZone) {
  const ScratchDir dir;
  const std::string field = std::string(AUTOWPT_SOURCE_DIR) + "/examples/field-zones.geojson";
  const std::string planFile = dir.file("p.json"), folder = dir.file("q"), routes = dir.file("r.geojson");
  const CliResult r = runCli({"plan", field, "--solver", "savings", "-o", planFile, "--qgc", folder, "--geojson", routes});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json geo = json::parse(slurp(field)), plan = json::parse(slurp(planFile));
  GeoPoint depot;
  std::map<std::string, Point> fromDepot;
  std::vector<json> zones;
  for (const json& f : geo["features"]) {
    if (f["geometry"]["type"] == "Polygon") {
      zones.push_back(f);
      continue;
    }
    if (f["properties"].value("depot", false)) depot = {f["geometry"]["coordinates"][1], f["geometry"]["coordinates"][0]};
  }
  for (const json& f : geo["features"])
    if (f["geometry"]["type"] == "Point" && !f["properties"].value("depot", false))
      fromDepot[f["properties"]["id"]] = geodesy::toLocal({f["geometry"]["coordinates"][1], f["geometry"]["coordinates"][0]}, depot);
  ASSERT_EQ(zones.size(), 5u);
  // The field's zones are in the way: some leg detours.
  std::size_t detours = 0;
  for (const json& route : plan["routes"]) {
    detours += route.contains("return_via") ? 1 : 0;
    for (const json& stop : route["stops"]) detours += stop.contains("via") ? 1 : 0;
  }
  EXPECT_GT(detours, 0u);
  expectMissionsFlyThePlan(folder, geo, plan, fromDepot, depot);
  // Every mission fences every zone out, corner for corner (QGC: [lat, lon], no closing corner).
  for (const json& route : plan["routes"]) {
    const json mission = json::parse(slurp(folder + "/uav-" + std::to_string(route["uav"].get<int>()) + ".plan"));
    const json& polygons = mission["geoFence"]["polygons"];
    ASSERT_EQ(polygons.size(), zones.size());
    EXPECT_EQ(mission["geoFence"]["version"], 2);
    for (std::size_t z = 0; z < zones.size(); ++z) {
      EXPECT_EQ(polygons[z]["inclusion"], false);
      EXPECT_EQ(polygons[z]["version"], 1);
      const json& ring = zones[z]["geometry"]["coordinates"][0];
      ASSERT_EQ(polygons[z]["polygon"].size(), ring.size() - 1);
      for (std::size_t k = 0; k + 1 < ring.size(); ++k) {
        EXPECT_DOUBLE_EQ(polygons[z]["polygon"][k][0].get<double>(), ring[k][1].get<double>());
        EXPECT_DOUBLE_EQ(polygons[z]["polygon"][k][1].get<double>(), ring[k][0].get<double>());
      }
    }
  }
  // The routes' GeoJSON carries the detours and the zones.
  const json lines = json::parse(slurp(routes));
  std::size_t polygonFeatures = 0, points = 0, stops = 0;
  for (const json& f : lines["features"]) {
    if (f["geometry"]["type"] == "Polygon") {
      ++polygonFeatures;
      EXPECT_EQ(f["properties"]["no_fly"], true);
    } else {
      points += f["geometry"]["coordinates"].size();
    }
  }
  for (const json& route : plan["routes"]) stops += route["stops"].size() + 2;
  EXPECT_EQ(polygonFeatures, zones.size());
  EXPECT_EQ(points, stops + [&] {
    std::size_t n = 0;
    for (const json& route : plan["routes"]) {
      n += route.contains("return_via") ? route["return_via"].size() : 0;
      for (const json& stop : route["stops"]) n += stop.contains("via") ? stop["via"].size() : 0;
    }
    return n;
  }());
  // And the plan verifies; with its waypoints removed it does not.
  EXPECT_EQ(runCli({"verify", field, planFile}).exitCode, 0);
  json straight = plan;
  for (json& route : straight["routes"]) {
    route.erase("return_via");
    for (json& stop : route["stops"]) stop.erase("via");
  }
  std::ofstream(dir.file("straight.json")) << straight.dump();
  const CliResult crossing = runCli({"verify", field, dir.file("straight.json")});
  EXPECT_EQ(crossing.exitCode, 1);
  EXPECT_NE((crossing.out + crossing.err).find("through no-fly zone"), std::string::npos) << crossing.out << crossing.err;
}

TEST(MissionExport, RefusesBeforePlanningWithoutAPlaceAndRemovesOnlyStaleMissions) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json"), planFile = dir.file("p.json"), folder = dir.file("q");
  ASSERT_EQ(runCli({"generate", "--n", "30", "--seed", "8", "-o", scenarioFile}).exitCode, 0);
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {"--qgc", folder},                                 // planar: where is the depot?
           {"--qgc", folder, "--origin", "91,10"},            // no such latitude
           {"--qgc", folder, "--origin", "10"},               // not LAT,LON
           {"--qgc", dir.file("no/such/folder"), "--origin", "10,10"},
           {"--origin", "10,10"}}) {                          // --origin alone means nothing
    std::vector<std::string> args{"plan", scenarioFile, "--solver", "savings", "-o", planFile};
    args.insert(args.end(), bad.begin(), bad.end());
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << bad[1];
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(planFile)) << "an output was written before the refusal: " << bad[1];
  }
  // Missions left from an earlier, bigger plan go; other files in the folder stay.
  std::filesystem::create_directory(folder);
  for (const char* name : {"uav-1.plan", "uav-7.plan", "uav-8.plan", "notes.txt"}) std::ofstream(folder + "/" + name) << "old";
  const CliResult r = runCli({"plan", scenarioFile, "--solver", "savings", "-o", planFile, "--qgc", folder, "--origin", "10,10"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::size_t uavs = json::parse(slurp(planFile))["routes"].size();
  ASSERT_LT(uavs, 7u);
  EXPECT_NE(slurp(folder + "/uav-1.plan"), "old");
  EXPECT_FALSE(std::filesystem::exists(folder + "/uav-7.plan"));
  EXPECT_FALSE(std::filesystem::exists(folder + "/uav-8.plan"));
  EXPECT_EQ(slurp(folder + "/notes.txt"), "old");
}

TEST(MissionExport, NeverRemovesOrOverwritesAnInputThatLooksLikeAMission) {
  const ScratchDir dir;
  const std::string folder = dir.file("q"), planFile = dir.file("p.json");
  std::filesystem::create_directory(folder);
  // The scenario itself is named like a mission of a bigger plan (9 UAVs): the clean-up of
  // stale missions would remove it, so the command is refused before anything is written.
  const std::string scenarioFile = folder + "/uav-9.plan";
  ASSERT_EQ(runCli({"generate", "--n", "30", "--seed", "8", "-o", scenarioFile}).exitCode, 0);
  const std::string before = slurp(scenarioFile);
  const CliResult r = runCli({"plan", scenarioFile, "--solver", "nearest", "--qgc", folder, "--origin", "28,112", "-o", planFile});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("uav-9.plan"), std::string::npos) << r.err;
  ASSERT_TRUE(std::filesystem::exists(scenarioFile));
  EXPECT_EQ(slurp(scenarioFile), before);
  EXPECT_FALSE(std::filesystem::exists(planFile));
  // -o onto a mission file the export would remove is refused the same way.
  const std::string other = dir.file("s.json");
  ASSERT_EQ(runCli({"generate", "--n", "30", "--seed", "8", "-o", other}).exitCode, 0);
  const CliResult o = runCli({"plan", other, "--solver", "nearest", "--qgc", folder, "--origin", "28,112", "-o", scenarioFile});
  EXPECT_EQ(o.exitCode, 2) << o.err;
  EXPECT_EQ(slurp(scenarioFile), before);
}

}  // namespace
}  // namespace autowpt::testing
