#include "io/Cvrplib.h"

#include <gtest/gtest.h>

#include "io/ScenarioLoader.h"
#include "system/InputError.h"
#include "system/Plan.h"

namespace autowpt {
namespace {

constexpr const char* kSmall = R"(NAME : tiny-n4
COMMENT : hand-made
TYPE : CVRP
DIMENSION : 4
EDGE_WEIGHT_TYPE : EUC_2D
CAPACITY : 10
NODE_COORD_SECTION
 1 0 0
 2 3 4
 3 1 1
 4 10 0
DEMAND_SECTION
1 0
2 4
3 5
4 6
DEPOT_SECTION
 1
 -1
EOF
)";

TEST(Cvrplib, ReadsCustomersAsIotdsWithRoundedDistances) {
  const Scenario s = io::parseScenario(kSmall, "tiny.vrp");
  EXPECT_EQ(s.name, "tiny-n4");
  ASSERT_EQ(s.iotds.size(), 3u);
  EXPECT_EQ(s.iotds[0].id, "2");
  EXPECT_DOUBLE_EQ(s.iotds[1].dataMb, 5.0);
  EXPECT_DOUBLE_EQ(s.uav.storageMb, 10.0);
  EXPECT_FALSE(s.uav.hasBatteryLimit());
  // CVRPLIB EUC_2D: nint(√2) = 1, nint(5) = 5, nint(√(9²+1²)=9.06) = 9.
  EXPECT_EQ(s.distance(s.depot, s.iotds[1].position), 1.0);
  EXPECT_EQ(s.distance(s.depot, s.iotds[0].position), 5.0);
  const ProblemData problem(s);
  EXPECT_EQ(routeDistance(problem, {1, 2}), 1.0 + 9.0 + 10.0);
}

TEST(Cvrplib, IsRecognisedByItsHeader) {
  EXPECT_EQ(io::parseScenario(kSmall, "tiny.txt").iotds.size(), 3u);
}

std::string errorOf(const std::string& text) {
  try {
    io::parseScenario(text, "bad.vrp");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Cvrplib, ReportsAWrongDimension) {
  std::string text = kSmall;
  text.replace(text.find("DIMENSION : 4"), 13, "DIMENSION : 5");
  EXPECT_NE(errorOf(text).find("bad.vrp: DIMENSION"), std::string::npos) << errorOf(text);
}

TEST(Cvrplib, ReportsAMissingSection) {
  std::string text = kSmall;
  text.erase(text.find("DEMAND_SECTION"), text.find("DEPOT_SECTION") - text.find("DEMAND_SECTION"));
  EXPECT_NE(errorOf(text).find("bad.vrp: DEMAND_SECTION"), std::string::npos) << errorOf(text);
}

TEST(Cvrplib, ReportsAnUnsupportedWeightType) {
  std::string text = kSmall;
  text.replace(text.find("EUC_2D"), 6, "GEO");
  EXPECT_NE(errorOf(text).find("EDGE_WEIGHT_TYPE"), std::string::npos);
}

}  // namespace
}  // namespace autowpt
