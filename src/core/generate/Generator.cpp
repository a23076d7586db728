#include "generate/Generator.h"

#include <fmt/format.h>

#include <cmath>

#include "system/Geodesy.h"
#include "system/InputError.h"
#include "system/Random.h"

namespace autowpt::generate {

namespace {
/// Rounds to 1/perUnit; dividing by the exact integer perUnit gives the double nearest the
/// decimal, so files print short ("134.36", not "134.36000000000001").
double roundTo(double value, double perUnit) { return std::round(value * perUnit) / perUnit; }
}  // namespace

Scenario generateScenario(const GeneratorSettings& settings, std::uint64_t seed) {
  const std::string source = fmt::format("generate --preset {}", settings.preset);
  if (!(settings.dataMbMin >= 0.0) || !(settings.dataMbMax >= settings.dataMbMin))
    throw InputError(source, "data_mb_min", fmt::format("{} … {}", settings.dataMbMin, settings.dataMbMax),
                     "must satisfy 0 ≤ data_mb_min ≤ data_mb_max");
  if (!(settings.region.widthM > 0.0) || !(settings.region.heightM > 0.0))
    throw InputError(source, "area.width_m", fmt::format("{} × {}", settings.region.widthM, settings.region.heightM),
                     "the area must have a positive width and height");

  Scenario s;
  s.name = fmt::format("{}-{}-s{}{}", settings.preset, settings.n, seed, settings.nameSuffix);
  s.uav = settings.uav;
  s.radio = settings.radio;
  s.depot = settings.depot;
  if (settings.depotGeo) {
    s.depotGeo = settings.depotGeo;
  } else {
    s.area = settings.region;
  }

  Rng rng(seed);
  s.iotds.reserve(settings.n);
  for (std::size_t i = 0; i < settings.n; ++i) {
    Iotd iotd;
    iotd.id = fmt::format("d{}", i + 1);
    const Point local{settings.regionMin.x + rng.uniform() * settings.region.widthM,
                      settings.regionMin.y + rng.uniform() * settings.region.heightM};
    iotd.dataMb = roundTo(rng.uniform(settings.dataMbMin, settings.dataMbMax), 1e4);
    if (settings.depotGeo) {
      const GeoPoint geo = geodesy::fromLocal(local, *settings.depotGeo);
      iotd.geo = GeoPoint{roundTo(geo.latDeg, 1e7), roundTo(geo.lonDeg, 1e7)};
      iotd.position = geodesy::toLocal(*iotd.geo, *settings.depotGeo);
    } else {
      iotd.position = {roundTo(local.x, 100.0), roundTo(local.y, 100.0)};
    }
    s.iotds.push_back(std::move(iotd));
  }
  validateScenario(s, source);
  return s;
}

}  // namespace autowpt::generate
