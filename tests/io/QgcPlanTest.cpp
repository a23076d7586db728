#include "io/QgcPlan.h"

#include <gtest/gtest.h>

#include "TestScenarios.h"
#include "system/Geodesy.h"
#include "system/InputError.h"

namespace autowpt {
namespace {

using testing::iotd;
using testing::paperScenario;

TEST(QgcPlan, PlacesAPlanarScenarioWithItsDepotAtTheOrigin) {
  Scenario s = paperScenario({iotd("a", 300, 400, 1), iotd("b", -1000, 250, 1)});
  s.depot = {100, 100};
  const GeoPoint origin{-33.86, 151.21};
  const io::MissionGeometry g = io::missionGeometry(s, origin);
  EXPECT_EQ(g.depot, origin);
  const Point a = geodesy::toLocal(g.iotds[0], origin), b = geodesy::toLocal(g.iotds[1], origin);
  EXPECT_NEAR(a.x, 200, 1e-3);
  EXPECT_NEAR(a.y, 300, 1e-3);
  EXPECT_NEAR(b.x, -1100, 1e-3);
  EXPECT_NEAR(b.y, 150, 1e-3);
}

TEST(QgcPlan, LongitudesStayWithinTheirRangeAcrossTheAntimeridian) {
  const Scenario s = paperScenario({iotd("east", 5000, 0, 1)});
  const io::MissionGeometry g = io::missionGeometry(s, GeoPoint{0.0, 179.99});
  EXPECT_LT(g.iotds[0].lonDeg, -179.9);
  EXPECT_GT(g.iotds[0].lonDeg, -180.0);
}

TEST(QgcPlan, RefusesPositionsALocalFrameCannotHoldAndMissingOrContradictoryOrigins) {
  const Scenario far = paperScenario({iotd("far", 9e6, 0, 1)});
  EXPECT_THROW(io::missionGeometry(far, GeoPoint{10, 10}), InputError);
  const Scenario nearPole = paperScenario({iotd("a", 100, 0, 1)});
  EXPECT_THROW(io::missionGeometry(nearPole, GeoPoint{90, 0}), InputError);
  EXPECT_THROW(io::missionGeometry(nearPole, std::nullopt), InputError);
  Scenario geodetic = nearPole;
  geodetic.depotGeo = GeoPoint{1, 1};
  EXPECT_THROW(io::missionGeometry(geodetic, GeoPoint{1, 1}), InputError);
}

TEST(QgcPlan, ParsesLatLonAndRefusesAnythingElse) {
  EXPECT_EQ(io::parseLatLon("28.18,112.94", "--origin"), (GeoPoint{28.18, 112.94}));
  EXPECT_EQ(io::parseLatLon("-90,-180", "--origin"), (GeoPoint{-90, -180}));
  for (const char* bad : {"", "28.18", "1,2,3", "x,1", "1,", "nan,1", "1,inf", "90.5,0", "0,181", "1 ,2x"})
    EXPECT_THROW(io::parseLatLon(bad, "--origin"), InputError) << bad;
}

}  // namespace
}  // namespace autowpt
