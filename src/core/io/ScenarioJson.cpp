#include "io/ScenarioJson.h"

#include <fmt/format.h>

#include <filesystem>

#include "system/Geodesy.h"
#include "system/InputError.h"

namespace autowpt::io {

std::string nameFromPath(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

UavSpec readUavSpec(const ObjectReader& r) {
  r.allowOnly({"speed_mps", "altitude_m", "flight_power_w", "hover_power_w", "wpt_power_w",
               "collect_power_w", "battery_mah", "battery_voltage_v", "storage_mb"});
  UavSpec uav;
  uav.speedMps = r.number("speed_mps");
  uav.altitudeM = r.number("altitude_m");
  uav.flightPowerW = r.number("flight_power_w");
  uav.hoverPowerW = r.number("hover_power_w");
  uav.wptPowerW = r.number("wpt_power_w");
  uav.collectPowerW = r.number("collect_power_w");
  uav.batteryMah = r.numberOrUnlimited("battery_mah");
  uav.batteryVoltageV = r.number("battery_voltage_v");
  uav.storageMb = r.number("storage_mb");
  return uav;
}

RadioSpec readRadioSpec(const ObjectReader& r) {
  r.allowOnly({"bandwidth_hz", "noise_dbm", "ref_gain_db", "eh_efficiency"});
  RadioSpec radio;
  radio.bandwidthHz = r.number("bandwidth_hz");
  radio.noiseDbm = r.number("noise_dbm");
  radio.refGainDb = r.number("ref_gain_db");
  radio.ehEfficiency = r.number("eh_efficiency");
  return radio;
}

GeoPoint readGeoPoint(const ObjectReader& r, std::string_view latKey, std::string_view lonKey) {
  GeoPoint p{r.number(latKey), r.number(lonKey)};
  if (p.latDeg < -90.0 || p.latDeg > 90.0)
    r.fail(latKey, fmt::format("{}", p.latDeg), "must be a latitude between -90 and 90 degrees");
  if (p.lonDeg < -180.0 || p.lonDeg > 180.0)
    r.fail(lonKey, fmt::format("{}", p.lonDeg), "must be a longitude between -180 and 180 degrees");
  return p;
}

namespace {

/// One ring: [[x, y], …] in the local frame, or [{"lat": …, "lon": …}, …] for a geodetic scenario
/// (projected to the frame at the depot, the geodetic corners kept for writing back).
Ring readRing(const Json& value, const std::string& source, const std::string& path, const std::optional<GeoPoint>& depotGeo,
              std::vector<GeoPoint>* geo) {
  if (!value.is_array())
    throw InputError(source, path, value.dump().substr(0, 60), fmt::format("must be an array of corners, not {}", jsonTypeName(value)));
  Ring ring;
  for (std::size_t k = 0; k < value.size(); ++k) {
    const std::string field = fmt::format("{}[{}]", path, k);
    const Json& corner = value[k];
    if (depotGeo) {
      const ObjectReader r(corner, source, field);
      r.allowOnly({"lat", "lon"});
      const GeoPoint g = readGeoPoint(r, "lat", "lon");
      geo->push_back(g);
      ring.push_back(geodesy::toLocal(g, *depotGeo));
    } else {
      if (!corner.is_array() || corner.size() != 2 || !corner[0].is_number() || !corner[1].is_number())
        throw InputError(source, field, corner.dump().substr(0, 60), "must be a corner [x_m, y_m]");
      ring.push_back({corner[0].get<double>(), corner[1].get<double>()});
    }
  }
  return ring;
}

}  // namespace

std::vector<NoFlyZone> readNoFlyZones(const Json& zones, const std::string& source, const std::string& path,
                                      const std::optional<GeoPoint>& depotGeo) {
  if (!zones.is_array())
    throw InputError(source, path, zones.dump().substr(0, 60), fmt::format("must be an array of zones, not {}", jsonTypeName(zones)));
  std::vector<NoFlyZone> out;
  for (std::size_t z = 0; z < zones.size(); ++z) {
    const ObjectReader r(zones[z], source, fmt::format("{}[{}]", path, z));
    r.allowOnly({"name", "polygon", "holes"});
    NoFlyZone zone;
    zone.name = r.optionalString("name").value_or(fmt::format("zone {}", z + 1));
    std::vector<GeoPoint> geo;
    zone.outer = readRing(r.required("polygon"), source, r.fieldPath("polygon"), depotGeo, &geo);
    if (depotGeo) zone.geo.push_back(std::move(geo));
    if (r.has("holes")) {
      const Json& holes = r.array("holes");
      for (std::size_t h = 0; h < holes.size(); ++h) {
        geo.clear();
        zone.holes.push_back(readRing(holes[h], source, r.fieldPath(fmt::format("holes[{}]", h)), depotGeo, &geo));
        if (depotGeo) zone.geo.push_back(std::move(geo));
      }
    }
    out.push_back(std::move(zone));
  }
  return out;
}

OrderedJson noFlyZonesJson(const std::vector<NoFlyZone>& zones) {
  OrderedJson out = OrderedJson::array();
  for (const NoFlyZone& zone : zones) {
    auto ring = [&](const Ring& corners, std::size_t geoIndex) {
      OrderedJson r = OrderedJson::array();
      for (std::size_t k = 0; k < corners.size(); ++k) {
        if (geoIndex < zone.geo.size()) r.push_back({{"lat", zone.geo[geoIndex][k].latDeg}, {"lon", zone.geo[geoIndex][k].lonDeg}});
        else r.push_back({corners[k].x, corners[k].y});
      }
      return r;
    };
    OrderedJson z;
    z["name"] = zone.name;
    z["polygon"] = ring(zone.outer, 0);
    if (!zone.holes.empty()) {
      z["holes"] = OrderedJson::array();
      for (std::size_t h = 0; h < zone.holes.size(); ++h) z["holes"].push_back(ring(zone.holes[h], h + 1));
    }
    out.push_back(std::move(z));
  }
  return out;
}

namespace {

constexpr std::string_view kFormat = "autowpt-scenario";
constexpr std::string_view kEuclideanRule = "euclidean";
constexpr std::string_view kRoundedRule = "cvrplib-rounded";

void readHeader(const ObjectReader& top, std::string_view format) {
  const std::string found = top.string("format");
  if (found != format) top.fail("format", "\"" + found + "\"", fmt::format("must be \"{}\"", format));
  const std::int64_t version = top.integer("version");
  if (version != 1) top.fail("version", std::to_string(version), "is not supported (this autowpt reads version 1)");
}

}  // namespace

Scenario readScenarioJson(const std::string& text, const std::string& source) {
  const Json document = parseJson(text, source);
  const ObjectReader top(document, source, "");
  top.allowOnly({"format", "version", "name", "area", "depot", "uav", "radio", "iotds", "distance_rule", "no_fly_zones", "clearance_m"});
  readHeader(top, kFormat);

  Scenario s;
  if (auto rule = top.optionalString("distance_rule")) {
    if (*rule == kRoundedRule) s.distanceRule = DistanceRule::RoundedEuclidean;
    else if (*rule != kEuclideanRule)
      top.fail("distance_rule", "\"" + *rule + "\"",
               fmt::format("must be \"{}\" or \"{}\"", kEuclideanRule, kRoundedRule));
  }
  s.name = top.optionalString("name").value_or(nameFromPath(source));
  if (top.has("area")) {
    const ObjectReader area = top.object("area");
    area.allowOnly({"width_m", "height_m"});
    s.area = Area{area.number("width_m"), area.number("height_m")};
  }
  const ObjectReader depot = top.object("depot");
  const bool geodetic = depot.has("lat") || depot.has("lon");
  if (geodetic) {
    depot.allowOnly({"lat", "lon"});
    s.depotGeo = readGeoPoint(depot, "lat", "lon");
    if (s.area) top.fail("area", "{...}", "cannot be combined with a geodetic (lat/lon) depot");
  } else {
    depot.allowOnly({"x_m", "y_m"});
    s.depot = {depot.number("x_m"), depot.number("y_m")};
  }
  s.uav = readUavSpec(top.object("uav"));
  s.radio = readRadioSpec(top.object("radio"));

  const Json& iotds = top.array("iotds");
  s.iotds.reserve(iotds.size());
  for (std::size_t i = 0; i < iotds.size(); ++i) {
    const ObjectReader r(iotds[i], source, fmt::format("iotds[{}]", i));
    Iotd iotd;
    iotd.id = r.string("id");
    if (geodetic) {
      r.allowOnly({"id", "lat", "lon", "data_mb"});
      iotd.geo = readGeoPoint(r, "lat", "lon");
      iotd.position = geodesy::toLocal(*iotd.geo, *s.depotGeo);
    } else {
      r.allowOnly({"id", "x_m", "y_m", "data_mb"});
      iotd.position = {r.number("x_m"), r.number("y_m")};
    }
    iotd.dataMb = r.number("data_mb");
    s.iotds.push_back(std::move(iotd));
  }
  if (top.has("no_fly_zones")) s.noFlyZones = readNoFlyZones(top.required("no_fly_zones"), source, "no_fly_zones", s.depotGeo);
  if (top.has("clearance_m")) s.clearanceM = top.number("clearance_m");
  validateScenario(s, source);
  return s;
}

OrderedJson uavSpecJson(const UavSpec& u) {
  OrderedJson j;
  j["speed_mps"] = u.speedMps;
  j["altitude_m"] = u.altitudeM;
  j["flight_power_w"] = u.flightPowerW;
  j["hover_power_w"] = u.hoverPowerW;
  j["wpt_power_w"] = u.wptPowerW;
  j["collect_power_w"] = u.collectPowerW;
  j["battery_mah"] = u.hasBatteryLimit() ? OrderedJson(u.batteryMah) : OrderedJson(nullptr);
  j["battery_voltage_v"] = u.batteryVoltageV;
  j["storage_mb"] = u.storageMb;
  return j;
}

OrderedJson radioSpecJson(const RadioSpec& r) {
  OrderedJson j;
  j["bandwidth_hz"] = r.bandwidthHz;
  j["noise_dbm"] = r.noiseDbm;
  j["ref_gain_db"] = r.refGainDb;
  j["eh_efficiency"] = r.ehEfficiency;
  return j;
}

std::string writeScenarioJson(const Scenario& s) {
  OrderedJson j;
  j["format"] = kFormat;
  j["version"] = 1;
  j["name"] = s.name;
  if (s.distanceRule == DistanceRule::RoundedEuclidean) j["distance_rule"] = kRoundedRule;
  if (s.area) j["area"] = {{"width_m", s.area->widthM}, {"height_m", s.area->heightM}};
  if (s.depotGeo) j["depot"] = {{"lat", s.depotGeo->latDeg}, {"lon", s.depotGeo->lonDeg}};
  else j["depot"] = {{"x_m", s.depot.x}, {"y_m", s.depot.y}};
  j["uav"] = uavSpecJson(s.uav);
  j["radio"] = radioSpecJson(s.radio);
  j["iotds"] = OrderedJson::array();
  for (const Iotd& iotd : s.iotds) {
    OrderedJson i;
    i["id"] = iotd.id;
    if (iotd.geo) {
      i["lat"] = iotd.geo->latDeg;
      i["lon"] = iotd.geo->lonDeg;
    } else {
      i["x_m"] = iotd.position.x;
      i["y_m"] = iotd.position.y;
    }
    i["data_mb"] = iotd.dataMb;
    j["iotds"].push_back(std::move(i));
  }
  if (s.hasNoFlyZones()) {
    j["clearance_m"] = s.clearanceM;
    j["no_fly_zones"] = noFlyZonesJson(s.noFlyZones);
  }
  return dumpReadable(j) + "\n";
}

}  // namespace autowpt::io
