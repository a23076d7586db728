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

TEST(GeoJson, ARouteAcrossTheAntimeridianIsCutThere) {
  // Depot at 179.999° E, an IoTD at 179.9995° W (about 160 m east across the line).
  const std::string field = R"({"type": "FeatureCollection", "name": "dateline",
    "features": [
      {"type": "Feature", "geometry": {"type": "Point", "coordinates": [179.999, -16.5]}, "properties": {"depot": true}},
      {"type": "Feature", "geometry": {"type": "Point", "coordinates": [-179.9995, -16.5005]}, "properties": {"id": "e", "data_mb": 1}}
    ]})";
  const Scenario s = io::parseScenario(field, "dateline.geojson");
  const ProblemData problem(s);
  EXPECT_LT(problem.distanceToDepot(0), 200.0);  // the short way round
  Plan plan;
  plan.routes = {Route{{0}}};
  const io::Json j = io::Json::parse(io::writePlanGeoJson(s, evaluatePlan(problem, plan)));
  const auto& geometry = j["features"][0]["geometry"];
  ASSERT_EQ(geometry["type"], "MultiLineString");
  const auto& parts = geometry["coordinates"];
  ASSERT_EQ(parts.size(), 3u);  // out to the line, across to the IoTD and back, home from the line
  for (const auto& part : parts) {
    ASSERT_GE(part.size(), 2u);
    for (std::size_t k = 1; k < part.size(); ++k)  // no segment of any part spans more than 180°
      EXPECT_LE(std::abs(part[k][0].get<double>() - part[k - 1][0].get<double>()), 180.0) << part.dump();
  }
  EXPECT_DOUBLE_EQ(parts[0].back()[0].get<double>(), 180.0);
  EXPECT_DOUBLE_EQ(parts[1].front()[0].get<double>(), -180.0);
  EXPECT_DOUBLE_EQ(parts[1].back()[0].get<double>(), -180.0);
  EXPECT_DOUBLE_EQ(parts[2].front()[0].get<double>(), 180.0);
  // The crossing's latitude lies between the two points'.
  const double lat = parts[0].back()[1].get<double>();
  EXPECT_GT(lat, -16.5005);
  EXPECT_LT(lat, -16.5);
  EXPECT_EQ(parts[0].front(), parts[2].back());  // from the depot, back to it
}

}  // namespace
}  // namespace autowpt
