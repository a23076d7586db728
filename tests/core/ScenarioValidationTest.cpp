#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <limits>

#include "TestScenarios.h"
#include "generate/Generator.h"
#include "generate/Presets.h"
#include "system/EnergyModel.h"
#include "system/ProblemData.h"
#include "system/InputError.h"

namespace autowpt {
namespace {

using testing::iotd;
using testing::paperScenario;

/// The message of the InputError that validation throws, or "" if it passes.
std::string validationError(const Scenario& s) {
  try {
    validateScenario(s, "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioValidation, AcceptsThePaperPreset) {
  EXPECT_EQ(validationError(paperScenario({iotd("a", 10, 10, 1.0)})), "");
  EXPECT_EQ(validationError(paperScenario({})), "");
}

TEST(ScenarioValidation, EveryCornerOfThePhysicalRangesGivesFiniteFiguresOrAnInputError) {
  // 2^13 scenarios, each parameter at its least or greatest documented value: validation either
  // passes with finite γ, x* and e_i, or refuses with an InputError; never another exception.
  const auto& ranges = physicalRanges();
  ASSERT_EQ(ranges.size(), 13u);
  int accepted = 0;
  for (unsigned corner = 0; corner < (1u << ranges.size()); ++corner) {
    Scenario s = paperScenario({iotd("a", 10, 10, 1.0)});
    for (std::size_t k = 0; k < ranges.size(); ++k) {
      const PhysicalRange& r = ranges[k];
      const double low = r.openMin ? std::nextafter(r.min, r.max) : r.min;
      r.set(s, (corner >> k) & 1u ? r.max : low);
    }
    try {
      validateScenario(s, "s.json");
    } catch (const InputError&) {
      continue;
    }
    ++accepted;
    const EnergyModel energy(s.uav, s.radio);
    const ServiceTimes t = energy.service(8e6);
    EXPECT_TRUE(std::isfinite(energy.snrFactor()) && energy.snrFactor() > 0.0) << corner;
    EXPECT_TRUE(std::isfinite(energy.spectralEfficiency()) && energy.spectralEfficiency() > 0.0) << corner;
    EXPECT_TRUE(std::isfinite(t.wptSeconds) && std::isfinite(t.collectSeconds) && std::isfinite(t.energyJ)) << corner;
  }
  EXPECT_GT(accepted, 100);  // the ranges are not so tight that corners are all refused
}

TEST(ScenarioValidation, NamesTheFieldOfEachBadValue) {
  struct Case {
    const char* field;
    void (*spoil)(Scenario&);
  };
  const Case cases[] = {
      {"uav.speed_mps", [](Scenario& s) { s.uav.speedMps = 0.0; }},
      {"uav.storage_mb", [](Scenario& s) { s.uav.storageMb = 0.0; }},
      {"uav.altitude_m", [](Scenario& s) { s.uav.altitudeM = -20.0; }},
      {"uav.hover_power_w", [](Scenario& s) { s.uav.hoverPowerW = std::numeric_limits<double>::quiet_NaN(); }},
      {"uav.battery_mah", [](Scenario& s) { s.uav.batteryMah = -1.0; }},
      {"uav.battery_voltage_v", [](Scenario& s) { s.uav.batteryVoltageV = std::numeric_limits<double>::infinity(); }},
      {"radio.bandwidth_hz", [](Scenario& s) { s.radio.bandwidthHz = 0.0; }},
      {"radio.eh_efficiency", [](Scenario& s) { s.radio.ehEfficiency = 1.5; }},
      {"radio.noise_dbm", [](Scenario& s) { s.radio.noiseDbm = std::numeric_limits<double>::infinity(); }},
      {"area.width_m", [](Scenario& s) { s.area->widthM = 0.0; }},
      {"iotds[0].data_mb", [](Scenario& s) { s.iotds[0].dataMb = -0.5; }},
      {"iotds[0].x_m", [](Scenario& s) { s.iotds[0].position.x = 1200.0; }},
      {"iotds[0].y_m", [](Scenario& s) { s.iotds[0].position.y = 1e300; }},
      {"iotds[1].id", [](Scenario& s) { s.iotds[1].id = s.iotds[0].id; }},
      {"iotds[0].id", [](Scenario& s) { s.iotds[0].id = ""; }},
      {"iotds[0].id", [](Scenario& s) { s.iotds[0].id = std::string(1'000'000, 'x'); }},
      {"depot.x_m", [](Scenario& s) { s.depot.x = -5.0; }},
  };
  for (const Case& c : cases) {
    Scenario s = paperScenario({iotd("a", 10, 10, 1.0), iotd("b", 20, 20, 1.0)});
    c.spoil(s);
    const std::string message = validationError(s);
    EXPECT_NE(message.find(std::string("s.json: ") + c.field), std::string::npos) << c.field << " → " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
    EXPECT_LT(message.size(), 400u);
  }
}

TEST(ScenarioValidation, RejectsAnIotdBeyondTheBatteryAndSaysWhatItNeeds) {
  Scenario s = paperScenario({iotd("near", 10, 10, 1.0), iotd("far", 1000, 1000, 1.0)});
  // Far needs 2·1414.2 m · 7.5 J/m + e_i ≈ 21213 + 47 J; give the battery 20 000 J.
  s.uav.batteryMah = 20000.0 / (3.6 * 7.4);
  const std::string message = validationError(s);
  EXPECT_NE(message.find("iotds[1]"), std::string::npos) << message;
  EXPECT_NE(message.find("\"far\""), std::string::npos) << message;
  EXPECT_NE(message.find("needs 21260"), std::string::npos) << message;
  EXPECT_NE(message.find("battery holds 20000.0 J"), std::string::npos) << message;
}

TEST(ScenarioValidation, RejectsAnIotdBeyondTheStorage) {
  Scenario s = paperScenario({iotd("big", 10, 10, 200.0)});
  const std::string message = validationError(s);
  EXPECT_NE(message.find("iotds[0].data_mb"), std::string::npos) << message;
  EXPECT_NE(message.find("150 MB"), std::string::npos) << message;
}

TEST(ScenarioValidation, AcceptsAnUnlimitedBattery) {
  Scenario s = paperScenario({iotd("far", 1000, 1000, 1.0)});
  s.uav.batteryMah = std::numeric_limits<double>::infinity();
  EXPECT_EQ(validationError(s), "");
}

TEST(ScenarioValidation, RejectsARadioThatCannotCarryData) {
  Scenario s = paperScenario({iotd("a", 10, 10, 1.0)});
  s.radio.refGainDb = -400.0;  // γ underflows to 0
  EXPECT_NE(validationError(s).find("s.json: radio"), std::string::npos);
}

}  // namespace
}  // namespace autowpt

namespace autowpt {
namespace {

TEST(ProblemDataPreconditions, WhatPlannersDivideByIsCheckedNotOnlyDocumented) {
  // A caller that skipped validateScenario gets an internal error at once, not plans built on a
  // zero speed or a NaN position.
  auto settings = generate::paperPreset();
  settings.n = 5;
  const Scenario good = generate::generateScenario(settings, 1);
  EXPECT_NO_THROW(ProblemData{good});
  Scenario slow = good;
  slow.uav.speedMps = 0.0;
  EXPECT_THROW(ProblemData{slow}, std::invalid_argument);
  Scenario lost = good;
  lost.iotds[2].position.x = std::nan("");
  EXPECT_THROW(ProblemData{lost}, std::invalid_argument);
  Scenario full = good;
  full.uav.storageMb = 0.0;
  EXPECT_THROW(ProblemData{full}, std::invalid_argument);
}

}  // namespace
}  // namespace autowpt
