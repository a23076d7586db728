#include "generate/Generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "heuristics/NearestNeighbour.h"
#include "io/FileText.h"
#include "io/ScenarioJson.h"
#include "system/InputError.h"
#include "system/Plan.h"

namespace autowpt {
namespace {

TEST(Generator, GivesTheSameFileForTheSameSeed) {
  const auto settings = generate::paperPreset();
  EXPECT_EQ(io::writeScenarioJson(generate::generateScenario(settings, 42)),
            io::writeScenarioJson(generate::generateScenario(settings, 42)));
  EXPECT_NE(io::writeScenarioJson(generate::generateScenario(settings, 42)),
            io::writeScenarioJson(generate::generateScenario(settings, 43)));
}

TEST(Generator, ReproducesTheShippedExamplesByteForByte) {
  EXPECT_EQ(io::readTextFile(AUTOWPT_TEST_DATA "/../../examples/paper-500.json"),
            io::writeScenarioJson(generate::generateScenario(generate::paperPreset(), 1)));
  EXPECT_EQ(io::readTextFile(AUTOWPT_TEST_DATA "/../../examples/field-125.json"),
            io::writeScenarioJson(generate::generateScenario(generate::fieldPreset(), 1)));
}

TEST(Generator, DrawsThePaperPresetAsSpecified) {
  const Scenario s = generate::generateScenario(generate::paperPreset(), 1);
  EXPECT_EQ(s.name, "paper-500-s1");
  ASSERT_EQ(s.iotds.size(), 500u);
  double totalMb = 0.0;
  for (const Iotd& i : s.iotds) {
    EXPECT_GE(i.dataMb, 0.2);
    EXPECT_LE(i.dataMb, 1.5);
    EXPECT_GE(i.position.x, 0.0);
    EXPECT_LE(i.position.x, 1000.0);
    EXPECT_GE(i.position.y, 0.0);
    EXPECT_LE(i.position.y, 1000.0);
    totalMb += i.dataMb;
  }
  // ≈ 500 · 0.85 MB = 425 MB: storage alone needs 3 UAVs of 150 MB (docs/system-model.md, "Presets").
  EXPECT_NEAR(totalMb, 425.0, 20.0);
  EXPECT_DOUBLE_EQ(s.uav.batteryJoules(), 58608.0);
}

TEST(Generator, DrawsASyntheticGeodeticFieldScenario) {
  const Scenario s = generate::generateScenario(generate::fieldPreset(), 1);
  EXPECT_EQ(s.name, "field-125-s1-synthetic");
  EXPECT_TRUE(s.isGeodetic());
  ASSERT_EQ(s.iotds.size(), 125u);
  for (const Iotd& i : s.iotds) {
    ASSERT_TRUE(i.geo.has_value());
    EXPECT_GE(i.position.x, -1500.5);
    EXPECT_LE(i.position.x, 1500.5);
    EXPECT_GE(i.position.y, -2600.5);
    EXPECT_LE(i.position.y, 1400.5);
    EXPECT_GE(i.dataMb, 10.0);
    EXPECT_LE(i.dataMb, 40.0);
  }
  EXPECT_NEAR(s.uav.hoverPowerW, 5700 * 22.8 * 3.6 / 2400.0, 1e-9);
  // About 7 UAVs fly, as in the paper's field case.
  const ProblemData problem(s);
  const auto routes = heuristics::solveNearestNeighbour(problem).routes.size();
  EXPECT_GE(routes, 7u);
  EXPECT_LE(routes, 9u);
}

TEST(Generator, AppliesOverrides) {
  auto settings = generate::paperPreset();
  generate::applyOverride(settings, "uav.battery_mah=1800");
  generate::applyOverride(settings, "n=12");
  generate::applyOverride(settings, "data_mb_max=0.5");
  const Scenario s = generate::generateScenario(settings, 1);
  EXPECT_EQ(s.uav.batteryMah, 1800.0);
  EXPECT_EQ(s.iotds.size(), 12u);
  for (const Iotd& i : s.iotds) EXPECT_LE(i.dataMb, 0.5);
}

TEST(Generator, RejectsUnknownOrMalformedOverrides) {
  auto settings = generate::paperPreset();
  EXPECT_THROW(generate::applyOverride(settings, "uav.colour=3"), InputError);
  EXPECT_THROW(generate::applyOverride(settings, "uav.battery_mah"), InputError);
  EXPECT_THROW(generate::applyOverride(settings, "uav.battery_mah=lots"), InputError);
  EXPECT_THROW(generate::applyOverride(settings, "n=2.5"), InputError);
  generate::applyOverride(settings, "uav.storage_mb=0");
  EXPECT_THROW(generate::generateScenario(settings, 1), InputError);
}

TEST(Generator, GeneratesAnEmptyScenario) {
  auto settings = generate::paperPreset();
  settings.n = 0;
  EXPECT_TRUE(generate::generateScenario(settings, 1).iotds.empty());
}

}  // namespace
}  // namespace autowpt

namespace autowpt {
namespace {

Scenario cvrpX(std::size_t n, std::uint64_t seed, const std::vector<std::string>& overrides) {
  generate::GeneratorSettings settings = generate::cvrpXPreset();
  settings.n = n;
  for (const std::string& o : overrides) generate::applyOverride(settings, o);
  return generate::generateScenario(settings, seed);
}

double meanNearestNeighbourM(const Scenario& s) {
  double sum = 0.0;
  for (std::size_t i = 0; i < s.iotds.size(); ++i) {
    double best = INFINITY;
    for (std::size_t j = 0; j < s.iotds.size(); ++j)
      if (j != i) best = std::min(best, std::hypot(s.iotds[i].position.x - s.iotds[j].position.x, s.iotds[i].position.y - s.iotds[j].position.y));
    sum += best;
  }
  return sum / static_cast<double>(s.iotds.size());
}

TEST(CvrpXGenerator, PlacesTheDepotAndTheCustomersAsTheClassSays) {
  EXPECT_EQ(cvrpX(50, 1, {"cvrp.depot=central"}).depot, (Point{500.0, 500.0}));
  EXPECT_EQ(cvrpX(50, 1, {"cvrp.depot=eccentric"}).depot, (Point{0.0, 0.0}));
  for (const std::string customers : {"random", "clustered", "random-clustered"}) {
    const Scenario s = cvrpX(300, 4, {"cvrp.customers=" + customers, "cvrp.depot=random"});
    EXPECT_EQ(s.distanceRule, DistanceRule::RoundedEuclidean);
    EXPECT_FALSE(s.uav.hasBatteryLimit());
    for (const Iotd& i : s.iotds) {  // the integer grid [0, 1000]²
      EXPECT_EQ(i.position.x, std::floor(i.position.x));
      EXPECT_TRUE(i.position.x >= 0 && i.position.x <= 1000 && i.position.y >= 0 && i.position.y <= 1000);
    }
  }
  // Clusters: customers closer to their nearest neighbour than uniform ones (≈ 29 m at N = 300;
  // 3–8 clusters, so the mean over seeds); half clustered lies between.
  double uniform = 0.0, clustered = 0.0, mixed = 0.0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    uniform += meanNearestNeighbourM(cvrpX(300, seed, {"cvrp.customers=random"})) / 6;
    clustered += meanNearestNeighbourM(cvrpX(300, seed, {"cvrp.customers=clustered"})) / 6;
    mixed += meanNearestNeighbourM(cvrpX(300, seed, {"cvrp.customers=random-clustered"})) / 6;
  }
  EXPECT_NEAR(uniform, 0.5 * 1000 / std::sqrt(300.0), 3.0);  // a Poisson field's mean nearest-neighbour distance
  EXPECT_LT(clustered, 0.75 * uniform);
  EXPECT_LT(clustered, mixed);
  EXPECT_LT(mixed, 0.97 * uniform);
}

TEST(CvrpXGenerator, DrawsTheDemandsOfEachKindAndTheCapacityOfTheRouteSize) {
  const std::vector<std::tuple<std::string, double, double>> ranges = {{"unitary", 1, 1},       {"small-wide", 1, 10},
                                                                       {"small-narrow", 5, 10}, {"large-wide", 1, 100},
                                                                       {"large-narrow", 50, 100}};
  for (const auto& [kind, lo, hi] : ranges) {
    const Scenario s = cvrpX(400, 9, {"cvrp.demand=" + kind, "cvrp.route_size=8"});
    double total = 0.0, low = INFINITY, high = 0.0;
    for (const Iotd& i : s.iotds) {
      EXPECT_EQ(i.dataMb, std::floor(i.dataMb)) << kind;
      total += i.dataMb, low = std::min(low, i.dataMb), high = std::max(high, i.dataMb);
    }
    EXPECT_EQ(low, lo) << kind;  // 400 draws reach both ends
    EXPECT_EQ(high, hi) << kind;
    // Capacity ⌈r·ΣD/N⌉: N·C/ΣD is r, up to the rounding up.
    EXPECT_EQ(s.uav.storageMb, std::ceil(8.0 * total / 400.0)) << kind;
  }
  const Scenario quadrant = cvrpX(400, 9, {"cvrp.demand=quadrant"});
  for (const Iotd& i : quadrant.iotds) {
    const bool odd = (i.position.x >= 500) == (i.position.y >= 500);
    EXPECT_TRUE(odd ? i.dataMb >= 51 && i.dataMb <= 100 : i.dataMb >= 1 && i.dataMb <= 50) << i.position.x << "," << i.position.y;
  }
  const Scenario many = cvrpX(1000, 9, {"cvrp.demand=many-small"});
  const auto small = std::count_if(many.iotds.begin(), many.iotds.end(), [](const Iotd& i) { return i.dataMb <= 10; });
  EXPECT_GT(small, 650);
  EXPECT_LT(small, 970);
  for (const Iotd& i : many.iotds) EXPECT_TRUE(i.dataMb <= 10 || i.dataMb >= 50);
  // The capacity always holds the largest demand, however short the routes.
  const Scenario shortRoutes = cvrpX(100, 3, {"cvrp.demand=large-narrow", "cvrp.route_size=1"});
  double largest = 0.0;
  for (const Iotd& i : shortRoutes.iotds) largest = std::max(largest, i.dataMb);
  EXPECT_EQ(shortRoutes.uav.storageMb, largest);
}

TEST(CvrpXGenerator, DrawsUnsetClassesFromTheSeedAndRepeatsItself) {
  std::set<std::string> depots, customers, demands;
  double routeSizes = 0.0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const Scenario s = cvrpX(20, seed, {});
    // The name says the class: cvrp-x-N-sS-depot_D-customers_C-demand_K-rR.
    auto between = [&](const std::string& from, const std::string& to) {
      const std::size_t at = s.name.find(from) + from.size();
      return s.name.substr(at, s.name.find(to, at) - at);
    };
    depots.insert(between("depot_", "-customers_"));
    customers.insert(between("customers_", "-demand_"));
    demands.insert(between("demand_", "-r"));
    const double r = std::stod(s.name.substr(s.name.rfind("-r") + 2));
    EXPECT_TRUE(r >= 3.0 && r <= 25.0) << s.name;
    routeSizes += r;
  }
  EXPECT_EQ(depots.size(), 3u);
  EXPECT_EQ(customers.size(), 3u);
  EXPECT_EQ(demands.size(), 7u);
  EXPECT_NEAR(routeSizes / 200, (3.0 + 6.0 + 25.0) / 3.0, 1.5);  // the triangular distribution's mean
  EXPECT_EQ(io::writeScenarioJson(cvrpX(150, 77, {})), io::writeScenarioJson(cvrpX(150, 77, {})));
  EXPECT_NE(io::writeScenarioJson(cvrpX(150, 77, {})), io::writeScenarioJson(cvrpX(150, 78, {})));
}

TEST(CvrpXGenerator, RefusesUnknownKindsAndClassKeysOfOtherPresets) {
  generate::GeneratorSettings settings = generate::cvrpXPreset();
  EXPECT_THROW(generate::applyOverride(settings, "cvrp.demand=tiny"), InputError);
  EXPECT_THROW(generate::applyOverride(settings, "cvrp.route_size=0"), InputError);
  generate::GeneratorSettings paper = generate::paperPreset();
  EXPECT_THROW(generate::applyOverride(paper, "cvrp.depot=central"), InputError);
  // A battery of its own makes it a UAV scenario again.
  generate::applyOverride(settings, "uav.battery_mah=2200");
  EXPECT_TRUE(generate::generateScenario(settings, 1).uav.hasBatteryLimit());
}

TEST(CvrpXGenerator, RefusesByNameTheKeysItsClassSettlesInsteadOfIgnoringThem) {
  // The class settles the grid, the depot, the demands and the capacity: these keys once
  // changed nothing, with exit 0. Each is refused naming itself; the UAV's own keys apply.
  for (const char* key : {"uav.storage_mb=5", "area.width_m=50", "area.height_m=50", "depot.x_m=3", "depot.y_m=3",
                          "data_mb_min=1", "data_mb_max=2"}) {
    generate::GeneratorSettings settings = generate::cvrpXPreset();
    try {
      generate::applyOverride(settings, key);
      ADD_FAILURE() << key << " was accepted";
    } catch (const InputError& e) {
      const std::string name = std::string(key).substr(0, std::string(key).find('='));
      EXPECT_NE(std::string(e.what()).find(name + ": is settled by the cvrp-x class"), std::string::npos) << e.what();
    }
  }
  generate::GeneratorSettings settings = generate::cvrpXPreset();
  generate::applyOverride(settings, "uav.speed_mps=7");
  EXPECT_EQ(generate::generateScenario(settings, 3).uav.speedMps, 7.0);
}

TEST(Generator, AKeyGivenTwiceIsRefusedAsADuplicateJsonKeyIs) {
  generate::GeneratorSettings settings = generate::paperPreset();
  EXPECT_THROW(generate::applyOverrides(settings, {"n=3", "uav.speed_mps=5", "n=5"}), InputError);
  try {
    generate::applyOverrides(settings, {"n=5"}, "--set", "--n");  // generate --n 3 --set n=5
    ADD_FAILURE() << "--n and --set n= were both taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--n"), std::string::npos) << e.what();
  }
  generate::GeneratorSettings fine = generate::paperPreset();
  generate::applyOverrides(fine, {"n=7", "uav.speed_mps=5"});
  EXPECT_EQ(fine.n, 7u);
  EXPECT_EQ(fine.uav.speedMps, 5.0);
  // One limit of N everywhere: --set n= as --n.
  EXPECT_NO_THROW(generate::applyOverride(fine, "n=1000000"));
  EXPECT_THROW(generate::applyOverride(fine, "n=1000001"), InputError);
}

}  // namespace
}  // namespace autowpt
