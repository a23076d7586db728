#include "io/GeoJson.h"

#include <gtest/gtest.h>

#include "generate/Presets.h"
#include "io/JsonFields.h"
#include "io/ScenarioLoader.h"
#include "system/InputError.h"

namespace autowpt {
namespace {

constexpr const char* kField = R"({"type": "FeatureCollection", "name": "yuelu-test",
  "features": [
    {"type": "Feature", "geometry": {"type": "Point", "coordinates": [112.936, 28.185]},
     "properties": {"depot": true, "label": "radio tower"}},
    {"type": "Feature", "geometry": {"type": "Point", "coordinates": [112.936, 28.186]},
     "properties": {"id": "aq-1", "data_mb": 12.5}},
    {"type": "Feature", "id": 7, "geometry": {"type": "Point", "coordinates": [112.937, 28.185]},
     "properties": {"data_mb": 30}}
  ]})";

TEST(GeoJson, ReadsPointsWithTheFieldPresetUav) {
  const Scenario s = io::parseScenario(kField, "field.geojson");
  EXPECT_EQ(s.name, "yuelu-test");
  ASSERT_EQ(s.iotds.size(), 2u);
  EXPECT_EQ(s.iotds[0].id, "aq-1");
  EXPECT_EQ(s.iotds[1].id, "7");  // the feature id where no id property is given
  EXPECT_NEAR(s.iotds[0].position.y, 110.80, 0.05);
  EXPECT_NEAR(s.iotds[1].position.x, 98.21, 0.1);
  EXPECT_EQ(s.uav, generate::fieldPreset().uav);
}

TEST(GeoJson, IsRecognisedByContentToo) {
  EXPECT_EQ(io::parseScenario(kField, "field.json").iotds.size(), 2u);
}

TEST(GeoJson, RequiresExactlyOneDepot) {
  std::string noDepot = kField;
  noDepot.replace(noDepot.find("\"depot\": true"), 13, "\"depot\": false");
  EXPECT_THROW(io::parseScenario(noDepot, "f.geojson"), InputError);
}

TEST(GeoJson, WritesPlansAsLineStrings) {
  const Scenario s = io::parseScenario(kField, "field.geojson");
  const ProblemData problem(s);
  Plan plan;
  plan.routes = {Route{{0, 1}}};
  const std::string text = io::writePlanGeoJson(s, evaluatePlan(problem, plan));
  const io::Json j = io::Json::parse(text);
  ASSERT_EQ(j["features"].size(), 1u);
  const auto& coordinates = j["features"][0]["geometry"]["coordinates"];
  EXPECT_EQ(j["features"][0]["geometry"]["type"], "LineString");
  ASSERT_EQ(coordinates.size(), 4u);  // depot, two IoTDs, depot
  EXPECT_DOUBLE_EQ(coordinates[1][1].get<double>(), 28.186);
  EXPECT_EQ(coordinates[0], coordinates[3]);
}

}  // namespace
}  // namespace autowpt
