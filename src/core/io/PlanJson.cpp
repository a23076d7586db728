#include "io/PlanJson.h"

#include <fmt/format.h>

#include <cmath>
#include <unordered_map>

#include "io/JsonFields.h"
#include "system/InputError.h"

namespace autowpt::io {

namespace {
constexpr std::string_view kFormat = "autowpt-plan";

/// A leg's waypoints as [[x_m, y_m], …] in the scenario frame.
OrderedJson pointsJson(const std::vector<Point>& points) {
  OrderedJson out = OrderedJson::array();
  for (const Point& p : points) out.push_back({p.x, p.y});
  return out;
}

std::vector<Point> readPoints(const Json& value, const std::string& source, const std::string& path) {
  if (!value.is_array())
    throw InputError(source, path, value.dump().substr(0, 60), fmt::format("must be an array of waypoints, not {}", jsonTypeName(value)));
  std::vector<Point> points;
  for (std::size_t k = 0; k < value.size(); ++k) {
    const Json& p = value[k];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      throw InputError(source, fmt::format("{}[{}]", path, k), p.dump().substr(0, 60), "must be a waypoint [x_m, y_m]");
    const Point point{p[0].get<double>(), p[1].get<double>()};
    if (!(std::abs(point.x) <= kMaxCoordinateM && std::abs(point.y) <= kMaxCoordinateM))
      throw InputError(source, fmt::format("{}[{}]", path, k), p.dump().substr(0, 60), fmt::format("must lie within ±{} m of the origin", kMaxCoordinateM));
    points.push_back(point);
  }
  return points;
}
}  // namespace

std::string writePlanJson(const Scenario& scenario, const PlanReport& report) {
  OrderedJson j;
  j["format"] = kFormat;
  j["version"] = 1;
  j["scenario"] = report.scenarioName;
  j["solver"] = report.solver;
  j["model"] = report.model;
  j["uav_count"] = report.uavCount;
  j["total_energy_j"] = report.totalEnergyJ;
  j["flight_energy_j"] = report.flightEnergyJ;
  j["hover_energy_j"] = report.hoverEnergyJ;
  j["total_distance_m"] = report.totalDistanceM;
  j["compute_ms"] = report.computeMs;
  // Only where they say something, so a plan without a limit reads as it always did.
  if (report.timeLimitS) j["time_limit_s"] = *report.timeLimitS;
  if (report.interrupted) j["interrupted"] = true;
  j["makespan_s"] = report.makespanS.value_or(0.0);
  j["routes"] = OrderedJson::array();
  for (const RouteReport& route : report.routes) {
    OrderedJson r;
    r["uav"] = route.uav;
    r["iotds"] = OrderedJson::array();
    for (const StopReport& stop : route.stops) r["iotds"].push_back(scenario.iotds[stop.iotd].id);
    r["distance_m"] = route.distanceM;
    r["energy_j"] = route.energyJ;
    r["data_mb"] = route.dataMb;
    r["duration_s"] = route.durationS;
    r["makespan_s"] = route.makespanS.value_or(route.durationS);
    r["stops"] = OrderedJson::array();
    for (std::size_t k = 0; k < route.stops.size(); ++k) {
      const StopReport& stop = route.stops[k];
      OrderedJson s;
      s["id"] = scenario.iotds[stop.iotd].id;
      s["t_wpt_s"] = stop.wptSeconds;
      s["t_collect_s"] = stop.collectSeconds;
      s["energy_j"] = stop.energyJ;
      if (const auto& via = route.viaOf(k); !via.empty()) s["via"] = pointsJson(via);
      r["stops"].push_back(std::move(s));
    }
    if (const auto& back = route.viaOf(route.stops.size()); !back.empty()) r["return_via"] = pointsJson(back);
    j["routes"].push_back(std::move(r));
  }
  return dumpReadable(j) + "\n";
}

PlanReport readPlanJson(const std::string& text, const std::string& source, const Scenario& scenario) {
  const Json document = parseJson(text, source);
  const ObjectReader top(document, source, "");
  top.allowOnly({"format", "version", "scenario", "solver", "model", "uav_count", "total_energy_j",
                 "flight_energy_j", "hover_energy_j", "total_distance_m", "compute_ms", "time_limit_s", "interrupted", "makespan_s", "routes"});
  if (const std::string format = top.string("format"); format != kFormat)
    top.fail("format", "\"" + format + "\"", fmt::format("must be \"{}\"", kFormat));
  if (const auto version = top.integer("version"); version != 1)
    top.fail("version", std::to_string(version), "is not supported (this autowpt reads version 1)");

  PlanReport report;
  report.scenarioName = top.string("scenario");
  if (report.scenarioName != scenario.name)
    throw PlanMismatch(source, "scenario", report.scenarioName,
                       fmt::format("names another scenario than \"{}\"", printableValue(scenario.name)));
  report.solver = top.optionalString("solver").value_or("");
  report.model = top.optionalString("model").value_or("");
  const std::int64_t uavCount = top.integer("uav_count");
  if (uavCount < 0 || uavCount > 100'000'000) top.fail("uav_count", std::to_string(uavCount), "is out of range");
  report.uavCount = static_cast<int>(uavCount);
  report.totalEnergyJ = top.number("total_energy_j");
  report.flightEnergyJ = top.number("flight_energy_j");
  report.hoverEnergyJ = top.number("hover_energy_j");
  report.totalDistanceM = top.number("total_distance_m");
  report.computeMs = top.optionalNumber("compute_ms").value_or(0.0);
  if (!(report.computeMs >= 0.0)) top.fail("compute_ms", fmt::format("{}", report.computeMs), "must be at least 0");
  report.makespanS = top.optionalNumber("makespan_s");
  report.timeLimitS = top.optionalNumber("time_limit_s");
  if (report.timeLimitS && !(*report.timeLimitS > 0.0))
    top.fail("time_limit_s", fmt::format("{}", *report.timeLimitS), "must be more than 0");
  report.interrupted = top.boolean("interrupted", false);

  std::unordered_map<std::string, std::size_t> indexOf;
  indexOf.reserve(scenario.iotds.size());
  for (std::size_t i = 0; i < scenario.iotds.size(); ++i) indexOf.emplace(scenario.iotds[i].id, i);

  const Json& routes = top.array("routes");
  for (std::size_t r = 0; r < routes.size(); ++r) {
    const ObjectReader route(routes[r], source, fmt::format("routes[{}]", r));
    route.allowOnly({"uav", "iotds", "distance_m", "energy_j", "data_mb", "duration_s", "makespan_s", "stops", "return_via"});
    RouteReport out;
    const std::int64_t uav = route.integer("uav");
    if (uav < 0 || uav > 100'000'000) route.fail("uav", std::to_string(uav), "is out of range");
    out.uav = static_cast<int>(uav);
    out.distanceM = route.number("distance_m");
    out.energyJ = route.number("energy_j");
    out.dataMb = route.number("data_mb");
    out.durationS = route.number("duration_s");
    out.makespanS = route.optionalNumber("makespan_s");
    const Json& ids = route.array("iotds");
    const Json& stops = route.array("stops");
    if (stops.size() != ids.size())
      route.fail("stops", std::to_string(stops.size()), fmt::format("must have one entry per IoTD ({})", ids.size()));
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const std::string field = route.fieldPath(fmt::format("iotds[{}]", k));
      if (!ids[k].is_string())
        throw InputError(source, field, ids[k].dump().substr(0, 60), fmt::format("must be a string, not {}", jsonTypeName(ids[k])));
      const std::string& id = ids[k].get_ref<const std::string&>();
      auto it = indexOf.find(id);
      if (it == indexOf.end()) throw PlanMismatch(source, field, id, "names an IoTD the scenario does not have");
      const ObjectReader stop(stops[k], source, route.fieldPath(fmt::format("stops[{}]", k)));
      stop.allowOnly({"id", "t_wpt_s", "t_collect_s", "energy_j", "via"});
      if (auto stopId = stop.optionalString("id"); stopId && *stopId != id)
        throw PlanMismatch(source, stop.fieldPath("id"), *stopId, fmt::format("does not match iotds[{}] (\"{}\")", k, printableValue(id)));
      out.stops.push_back({it->second, stop.number("t_wpt_s"), stop.number("t_collect_s"), stop.number("energy_j")});
      out.via.push_back(stop.has("via") ? readPoints(stop.required("via"), source, stop.fieldPath("via")) : std::vector<Point>{});
    }
    out.via.push_back(route.has("return_via") ? readPoints(route.required("return_via"), source, route.fieldPath("return_via")) : std::vector<Point>{});
    bool straight = true;
    for (const auto& leg : out.via) straight = straight && leg.empty();
    if (straight) out.via.clear();
    report.routes.push_back(std::move(out));
  }
  return report;
}

}  // namespace autowpt::io
