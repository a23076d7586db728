#include "generate/Generator.h"

#include <gtest/gtest.h>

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
  // ≈ 500 · 0.85 MB = 425 MB: storage alone needs 3 UAVs of 150 MB (SPEC §2).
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
