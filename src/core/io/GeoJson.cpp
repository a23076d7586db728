#include "io/GeoJson.h"

#include <cmath>

#include <fmt/format.h>

#include "generate/Presets.h"
#include "io/JsonFields.h"
#include "io/ScenarioJson.h"
#include "io/QgcPlan.h"
#include "system/Geodesy.h"
#include "system/InputError.h"

namespace autowpt::io {

bool looksLikeGeoJson(const std::string& text) {
  // Cheap sniff; the real check is the parser's.
  const auto limit = std::min<std::size_t>(text.size(), 4096);
  return text.substr(0, limit).find("\"FeatureCollection\"") != std::string::npos;
}

namespace {

const Json& emptyObject() {
  static const Json empty = Json::object();
  return empty;
}

struct PointFeature {
  std::string path;
  GeoPoint position;
  const Json* properties;
  std::string featureId;
};

PointFeature readPointFeature(const Json& feature, const std::string& source, const std::string& path) {
  const ObjectReader f(feature, source, path);
  if (f.string("type") != "Feature") f.fail("type", f.string("type"), "must be \"Feature\"");
  const ObjectReader geometry = f.object("geometry");
  if (geometry.string("type") != "Point")
    geometry.fail("type", geometry.string("type"), "must be \"Point\" (autowpt reads IoTDs and the depot as points)");
  const Json& coordinates = geometry.array("coordinates");
  if (coordinates.size() < 2 || !coordinates[0].is_number() || !coordinates[1].is_number())
    geometry.fail("coordinates", coordinates.dump().substr(0, 60), "must be [longitude, latitude]");
  const Json pair = {{"lat", coordinates[1]}, {"lon", coordinates[0]}};
  const ObjectReader latLon(pair, source, geometry.fieldPath("coordinates"));
  PointFeature out{path, readGeoPoint(latLon, "lat", "lon"), nullptr, ""};
  if (f.has("properties") && !f.required("properties").is_null()) {
    f.object("properties");  // type check
    out.properties = &f.required("properties");
  }
  if (f.has("id")) {
    const Json& id = f.required("id");
    if (id.is_string()) out.featureId = id.get<std::string>();
    else if (id.is_number_integer()) out.featureId = id.dump();
  }
  return out;
}

/// A Polygon or MultiPolygon feature marked "no_fly": true, its rings as [longitude, latitude]
/// positions (RFC 7946: closed, the first position again at the end); one zone per polygon.
struct ZoneFeature {
  std::string path, name;
  std::vector<std::vector<std::vector<GeoPoint>>> polygons;  ///< per polygon: outer ring, then holes
};

bool isPolygonFeature(const Json& feature) {
  if (!feature.is_object() || !feature.contains("geometry") || !feature["geometry"].is_object()) return false;
  const Json& type = feature["geometry"].value("type", Json());
  return type == "Polygon" || type == "MultiPolygon";
}

ZoneFeature readZoneFeature(const Json& feature, const std::string& source, const std::string& path, std::size_t number) {
  const ObjectReader f(feature, source, path);
  if (f.string("type") != "Feature") f.fail("type", f.string("type"), "must be \"Feature\"");
  const ObjectReader props(f.has("properties") && !f.required("properties").is_null() ? f.required("properties") : emptyObject(), source,
                           path + ".properties");
  if (!props.boolean("no_fly", false))
    props.fail("no_fly", "", "must be true on a Polygon feature (autowpt reads polygons only as no-fly zones)");
  ZoneFeature out{path, props.optionalString("name").value_or(fmt::format("zone {}", number)), {}};
  const ObjectReader geometry = f.object("geometry");
  const bool multi = geometry.string("type") == "MultiPolygon";
  const Json& coordinates = geometry.array("coordinates");
  auto polygon = [&](const Json& rings, const std::string& at) {
    if (!rings.is_array() || rings.empty()) throw InputError(source, at, rings.dump().substr(0, 60), "must be an array of rings");
    std::vector<std::vector<GeoPoint>> out;
    for (std::size_t r = 0; r < rings.size(); ++r) {
      const std::string ringPath = fmt::format("{}[{}]", at, r);
      if (!rings[r].is_array()) throw InputError(source, ringPath, rings[r].dump().substr(0, 60), "must be an array of positions");
      std::vector<GeoPoint> ring;
      for (std::size_t k = 0; k < rings[r].size(); ++k) {
        const Json& position = rings[r][k];
        const std::string field = fmt::format("{}[{}]", ringPath, k);
        if (!position.is_array() || position.size() < 2 || !position[0].is_number() || !position[1].is_number())
          throw InputError(source, field, position.dump().substr(0, 60), "must be [longitude, latitude]");
        const Json pair = {{"lat", position[1]}, {"lon", position[0]}};
        ring.push_back(readGeoPoint(ObjectReader(pair, source, field), "lat", "lon"));
      }
      if (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();  // the closing position
      out.push_back(std::move(ring));
    }
    return out;
  };
  const std::string at = geometry.fieldPath("coordinates");
  if (multi)
    for (std::size_t p = 0; p < coordinates.size(); ++p) out.polygons.push_back(polygon(coordinates[p], fmt::format("{}[{}]", at, p)));
  else
    out.polygons.push_back(polygon(coordinates, at));
  return out;
}

}  // namespace

Scenario readScenarioGeoJson(const std::string& text, const std::string& source) {
  const Json document = parseJson(text, source);
  const ObjectReader top(document, source, "");
  if (top.string("type") != "FeatureCollection")
    top.fail("type", top.string("type"), "must be \"FeatureCollection\"");

  const generate::GeneratorSettings field = generate::fieldPreset();
  Scenario s;
  s.name = top.optionalString("name").value_or(nameFromPath(source));
  s.uav = top.has("uav") ? readUavSpec(top.object("uav")) : field.uav;
  s.radio = top.has("radio") ? readRadioSpec(top.object("radio")) : field.radio;

  const Json& features = top.array("features");
  std::vector<PointFeature> points;
  std::optional<std::size_t> depotIndex;
  std::vector<ZoneFeature> zones;
  for (std::size_t k = 0; k < features.size(); ++k) {
    if (isPolygonFeature(features[k])) {
      zones.push_back(readZoneFeature(features[k], source, fmt::format("features[{}]", k), zones.size() + 1));
      continue;
    }
    PointFeature point = readPointFeature(features[k], source, fmt::format("features[{}]", k));
    const ObjectReader props(point.properties ? *point.properties : emptyObject(), source, point.path + ".properties");
    if (props.boolean("depot", false)) {
      if (depotIndex) props.fail("depot", "true", fmt::format("a second depot (the first is {})", points[*depotIndex].path));
      depotIndex = points.size();  // its index among the points
      // The data center holds no data: a data_mb there is a mistake (an IoTD marked as depot?).
      if (props.has("data_mb"))
        props.fail("data_mb", props.required("data_mb").dump().substr(0, 60),
                   "is given on the depot feature; only IoTDs hold data");
    }
    points.push_back(std::move(point));
  }
  if (!depotIndex) top.fail("features", "", "has no feature with \"depot\": true");
  s.depotGeo = points[*depotIndex].position;

  for (const ZoneFeature& feature : zones)
    for (std::size_t p = 0; p < feature.polygons.size(); ++p) {
      NoFlyZone zone;
      zone.name = feature.polygons.size() == 1 ? feature.name : fmt::format("{} {}", feature.name, p + 1);
      zone.geo = feature.polygons[p];
      for (std::size_t r = 0; r < zone.geo.size(); ++r) {
        Ring ring;
        for (const GeoPoint& g : zone.geo[r]) ring.push_back(geodesy::toLocal(g, *s.depotGeo));
        if (r == 0) zone.outer = std::move(ring);
        else zone.holes.push_back(std::move(ring));
      }
      s.noFlyZones.push_back(std::move(zone));
    }
  if (top.has("clearance_m")) s.clearanceM = top.number("clearance_m");

  for (std::size_t k = 0; k < points.size(); ++k) {
    if (k == *depotIndex) continue;
    const PointFeature& point = points[k];
    const ObjectReader props(point.properties ? *point.properties : emptyObject(), source, point.path + ".properties");
    Iotd iotd;
    if (props.has("id")) {
      const Json& id = props.required("id");
      if (id.is_string()) iotd.id = id.get<std::string>();
      else if (id.is_number_integer()) iotd.id = id.dump();
      else props.fail("id", id.dump().substr(0, 60), "must be a string or an integer");
    } else if (!point.featureId.empty()) {
      iotd.id = point.featureId;
    } else {
      props.fail("id", "", "is missing (give each IoTD an id property or a feature id)");
    }
    iotd.geo = point.position;
    iotd.position = geodesy::toLocal(point.position, *s.depotGeo);
    iotd.dataMb = props.number("data_mb");
    s.iotds.push_back(std::move(iotd));
  }
  validateScenario(s, source);
  return s;
}

std::string writePlanGeoJson(const Scenario& scenario, const PlanReport& report) {
  if (!scenario.isGeodetic()) throw std::invalid_argument("GeoJSON plans need a geodetic scenario");
  OrderedJson collection;
  collection["type"] = "FeatureCollection";
  collection["name"] = report.scenarioName;
  collection["features"] = OrderedJson::array();
  auto lonLat = [](GeoPoint p) { return OrderedJson::array({p.lonDeg, p.latDeg}); };
  const MissionGeometry where = missionGeometry(scenario, std::nullopt);
  for (const RouteReport& route : report.routes) {
    std::vector<GeoPoint> points{where.depot};
    OrderedJson ids = OrderedJson::array();
    auto detour = [&](std::size_t leg) {
      for (const Point& p : route.viaOf(leg)) points.push_back(where.place(p));
    };
    for (std::size_t k = 0; k < route.stops.size(); ++k) {
      detour(k);
      points.push_back(where.iotds[route.stops[k].iotd]);
      ids.push_back(scenario.iotds[route.stops[k].iotd].id);
    }
    detour(route.stops.size());
    points.push_back(where.depot);
    // RFC 7946 §3.1.9: a line that crosses the antimeridian is cut there into parts that each
    // stay on one side (179.9° to −179.9° drawn as one segment would run round the globe). The
    // crossing's latitude is interpolated along the short way round.
    std::vector<OrderedJson> parts{OrderedJson::array()};
    parts.back().push_back(lonLat(points.front()));
    for (std::size_t k = 1; k < points.size(); ++k) {
      const GeoPoint a = points[k - 1], b = points[k];
      const double step = b.lonDeg - a.lonDeg;
      if (std::abs(step) > 180.0) {
        const double east = a.lonDeg > 0.0 ? 180.0 : -180.0;       // a's side of the line
        const double bUnwrapped = b.lonDeg + (east > 0.0 ? 360.0 : -360.0);
        const double t = (east - a.lonDeg) / (bUnwrapped - a.lonDeg);
        const double lat = a.latDeg + t * (b.latDeg - a.latDeg);
        parts.back().push_back(OrderedJson::array({east, lat}));
        parts.push_back(OrderedJson::array());
        parts.back().push_back(OrderedJson::array({-east, lat}));
      }
      parts.back().push_back(lonLat(b));
    }
    OrderedJson feature;
    feature["type"] = "Feature";
    feature["properties"] = {{"uav", route.uav}, {"distance_m", route.distanceM},
                             {"energy_j", route.energyJ}, {"data_mb", route.dataMb},
                             {"iotds", ids}};
    if (parts.size() == 1) {
      feature["geometry"] = {{"type", "LineString"}, {"coordinates", parts.front()}};
    } else {
      OrderedJson lines = OrderedJson::array();
      for (OrderedJson& part : parts) lines.push_back(std::move(part));
      feature["geometry"] = {{"type", "MultiLineString"}, {"coordinates", lines}};
    }
    collection["features"].push_back(std::move(feature));
  }
  // The no-fly zones the routes go round, as the scenario's GeoJSON states them (RFC 7946 rings
  // are closed: the first corner again at the end).
  for (std::size_t z = 0; z < scenario.noFlyZones.size(); ++z) {
    OrderedJson rings = OrderedJson::array();
    for (const auto& ring : where.zones[z]) {
      OrderedJson corners = OrderedJson::array();
      for (const GeoPoint& p : ring) corners.push_back(lonLat(p));
      corners.push_back(lonLat(ring.front()));
      rings.push_back(std::move(corners));
    }
    OrderedJson feature;
    feature["type"] = "Feature";
    feature["properties"] = {{"no_fly", true}, {"name", scenario.noFlyZones[z].name}};
    feature["geometry"] = {{"type", "Polygon"}, {"coordinates", std::move(rings)}};
    collection["features"].push_back(std::move(feature));
  }
  return dumpReadable(collection) + "\n";
}

}  // namespace autowpt::io
