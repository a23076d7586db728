#include "generate/Generator.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "generate/Presets.h"
#include "system/Geodesy.h"
#include "system/InputError.h"
#include "system/Random.h"

namespace autowpt::generate {

namespace {
/// Rounds to 1/perUnit; dividing by the exact integer perUnit gives the double nearest the
/// decimal, so files print short ("134.36", not "134.36000000000001").
double roundTo(double value, double perUnit) { return std::round(value * perUnit) / perUnit; }
/// Uchoa et al. (2017)'s generator of the X set's classes: points on the integer grid
/// [0, 1000]², the depot central, eccentric (a corner) or random; customers uniform, in S ∈ [3, 8]
/// clusters (a point is kept with probability Σ_s exp(−d(p, s)/40) over the cluster seeds, which
/// are customers themselves) or half of each; integer demands of the class; capacity
/// ⌈r·ΣD/N⌉ for the mean route size r.
Scenario generateCvrpX(const GeneratorSettings& settings, std::uint64_t seed, const std::string& source) {
  Rng rng(seed);
  const CvrpClass& given = *settings.cvrp;
  const auto pick = [&rng](int count) { return static_cast<int>(rng.below(static_cast<std::uint64_t>(count))); };
  const DepotPlacement depot = given.depot.value_or(static_cast<DepotPlacement>(pick(3)));
  const CustomerPlacement customers = given.customers.value_or(static_cast<CustomerPlacement>(pick(3)));
  const DemandKind demand = given.demand.value_or(static_cast<DemandKind>(pick(7)));
  double routeSize = 0.0;
  if (given.routeSize) {
    routeSize = *given.routeSize;
  } else {  // triangular on [3, 25], mode 6, by the inverse of its distribution function
    const double u = rng.uniform(), a = 3.0, c = 6.0, b = 25.0;
    routeSize = u < (c - a) / (b - a) ? a + std::sqrt(u * (b - a) * (c - a)) : b - std::sqrt((1.0 - u) * (b - a) * (b - c));
  }
  constexpr double kGrid = 1000.0;
  const auto gridPoint = [&] { return Point{static_cast<double>(rng.below(1001)), static_cast<double>(rng.below(1001))}; };

  Scenario s;
  s.name = fmt::format("cvrp-x-{}-s{}-depot_{}-customers_{}-demand_{}-r{:g}", settings.n, seed, kindName(depot), kindName(customers),
                       kindName(demand), std::round(routeSize * 10.0) / 10.0);
  s.uav = settings.uav;
  s.radio = settings.radio;
  s.area = Area{kGrid, kGrid};
  s.distanceRule = DistanceRule::RoundedEuclidean;
  s.depot = depot == DepotPlacement::Central ? Point{500.0, 500.0} : depot == DepotPlacement::Eccentric ? Point{0.0, 0.0} : gridPoint();

  std::vector<Point> points;
  const std::size_t clustered = customers == CustomerPlacement::Random ? 0
                                : customers == CustomerPlacement::Clustered ? settings.n
                                                                            : settings.n / 2;
  std::vector<Point> seeds;
  if (clustered > 0) {
    const std::size_t count = std::min<std::size_t>(3 + rng.below(6), clustered);
    for (std::size_t k = 0; k < count; ++k) seeds.push_back(gridPoint());
    points = seeds;
    while (points.size() < clustered) {
      const Point p = gridPoint();
      double attraction = 0.0;
      for (const Point& c : seeds) attraction += std::exp(-std::hypot(p.x - c.x, p.y - c.y) / 40.0);
      if (rng.uniform() < attraction) points.push_back(p);
    }
  }
  while (points.size() < settings.n) points.push_back(gridPoint());

  // The share of small demands of "many small, few large".
  const double smallShare = rng.uniform(0.70, 0.95);
  const auto integer = [&](int lo, int hi) { return static_cast<double>(lo + pick(hi - lo + 1)); };
  double total = 0.0, largest = 0.0;
  for (std::size_t i = 0; i < settings.n; ++i) {
    Iotd iotd;
    iotd.id = fmt::format("c{}", i + 1);
    iotd.position = points[i];
    const Point& p = points[i];
    switch (demand) {
      case DemandKind::Unitary: iotd.dataMb = 1.0; break;
      case DemandKind::SmallWide: iotd.dataMb = integer(1, 10); break;
      case DemandKind::SmallNarrow: iotd.dataMb = integer(5, 10); break;
      case DemandKind::LargeWide: iotd.dataMb = integer(1, 100); break;
      case DemandKind::LargeNarrow: iotd.dataMb = integer(50, 100); break;
      case DemandKind::Quadrant: {
        const bool oddQuadrant = (p.x >= kGrid / 2) == (p.y >= kGrid / 2);  // first (upper right) and third (lower left)
        iotd.dataMb = oddQuadrant ? integer(51, 100) : integer(1, 50);
        break;
      }
      case DemandKind::ManySmallFewLarge: iotd.dataMb = rng.uniform() < smallShare ? integer(1, 10) : integer(50, 100); break;
    }
    total += iotd.dataMb;
    largest = std::max(largest, iotd.dataMb);
    s.iotds.push_back(std::move(iotd));
  }
  if (settings.n > 0) s.uav.storageMb = std::max(largest, std::ceil(routeSize * total / static_cast<double>(settings.n)));
  validateScenario(s, source);
  return s;
}

}  // namespace

Scenario generateScenario(const GeneratorSettings& settings, std::uint64_t seed) {
  const std::string source = fmt::format("generate --preset {}", settings.preset);
  if (settings.cvrp) return generateCvrpX(settings, seed, source);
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
