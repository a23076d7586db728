#include "io/QgcPlan.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdlib>

#include "geometry/Zones.h"
#include "io/JsonFields.h"
#include "system/Geodesy.h"
#include "system/InputError.h"

namespace autowpt::io {

namespace {

// QGC's numbers for the fields it writes (QGC 4.x, MAVLink common).
constexpr int kFirmwarePx4 = 12;             // MAV_AUTOPILOT_PX4
constexpr int kVehicleMultirotor = 2;        // MAV_TYPE_QUADROTOR
constexpr int kFrameMission = 2;             // MAV_FRAME_MISSION (no position)
constexpr int kFrameRelativeAltitude = 3;    // MAV_FRAME_GLOBAL_RELATIVE_ALT
constexpr int kAltitudeModeRelative = 1;     // QGC: altitude above home
constexpr double kPositionToleranceM = 0.01; // how exactly a WGS84 waypoint must map back

double normalisedLongitude(double lon) {
  while (lon > 180.0) lon -= 360.0;
  while (lon <= -180.0) lon += 360.0;
  return lon;
}

/// A WGS84 position of a local point, checked by mapping it back: a point too far from the
/// origin for the local frame (or an origin at a pole) is refused rather than misplaced.
GeoPoint placed(Point local, GeoPoint origin, const std::string& what) {
  GeoPoint p = geodesy::fromLocal(local, origin);
  const Point back = geodesy::toLocal(p, origin);
  if (!std::isfinite(p.latDeg) || !std::isfinite(p.lonDeg) || std::abs(p.latDeg) > 90.0 ||
      std::hypot(back.x - local.x, back.y - local.y) > kPositionToleranceM)
    throw InputError("--origin", "", fmt::format("{},{}", origin.latDeg, origin.lonDeg),
                     fmt::format("cannot place {} ({:.1f} m east, {:.1f} m north of the depot) in WGS84: too far from the "
                                 "origin for a local east-north frame, or the origin is at a pole", what, local.x, local.y));
  p.lonDeg = normalisedLongitude(p.lonDeg);
  return p;
}

OrderedJson simpleItem(int jumpId, int command, int frame, std::array<OrderedJson, 7> params, double altitude, bool positioned) {
  OrderedJson item;
  if (positioned) {
    item["AMSLAltAboveTerrain"] = nullptr;
    item["Altitude"] = altitude;
    item["AltitudeMode"] = kAltitudeModeRelative;
  }
  item["autoContinue"] = true;
  item["command"] = command;
  item["doJumpId"] = jumpId;
  item["frame"] = frame;
  item["params"] = OrderedJson::array();
  for (OrderedJson& p : params) item["params"].push_back(std::move(p));
  item["type"] = "SimpleItem";
  return item;
}

/// QGC's fence polygons (QGCFencePolygon, version 1): {"inclusion", "polygon": [[lat, lon], …]}.
/// A zone's outer ring is an exclusion; QGC fences have no holes, and a courtyard is walled in by
/// its zone, so only the one holding the depot (and then every stop) is flown in: it becomes an
/// inclusion instead.
OrderedJson fencePolygons(const Scenario& scenario, const MissionGeometry& geometry) {
  OrderedJson polygons = OrderedJson::array();
  auto fence = [&](const std::vector<GeoPoint>& ring, bool inclusion) {
    OrderedJson corners = OrderedJson::array();
    for (const GeoPoint& p : ring) corners.push_back({p.latDeg, p.lonDeg});
    OrderedJson polygon;
    polygon["inclusion"] = inclusion;
    polygon["polygon"] = std::move(corners);
    polygon["version"] = 1;
    polygons.push_back(std::move(polygon));
  };
  for (std::size_t z = 0; z < scenario.noFlyZones.size(); ++z) {
    const NoFlyZone& zone = scenario.noFlyZones[z];
    std::size_t courtyard = 0;  // 1 + the hole holding the depot, or 0
    for (std::size_t h = 0; h < zone.holes.size() && courtyard == 0; ++h)
      if (autowpt::geometry::insideRing(scenario.depot, zone.holes[h])) courtyard = h + 1;
    fence(geometry.zones[z][courtyard], courtyard != 0);
  }
  return polygons;
}

}  // namespace

GeoPoint parseLatLon(const std::string& text, const std::string& option) {
  const std::size_t comma = text.find(',');
  auto bad = [&](const std::string& why) { return InputError(option, "", printableValue(text), why); };
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
    throw bad("must be LAT,LON in degrees (e.g. 28.18,112.94)");
  auto number = [&](const std::string& part, double limit, const char* name) {
    // Plain decimal degrees only: strtod would also take hex (0x1C), "inf" and leading blanks.
    if (part.empty() || part.find_first_not_of("+-.0123456789eE") != std::string::npos)
      throw bad(fmt::format("its {} is not a decimal number", name));
    char* end = nullptr;
    const double value = std::strtod(part.c_str(), &end);
    if (end != part.c_str() + part.size() || !std::isfinite(value))
      throw bad(fmt::format("its {} is not a decimal number", name));
    if (std::abs(value) > limit) throw bad(fmt::format("its {} must lie within ±{} degrees", name, limit));
    return value;
  };
  return {number(text.substr(0, comma), 90.0, "latitude"), number(text.substr(comma + 1), 180.0, "longitude")};
}

MissionGeometry missionGeometry(const Scenario& scenario, const std::optional<GeoPoint>& origin) {
  if (scenario.isGeodetic() && origin)
    throw InputError("--origin", "", fmt::format("{},{}", origin->latDeg, origin->lonDeg),
                     "is only for planar scenarios: this one has lat/lon positions, which the missions use");
  if (!scenario.isGeodetic() && !origin)
    throw InputError("--origin", "", "", "is required with --qgc for a planar scenario: give the depot's position as LAT,LON");
  MissionGeometry geometry;
  geometry.depot = scenario.isGeodetic() ? *scenario.depotGeo : *origin;
  geometry.depotLocal = scenario.depot;
  geometry.iotds.reserve(scenario.iotds.size());
  for (const Iotd& iotd : scenario.iotds) {
    if (iotd.geo) {
      geometry.iotds.push_back(*iotd.geo);
      continue;
    }
    const Point local{iotd.position.x - scenario.depot.x, iotd.position.y - scenario.depot.y};
    geometry.iotds.push_back(placed(local, geometry.depot, "IoTD " + printableValue(iotd.id)));
  }
  for (const NoFlyZone& zone : scenario.noFlyZones) {
    if (!zone.geo.empty()) {
      geometry.zones.push_back(zone.geo);
      continue;
    }
    std::vector<std::vector<GeoPoint>> rings;
    auto ring = [&](const Ring& corners) {
      std::vector<GeoPoint> out;
      for (const Point& p : corners)
        out.push_back(placed({p.x - scenario.depot.x, p.y - scenario.depot.y}, geometry.depot, "no-fly zone " + printableValue(zone.name)));
      rings.push_back(std::move(out));
    };
    ring(zone.outer);
    for (const Ring& hole : zone.holes) ring(hole);
    geometry.zones.push_back(std::move(rings));
  }
  return geometry;
}

GeoPoint MissionGeometry::place(Point scenarioPoint) const {
  return placed({scenarioPoint.x - depotLocal.x, scenarioPoint.y - depotLocal.y}, depot, "a detour's waypoint");
}

std::vector<QgcPlanFile> writeQgcPlans(const Scenario& scenario, const PlanReport& report, const MissionGeometry& geometry) {
  const double altitude = scenario.uav.altitudeM, speed = scenario.uav.speedMps;
  std::vector<QgcPlanFile> files;
  for (const RouteReport& route : report.routes) {
    OrderedJson items = OrderedJson::array();
    int jumpId = 1;
    const GeoPoint home = geometry.depot;
    // Take off straight up over the depot; QGC writes NaN (null) for "keep the current yaw".
    items.push_back(simpleItem(jumpId++, kMavCmdNavTakeoff, kFrameRelativeAltitude,
                               {0, 0, 0, nullptr, home.latDeg, home.lonDeg, altitude}, altitude, true));
    // The energy model assumes the plan's flight speed v: ground speed (type 1), throttle unchanged.
    items.push_back(simpleItem(jumpId++, kMavCmdDoChangeSpeed, kFrameMission, {1, speed, -1, 0, 0, 0, 0}, 0.0, false));
    // A detour round a no-fly zone: its waypoints, flown through without a hold.
    auto detour = [&](std::size_t leg) {
      for (const Point& p : route.viaOf(leg)) {
        const GeoPoint at = geometry.place(p);
        items.push_back(simpleItem(jumpId++, kMavCmdNavWaypoint, kFrameRelativeAltitude, {0, 0, 0, nullptr, at.latDeg, at.lonDeg, altitude},
                                   altitude, true));
      }
    };
    for (std::size_t k = 0; k < route.stops.size(); ++k) {
      const StopReport& stop = route.stops[k];
      detour(k);
      const GeoPoint at = geometry.iotds[stop.iotd];
      // param1: hold (hover) time, s; acceptance and pass radius 0 (firmware default); yaw unchanged.
      items.push_back(simpleItem(jumpId++, kMavCmdNavWaypoint, kFrameRelativeAltitude,
                                 {stop.wptSeconds + stop.collectSeconds, 0, 0, nullptr, at.latDeg, at.lonDeg, altitude},
                                 altitude, true));
    }
    detour(route.stops.size());
    items.push_back(simpleItem(jumpId++, kMavCmdNavReturnToLaunch, kFrameMission, {0, 0, 0, 0, 0, 0, 0}, 0.0, false));

    OrderedJson mission;
    mission["cruiseSpeed"] = speed;
    mission["firmwareType"] = kFirmwarePx4;
    mission["globalPlanAltitudeMode"] = kAltitudeModeRelative;
    mission["hoverSpeed"] = speed;
    mission["items"] = std::move(items);
    // Home altitude is AMSL in QGC; the scenario has no terrain, so the depot is at 0 m.
    mission["plannedHomePosition"] = OrderedJson::array({home.latDeg, home.lonDeg, 0});
    mission["vehicleType"] = kVehicleMultirotor;
    mission["version"] = 2;

    OrderedJson plan;
    plan["fileType"] = "Plan";
    plan["geoFence"] = {{"circles", OrderedJson::array()}, {"polygons", fencePolygons(scenario, geometry)}, {"version", 2}};
    plan["groundStation"] = "QGroundControl";
    plan["mission"] = std::move(mission);
    plan["rallyPoints"] = {{"points", OrderedJson::array()}, {"version", 2}};
    plan["version"] = 1;
    files.push_back({fmt::format("uav-{}.plan", route.uav), dumpReadable(plan) + "\n"});
  }
  return files;
}

}  // namespace autowpt::io
