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
  for (std::size_t k = 0; k < features.size(); ++k) {
    PointFeature point = readPointFeature(features[k], source, fmt::format("features[{}]", k));
    const ObjectReader props(point.properties ? *point.properties : emptyObject(), source, point.path + ".properties");
    if (props.boolean("depot", false)) {
      if (depotIndex) props.fail("depot", "true", fmt::format("a second depot (the first is features[{}])", *depotIndex));
      depotIndex = k;
      // The data center holds no data: a data_mb there is a mistake (an IoTD marked as depot?).
      if (props.has("data_mb"))
        props.fail("data_mb", props.required("data_mb").dump().substr(0, 60),
                   "is given on the depot feature; only IoTDs hold data");
    }
    points.push_back(std::move(point));
  }
  if (!depotIndex) top.fail("features", "", "has no feature with \"depot\": true");
  s.depotGeo = points[*depotIndex].position;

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
    for (const StopReport& stop : route.stops) {
      points.push_back(where.iotds[stop.iotd]);
      ids.push_back(scenario.iotds[stop.iotd].id);
    }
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
  return dumpReadable(collection) + "\n";
}

}  // namespace autowpt::io
