#pragma once
// Random small scenarios for the property tests: N 1–40, UAV and radio
// parameters drawn from their documented physical ranges (README, "Physical ranges"; mostly
// within a factor of a few of the paper preset, sometimes anywhere in the range), and the edge
// cases cycled by index: every IoTD on the depot, one IoTD, no battery limit, storage just above
// the largest datum, a battery just big enough for the hardest IoTD alone, collinear points,
// repeated positions and empty data. A drawn scenario may be one validateScenario refuses
// (an IoTD that no UAV can serve alone): the caller counts those.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "generate/Presets.h"
#include "system/Plan.h"
#include "system/Random.h"
#include "system/Scenario.h"

namespace autowpt::testing {

/// The kinds of scenario the property tests cycle through.
enum class PropertyKind { Random, AllOnTheDepot, OneIotd, NoBatteryLimit, TightStorage, TightBattery, Collinear, Repeated, EmptyData };
inline constexpr int kPropertyKinds = 9;

inline const char* propertyKindName(PropertyKind kind) {
  static const char* names[] = {"random", "all-on-depot", "one-iotd", "no-battery-limit", "tight-storage",
                                "tight-battery", "collinear", "repeated", "empty-data"};
  return names[static_cast<int>(kind)];
}

/// Scenario `index` of the property set: its kind is index mod kPropertyKinds, its draws come
/// from Rng(seed + index), so any one can be rebuilt alone from its index.
inline Scenario propertyScenario(std::size_t index, std::uint64_t seed = 20261215) {
  Rng rng(seed + index);
  const auto kind = static_cast<PropertyKind>(index % kPropertyKinds);
  Scenario s;
  s.name = std::string("property-") + std::to_string(index) + "-" + propertyKindName(kind);
  const auto preset = generate::paperPreset();
  s.uav = preset.uav;
  s.radio = preset.radio;
  // Each physical parameter: 3 in 4 times near the preset (× or ÷ up to 4, or ± 15 dB),
  // otherwise anywhere in its range (log-uniform where the range is positive).
  for (const PhysicalRange& range : physicalRanges()) {
    const bool decibels = range.min < 0.0;
    const double lo = range.openMin ? std::max(range.min, range.max * 1e-12) : range.min, hi = range.max;
    double value = range.value(s);
    if (rng.uniform() < 0.75) {
      value = decibels ? value + rng.uniform(-15.0, 15.0) : value * std::exp(rng.uniform(-std::log(4.0), std::log(4.0)));
    } else if (decibels || lo <= 0.0) {
      value = rng.uniform(lo, hi);
    } else {
      value = std::exp(rng.uniform(std::log(lo), std::log(hi)));
    }
    range.set(s, std::clamp(value, lo, hi));
  }
  const double side = std::exp(rng.uniform(std::log(10.0), std::log(20000.0)));
  s.area = Area{side, side * rng.uniform(0.2, 1.0)};
  s.depot = rng.uniform() < 0.5 ? Point{0.0, 0.0} : Point{rng.uniform(0.0, s.area->widthM), rng.uniform(0.0, s.area->heightM)};
  std::size_t n = 1 + rng.below(40);
  if (kind == PropertyKind::OneIotd) n = 1;
  const double dataMax = std::exp(rng.uniform(std::log(1e-3), std::log(50.0)));
  for (std::size_t i = 0; i < n; ++i) {
    Iotd d;
    d.id = "d" + std::to_string(i);
    d.dataMb = rng.uniform(0.0, dataMax);
    d.position = {rng.uniform(0.0, s.area->widthM), rng.uniform(0.0, s.area->heightM)};
    switch (kind) {
      case PropertyKind::AllOnTheDepot: d.position = s.depot; break;
      case PropertyKind::Collinear: {  // on the diagonal of the area, or through the depot
        const double t = rng.uniform();
        d.position = index % 2 ? Point{t * s.area->widthM, t * s.area->heightM} : Point{s.depot.x, t * s.area->heightM};
        break;
      }
      case PropertyKind::Repeated:
        if (i > 0 && rng.uniform() < 0.7) d.position = s.iotds[rng.below(i)].position;
        break;
      case PropertyKind::EmptyData:
        if (rng.uniform() < 0.5) d.dataMb = 0.0;
        break;
      default: break;
    }
    s.iotds.push_back(d);
  }
  double largest = 0.0;
  for (const Iotd& d : s.iotds) largest = std::max(largest, d.dataMb);
  if (kind == PropertyKind::NoBatteryLimit) s.uav.batteryMah = std::numeric_limits<double>::infinity();
  if (kind == PropertyKind::TightStorage) s.uav.storageMb = std::max(1e-6, largest * (1.0 + 1e-9));
  else s.uav.storageMb = std::max(s.uav.storageMb, largest);  // the storage range is drawn, but a datum must fit
  if (kind == PropertyKind::TightBattery) {
    // Just enough for the hardest IoTD served alone (depot → it → depot), so it has no slack.
    Scenario unlimited = s;
    unlimited.uav.batteryMah = std::numeric_limits<double>::infinity();
    try {
      validateScenario(unlimited, s.name);
      const ProblemData problem(unlimited);
      double hardest = 0.0;
      for (std::size_t i = 0; i < problem.size(); ++i)
        hardest = std::max(hardest, problem.flightJoulesPerMetre() * 2.0 * problem.distanceToDepot(i) + problem.hoverEnergy(i));
      const double mah = hardest * (1.0 + 1e-9) / (s.uav.batteryVoltageV * units::kJoulesPerMahVolt);
      if (mah >= 1.0 && mah <= 1e9) s.uav.batteryMah = mah;
    } catch (const std::exception&) {
      // a scenario the validator refuses anyway: keep the drawn battery
    }
  }
  return s;
}

}  // namespace autowpt::testing
