#include "io/ScenarioJson.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "generate/Generator.h"
#include "io/ScenarioLoader.h"
#include "system/InputError.h"

namespace autowpt {
namespace {

TEST(ScenarioJson, RoundTripsAPlanarScenarioExactly) {
  const Scenario original = generate::generateScenario(generate::paperPreset(), 7);
  const std::string text = io::writeScenarioJson(original);
  const Scenario back = io::readScenarioJson(text, "x.json");
  EXPECT_EQ(back, original);
  EXPECT_EQ(io::writeScenarioJson(back), text);
}

TEST(ScenarioJson, RoundTripsAGeodeticScenario) {
  generate::GeneratorSettings field = generate::fieldPreset();
  field.n = 20;
  const Scenario original = generate::generateScenario(field, 3);
  ASSERT_TRUE(original.isGeodetic());
  const std::string text = io::writeScenarioJson(original);
  EXPECT_NE(text.find("\"lat\""), std::string::npos);
  EXPECT_EQ(text.find("\"x_m\""), std::string::npos);
  const Scenario back = io::readScenarioJson(text, "x.json");
  EXPECT_EQ(back, original);
}

TEST(ScenarioJson, ReadsTheSpecExample) {
  const std::string text = R"({"format": "autowpt-scenario", "version": 1, "name": "paper-500-s1",
     "area": {"width_m": 1000, "height_m": 1000},
     "depot": {"x_m": 0, "y_m": 0},
     "uav": {"speed_mps": 10, "altitude_m": 20, "flight_power_w": 75, "hover_power_w": 50,
             "wpt_power_w": 0.5, "collect_power_w": 0.5,
             "battery_mah": 2200, "battery_voltage_v": 7.4, "storage_mb": 150},
     "radio": {"bandwidth_hz": 2e6, "noise_dbm": -110, "ref_gain_db": -30, "eh_efficiency": 0.5},
     "iotds": [{"id": "d1", "x_m": 12.5, "y_m": 40.0, "data_mb": 0.73}]})";
  const Scenario s = io::readScenarioJson(text, "spec.json");
  EXPECT_EQ(s.name, "paper-500-s1");
  ASSERT_EQ(s.iotds.size(), 1u);
  EXPECT_EQ(s.iotds[0].position, (Point{12.5, 40.0}));
  EXPECT_DOUBLE_EQ(s.uav.batteryJoules(), 2200 * 7.4 * 3.6);
  EXPECT_DOUBLE_EQ(s.uav.storageBits(), 150 * 8e6);
}

TEST(ScenarioJson, ConvertsGeodeticPositionsToTheDepotFrame) {
  const std::string text = R"({"format": "autowpt-scenario", "version": 1,
     "depot": {"lat": 28.185, "lon": 112.936},
     "uav": {"speed_mps": 10, "altitude_m": 20, "flight_power_w": 250, "hover_power_w": 195,
             "wpt_power_w": 0.5, "collect_power_w": 0.5,
             "battery_mah": 5700, "battery_voltage_v": 22.8, "storage_mb": 500},
     "radio": {"bandwidth_hz": 2e6, "noise_dbm": -110, "ref_gain_db": -30, "eh_efficiency": 0.5},
     "iotds": [{"id": "north", "lat": 28.186, "lon": 112.936, "data_mb": 12}]})";
  const Scenario s = io::readScenarioJson(text, "dir/field-x.json");
  EXPECT_EQ(s.name, "field-x");  // no name: the file's stem
  EXPECT_EQ(s.depot, (Point{0, 0}));
  EXPECT_NEAR(s.iotds[0].position.y, 110.80, 0.05);
  EXPECT_NEAR(s.distance(s.depot, s.iotds[0].position), 110.80, 0.05);
}

TEST(ScenarioJson, ReadsTheBenchFiles) {
  const std::string file = AUTOWPT_BENCH_DATA "/paper-n100-s1.json";
  const Scenario s = io::loadScenario(file);
  EXPECT_EQ(s.name, "paper-100-s1");
  EXPECT_EQ(s.iotds.size(), 100u);
}

TEST(ScenarioJson, AcceptsUnicodeIdsAndRejectsControlCharactersNowhere) {
  const Scenario base = generate::generateScenario(generate::paperPreset(), 1);
  Scenario s = base;
  s.iotds.resize(3);
  s.iotds[0].id = "传感器-1";
  s.iotds[1].id = "capteur é";
  const Scenario back = io::readScenarioJson(io::writeScenarioJson(s), "u.json");
  EXPECT_EQ(back.iotds[0].id, "传感器-1");
  EXPECT_EQ(back.iotds[1].id, "capteur é");
}

TEST(ScenarioJson, WritesAnUnlimitedBatteryAsNull) {
  Scenario s = generate::generateScenario(generate::paperPreset(), 1);
  s.iotds.resize(2);
  s.uav.batteryMah = std::numeric_limits<double>::infinity();
  const std::string text = io::writeScenarioJson(s);
  EXPECT_NE(text.find("\"battery_mah\": null"), std::string::npos);
  EXPECT_FALSE(io::readScenarioJson(text, "n.json").uav.hasBatteryLimit());
}

}  // namespace
}  // namespace autowpt
