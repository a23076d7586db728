#include "system/Scenario.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <unordered_map>

#include "geometry/ClearPaths.h"
#include "system/EnergyModel.h"
#include "system/InputError.h"

namespace autowpt {

double Scenario::distance(Point a, Point b) const {
  // sqrt of the sum of squares (not hypot): coordinates are bounded, and the planners' inner
  // loops compute the same expression, so every part of autowpt gets the same bits.
  const double dx = a.x - b.x, dy = a.y - b.y;
  const double d = std::sqrt(dx * dx + dy * dy);
  return distanceRule == DistanceRule::RoundedEuclidean ? std::floor(d + 0.5) : d;
}

Point Scenario::frameOrigin() const {
  if (area) return {0.0, 0.0};
  Point lo = depot;
  for (const Iotd& iotd : iotds) {
    lo.x = std::min(lo.x, iotd.position.x);
    lo.y = std::min(lo.y, iotd.position.y);
  }
  return lo;
}

double Scenario::scaleM() const {
  if (area) return std::max(area->widthM, area->heightM);
  const Point lo = frameOrigin();
  Point hi = depot;
  for (const Iotd& iotd : iotds) {
    hi.x = std::max(hi.x, iotd.position.x);
    hi.y = std::max(hi.y, iotd.position.y);
  }
  const double side = std::max(hi.x - lo.x, hi.y - lo.y);
  return side > 0.0 ? side : 1.0;  // a lone depot still needs a unit to normalise by
}

namespace {

std::string number(double value) { return fmt::format("{}", value); }

/// Joules for messages: fixed point where readable, scientific beyond.
std::string joules(double value) {
  return std::abs(value) < 1e9 ? fmt::format("{:.1f} J", value) : fmt::format("{:.4g} J", value);
}

bool hasControlCharacter(const std::string& text) {
  for (unsigned char c : text)
    if (c < 0x20 || c == 0x7f) return true;
  return false;
}

class FieldChecker {
 public:
  explicit FieldChecker(const std::string& source) : source_(source) {}

  void finite(const std::string& field, double value) const {
    if (!std::isfinite(value)) fail(field, value, "must be a finite number");
  }
  void positive(const std::string& field, double value) const {
    finite(field, value);
    if (!(value > 0.0)) fail(field, value, "must be greater than 0");
  }
  void nonNegative(const std::string& field, double value) const {
    finite(field, value);
    if (value < 0.0) fail(field, value, "must not be negative");
  }
  void coordinate(const std::string& field, double value) const {
    finite(field, value);
    if (std::abs(value) > kMaxCoordinateM)
      fail(field, value, fmt::format("must lie within ±{} m of the origin", kMaxCoordinateM));
  }
  [[noreturn]] void fail(const std::string& field, double value, const std::string& why) const {
    throw InputError(source_, field, number(value), why);
  }
  [[noreturn]] void fail(const std::string& field, const std::string& value,
                         const std::string& why) const {
    throw InputError(source_, field, value, why);
  }

 private:
  const std::string& source_;
};

void checkInsideArea(const FieldChecker& check, const std::string& field, Point p,
                     const std::optional<Area>& area) {
  if (!area) return;
  const double slack = 1e-9 * std::max(area->widthM, area->heightM);
  if (p.x < -slack || p.x > area->widthM + slack)
    check.fail(field + ".x_m", p.x, fmt::format("lies outside the area (0 … {} m)", area->widthM));
  if (p.y < -slack || p.y > area->heightM + slack)
    check.fail(field + ".y_m", p.y, fmt::format("lies outside the area (0 … {} m)", area->heightM));
}

/// The zones themselves: shapes, names, coordinates and clearance (docs/file-formats.md).
void checkZoneShapes(const FieldChecker& check, const Scenario& s) {
  if (s.distanceRule == DistanceRule::RoundedEuclidean)
    check.fail("no_fly_zones", fmt::format("{} zones", s.noFlyZones.size()), "cannot be combined with distance_rule \"cvrplib-rounded\"");
  check.finite("clearance_m", s.clearanceM);
  if (!(s.clearanceM >= 0.0 && s.clearanceM <= kMaxClearanceM))
    check.fail("clearance_m", s.clearanceM, fmt::format("must be at least 0 and at most {} m", number(kMaxClearanceM)));
  // The oracle's visibility graph grows with the square of the corners: a bound that keeps its
  // preparation to seconds (bench_zoned_planning), with a way out in the message.
  std::size_t corners = 0;
  for (const NoFlyZone& zone : s.noFlyZones) {
    corners += zone.outer.size();
    for (const Ring& hole : zone.holes) corners += hole.size();
  }
  if (corners > kMaxZoneCorners)
    check.fail("no_fly_zones", fmt::format("{} corners", corners),
               fmt::format("has more than {} corners in all (simplify the polygons: a corner every few metres is more than the "
                           "clearance can tell apart)", kMaxZoneCorners));
  for (std::size_t z = 0; z < s.noFlyZones.size(); ++z) {
    const NoFlyZone& zone = s.noFlyZones[z];
    const std::string field = fmt::format("no_fly_zones[{}]", z);
    if (zone.name.size() > kMaxIdLength) check.fail(field + ".name", zone.name, fmt::format("is longer than {} bytes", kMaxIdLength));
    if (hasControlCharacter(zone.name)) check.fail(field + ".name", zone.name, "must not contain control characters (tabs, line breaks, ...)");
    auto corners = [&](const Ring& ring, const std::string& at) {
      for (std::size_t k = 0; k < ring.size(); ++k) {
        check.coordinate(fmt::format("{}[{}] x", at, k), ring[k].x);
        check.coordinate(fmt::format("{}[{}] y", at, k), ring[k].y);
      }
    };
    corners(zone.outer, field + ".polygon");
    for (std::size_t h = 0; h < zone.holes.size(); ++h) corners(zone.holes[h], fmt::format("{}.holes[{}]", field, h));
    if (const std::string defect = geometry::zoneDefect(zone); !defect.empty())
      check.fail(field, "\"" + printableValue(zone.name) + "\"", "is not a no-fly zone: " + defect);
  }
}

/// A stop (the depot or an IoTD) at least the clearance from every zone: else naming both.
void checkStopClear(const FieldChecker& check, const Scenario& s, const std::vector<std::pair<Point, Point>>& boxes, const std::string& field,
                    const std::string& what, Point p) {
  auto near = [&](std::size_t z) {
    return p.x >= boxes[z].first.x && p.x <= boxes[z].second.x && p.y >= boxes[z].first.y && p.y <= boxes[z].second.y;
  };
  for (std::size_t z = 0; z < s.noFlyZones.size(); ++z)  // inside one first: the clearer message
    if (near(z) && geometry::insideZone(p, s.noFlyZones[z]))
      check.fail(field, what, fmt::format("lies inside no-fly zone \"{}\"", printableValue(s.noFlyZones[z].name)));
  for (std::size_t z = 0; z < s.noFlyZones.size(); ++z) {
    if (!near(z)) continue;
    const NoFlyZone& zone = s.noFlyZones[z];
    const double d = geometry::distanceToZone(p, zone);
    const bool inside = s.clearanceM == 0.0 ? geometry::insideZone(p, zone) : d < s.clearanceM;
    if (inside)
      check.fail(field, what,
                 d == 0.0 ? fmt::format("lies inside no-fly zone \"{}\"", printableValue(zone.name))
                          : fmt::format("lies {:.2f} m from no-fly zone \"{}\", within its clearance of {} m", d,
                                        printableValue(zone.name), number(s.clearanceM)));
  }
}

}  // namespace

const std::vector<PhysicalRange>& physicalRanges() {
  static const std::vector<PhysicalRange> ranges = {
      {"uav.speed_mps", 0.1, 200.0, "m/s", false, [](const Scenario& s) { return s.uav.speedMps; }, [](Scenario& s, double v) { s.uav.speedMps = v; }},
      {"uav.altitude_m", 0.1, 10000.0, "m", false, [](const Scenario& s) { return s.uav.altitudeM; }, [](Scenario& s, double v) { s.uav.altitudeM = v; }},
      {"uav.flight_power_w", 0.0, 1e6, "W", true, [](const Scenario& s) { return s.uav.flightPowerW; }, [](Scenario& s, double v) { s.uav.flightPowerW = v; }},
      {"uav.hover_power_w", 0.0, 1e6, "W", true, [](const Scenario& s) { return s.uav.hoverPowerW; }, [](Scenario& s, double v) { s.uav.hoverPowerW = v; }},
      {"uav.wpt_power_w", 1e-6, 1e6, "W", false, [](const Scenario& s) { return s.uav.wptPowerW; }, [](Scenario& s, double v) { s.uav.wptPowerW = v; }},
      {"uav.collect_power_w", 0.0, 1e6, "W", false, [](const Scenario& s) { return s.uav.collectPowerW; }, [](Scenario& s, double v) { s.uav.collectPowerW = v; }},
      {"uav.battery_mah", 1.0, 1e9, "mAh", false, [](const Scenario& s) { return s.uav.batteryMah; }, [](Scenario& s, double v) { s.uav.batteryMah = v; }, true},
      {"uav.battery_voltage_v", 0.1, 10000.0, "V", false, [](const Scenario& s) { return s.uav.batteryVoltageV; }, [](Scenario& s, double v) { s.uav.batteryVoltageV = v; }},
      {"uav.storage_mb", 1e-6, 1e9, "MB", false, [](const Scenario& s) { return s.uav.storageMb; }, [](Scenario& s, double v) { s.uav.storageMb = v; }},
      {"radio.bandwidth_hz", 1.0, 1e12, "Hz", false, [](const Scenario& s) { return s.radio.bandwidthHz; }, [](Scenario& s, double v) { s.radio.bandwidthHz = v; }},
      {"radio.noise_dbm", -250.0, 50.0, "dBm", false, [](const Scenario& s) { return s.radio.noiseDbm; }, [](Scenario& s, double v) { s.radio.noiseDbm = v; }},
      {"radio.ref_gain_db", -200.0, 30.0, "dB", false, [](const Scenario& s) { return s.radio.refGainDb; }, [](Scenario& s, double v) { s.radio.refGainDb = v; }},
      {"radio.eh_efficiency", 0.0, 1.0, "", true, [](const Scenario& s) { return s.radio.ehEfficiency; }, [](Scenario& s, double v) { s.radio.ehEfficiency = v; }},
  };
  return ranges;
}

void validateScenario(const Scenario& s, const std::string& source) {
  const FieldChecker check(source);
  if (s.name.size() > kMaxNameLength)
    check.fail("name", s.name, fmt::format("is longer than {} bytes", kMaxNameLength));
  if (s.area) {
    check.positive("area.width_m", s.area->widthM);
    check.positive("area.height_m", s.area->heightM);
    check.coordinate("area.width_m", s.area->widthM);
    check.coordinate("area.height_m", s.area->heightM);
  }
  check.coordinate("depot.x_m", s.depot.x);
  check.coordinate("depot.y_m", s.depot.y);
  checkInsideArea(check, "depot", s.depot, s.area);

  // Every physical parameter within a documented range (README, "Physical ranges"), wide
  // enough for any real UAV and radio, narrow enough that γ, x* and e_i are finite numbers.
  const UavSpec& u = s.uav;
  const RadioSpec& r = s.radio;
  for (const PhysicalRange& range : physicalRanges()) {
    const double value = range.value(s);
    if (range.allowsUnlimited && value == std::numeric_limits<double>::infinity()) continue;
    check.finite(range.field, value);
    if (!(value >= range.min && value <= range.max) || (range.openMin && value == range.min))
      check.fail(range.field, value,
                 fmt::format("must be {} {} and at most {}{}{}", range.openMin ? "above" : "at least", number(range.min),
                             number(range.max), *range.unit ? " " : "", range.unit));
  }

  std::optional<EnergyModel> model;
  try {
    model.emplace(u, r);
  } catch (const std::exception&) {  // Boost's Lambert W outside its domain: no usable channel
    check.fail("radio", fmt::format("noise {} dBm, gain {} dB", r.noiseDbm, r.refGainDb),
               "the time allocation has no solution with these radio and UAV parameters");
  }
  const EnergyModel& energy = *model;
  const double perBit = energy.hoverEnergy(1.0);
  if (!(energy.snrFactor() > 0.0) || !std::isfinite(energy.snrFactor()) || !std::isfinite(perBit) ||
      !(energy.spectralEfficiency() > 0.0))
    check.fail("radio", fmt::format("SNR factor {}", energy.snrFactor()),
               "the uplink cannot carry data with these radio and UAV parameters");

  // No-fly zones: well-formed, every stop clear of them, and each IoTD's way from the depot
  // round them (its length is what the servability check below flies).
  std::vector<double> fromDepotM;
  if (s.hasNoFlyZones()) {
    checkZoneShapes(check, s);
    // Each zone's box grown by the clearance: a stop outside it is clear of that zone.
    std::vector<std::pair<Point, Point>> boxes;
    for (const NoFlyZone& zone : s.noFlyZones) boxes.push_back(geometry::grownBox(zone, s.clearanceM));
    checkStopClear(check, s, boxes, "depot", "the depot", s.depot);
    for (std::size_t i = 0; i < s.iotds.size(); ++i) {
      check.coordinate(fmt::format("iotds[{}].x_m", i), s.iotds[i].position.x);
      check.coordinate(fmt::format("iotds[{}].y_m", i), s.iotds[i].position.y);
      checkStopClear(check, s, boxes, fmt::format("iotds[{}]", i), "IoTD \"" + printableValue(s.iotds[i].id) + "\"", s.iotds[i].position);
    }
    std::vector<Point> stops;
    for (const Iotd& iotd : s.iotds) stops.push_back(iotd.position);
    fromDepotM = geometry::clearPathsOf(s)->distancesFrom(s.depot, stops);
    for (std::size_t i = 0; i < s.iotds.size(); ++i)
      if (!std::isfinite(fromDepotM[i]))
        check.fail(fmt::format("iotds[{}]", i), s.iotds[i].id,
                   fmt::format("IoTD \"{}\" cannot be reached from the depot: the no-fly zones (grown by the clearance) wall it in",
                               printableValue(s.iotds[i].id)));
  }

  std::unordered_map<std::string, std::size_t> seen;
  seen.reserve(s.iotds.size());
  const double batteryJ = u.batteryJoules();
  const double storageBits = u.storageBits();
  for (std::size_t i = 0; i < s.iotds.size(); ++i) {
    const Iotd& iotd = s.iotds[i];
    const std::string field = fmt::format("iotds[{}]", i);
    if (iotd.id.empty()) check.fail(field + ".id", "\"\"", "must not be empty");
    if (iotd.id.size() > kMaxIdLength)
      check.fail(field + ".id", iotd.id, fmt::format("is longer than {} bytes", kMaxIdLength));
    if (hasControlCharacter(iotd.id))
      check.fail(field + ".id", iotd.id, "must not contain control characters (tabs, line breaks, ...)");
    if (auto [it, inserted] = seen.emplace(iotd.id, i); !inserted)
      check.fail(field + ".id", iotd.id, fmt::format("duplicates the id of iotds[{}]", it->second));
    check.coordinate(field + ".x_m", iotd.position.x);
    check.coordinate(field + ".y_m", iotd.position.y);
    checkInsideArea(check, field, iotd.position, s.area);
    check.nonNegative(field + ".data_mb", iotd.dataMb);
    if (iotd.dataMb > kMaxDataMb) check.fail(field + ".data_mb", iotd.dataMb, fmt::format("must be at most {} MB", kMaxDataMb));

    // Servable at all: alone on a UAV of its own (docs/system-model.md, "Infeasible input").
    if (iotd.dataBits() > storageBits)
      check.fail(field + ".data_mb", iotd.dataMb,
                 fmt::format("IoTD \"{}\" holds more data than a UAV can store ({} MB)",
                             printableValue(iotd.id), u.storageMb));
    const double flightJ = energy.flightEnergy(2.0 * (fromDepotM.empty() ? s.distance(s.depot, iotd.position) : fromDepotM[i]));
    const double hoverJ = energy.hoverEnergy(iotd.dataBits());
    if (!(flightJ + hoverJ <= batteryJ))
      check.fail(field, iotd.id,
                 fmt::format("IoTD \"{}\" cannot be served even by a UAV of its own: it needs {} "
                             "(flight {} + hover {}), the battery holds {}",
                             printableValue(iotd.id), joules(flightJ + hoverJ), joules(flightJ), joules(hoverJ), joules(batteryJ)));
  }
}

}  // namespace autowpt
