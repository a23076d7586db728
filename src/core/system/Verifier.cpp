#include "system/Verifier.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "geometry/ClearPaths.h"
#include "geometry/Zones.h"

#include "system/EnergyModel.h"

namespace autowpt {

namespace {

bool close(double stated, double actual) {
  return std::abs(stated - actual) <= 1e-6 + kFigureTolerance * std::abs(actual);
}

class Checker {
 public:
  Checker(const Scenario& scenario, Verification& out) : scenario_(scenario), out_(out) {}

  void figure(const std::string& what, double stated, double actual) {
    if (!close(stated, actual))
      add(fmt::format("{} is stated as {} but is {}", what, stated, actual));
  }
  void add(std::string violation) { out_.violations.push_back(std::move(violation)); }
  std::string idOf(std::size_t iotd) const {
    return iotd < scenario_.iotds.size() ? "\"" + scenario_.iotds[iotd].id + "\""
                                         : fmt::format("#{}", iotd);
  }

 private:
  const Scenario& scenario_;
  Verification& out_;
};

/// Whether the segment a–b keeps the clearance from every zone, recomputed from the zones'
/// corners with the exact predicates alone (none of the path finder's code).
class ZoneCheck {
 public:
  explicit ZoneCheck(const Scenario& scenario) : scenario_(scenario) {
    for (const NoFlyZone& zone : scenario.noFlyZones) boxes_.push_back(geometry::grownBox(zone, scenario.clearanceM));
  }
  /// The zone the segment enters or comes within the clearance of, or null.
  const NoFlyZone* violated(Point a, Point b) const {
    const double c = scenario_.clearanceM, slack = c * 1e-9 + 1e-9;
    for (std::size_t z = 0; z < boxes_.size(); ++z) {
      const auto& [lo, hi] = boxes_[z];
      if (std::max(a.x, b.x) < lo.x || std::min(a.x, b.x) > hi.x || std::max(a.y, b.y) < lo.y || std::min(a.y, b.y) > hi.y) continue;
      const NoFlyZone& zone = scenario_.noFlyZones[z];
      if (geometry::legEntersZone(a, b, zone)) return &zone;
      if (c == 0.0) continue;
      auto near = [&](const Ring& ring) {
        for (std::size_t k = 0; k < ring.size(); ++k) {
          const Point p = ring[k], q = ring[(k + 1) % ring.size()];
          const double d = geometry::segmentsTouch(a, b, p, q)
                               ? 0.0
                               : std::min({geometry::distanceToSegment(a, p, q), geometry::distanceToSegment(b, p, q),
                                           geometry::distanceToSegment(p, a, b), geometry::distanceToSegment(q, a, b)});
          if (d < c - slack) return true;
        }
        return false;
      };
      if (near(zone.outer)) return &zone;
      for (const Ring& hole : zone.holes)
        if (near(hole)) return &zone;
    }
    return nullptr;
  }

 private:
  const Scenario& scenario_;
  std::vector<std::pair<Point, Point>> boxes_;
};

double length(Point a, Point b) { return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y)); }

}  // namespace

Verification verifyPlan(const Scenario& scenario, const PlanReport& claimed, bool checkFigures) {
  Verification result;
  Checker check(scenario, result);
  const EnergyModel energy(scenario.uav, scenario.radio);
  const double batteryJ = scenario.uav.batteryJoules();
  const double storageBits = scenario.uav.storageBits();
  const std::size_t n = scenario.iotds.size();

  // Coverage: each IoTD exactly once.
  std::vector<int> timesServed(n, 0);
  for (const RouteReport& route : claimed.routes)
    for (const StopReport& stop : route.stops) {
      if (stop.iotd >= n) {
        check.add(fmt::format("UAV {} visits IoTD index {}, which the scenario does not have",
                              route.uav, stop.iotd));
        continue;
      }
      if (++timesServed[stop.iotd] == 2)
        check.add(fmt::format("IoTD {} is served more than once", check.idOf(stop.iotd)));
    }
  std::size_t missing = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (timesServed[i] == 0 && ++missing <= 10)
      check.add(fmt::format("IoTD {} is not served by any UAV", check.idOf(i)));
  if (missing > 10) check.add(fmt::format("{} IoTDs in all are not served", missing));
  if (!result.ok()) return result;

  double totalDistance = 0.0, flightJ = 0.0, hoverJ = 0.0, makespan = 0.0;
  std::optional<ZoneCheck> zones;
  if (scenario.hasNoFlyZones()) zones.emplace(scenario);
  for (std::size_t r = 0; r < claimed.routes.size(); ++r) {
    const RouteReport& route = claimed.routes[r];
    const std::string uav = fmt::format("UAV {}", route.uav);
    if (route.stops.empty()) {
      check.add(uav + " serves no IoTD");
      continue;
    }
    // Fly depot → stops → depot at constant altitude: straight legs, or round no-fly zones
    // along the waypoints the plan states, every segment clear of every zone.
    double distance = 0.0, routeHoverJ = 0.0, hoverS = 0.0, dataBits = 0.0;
    Point at = scenario.depot;
    // Waypoints are flown round zones only: a plan that states them for a field without zones
    // says something its figures (straight legs) do not.
    if (!zones && !route.via.empty()) check.add(fmt::format("{} states detour waypoints, but the scenario has no no-fly zones", uav));
    if (route.via.size() > route.stops.size() + 1) check.add(fmt::format("{} states waypoints for more legs than it flies", uav));
    auto fly = [&](std::size_t leg, Point to, const std::string& toWhat) {
      if (!zones) {
        distance += scenario.distance(at, to);
        return;
      }
      Point from = at;
      std::vector<Point> polyline = route.viaOf(leg);
      polyline.push_back(to);
      for (const Point& p : polyline) {
        if (const NoFlyZone* zone = zones->violated(from, p))
          check.add(fmt::format("{} flies from ({:.2f}, {:.2f}) to ({:.2f}, {:.2f}) on its way to {} through no-fly zone \"{}\" or within "
                                "its clearance of {} m",
                                uav, from.x, from.y, p.x, p.y, toWhat, zone->name, scenario.clearanceM));
        distance += length(from, p);
        from = p;
      }
    };
    for (std::size_t k = 0; k < route.stops.size(); ++k) {
      const StopReport& stop = route.stops[k];
      const Iotd& iotd = scenario.iotds[stop.iotd];
      fly(k, iotd.position, "IoTD " + check.idOf(stop.iotd));
      at = iotd.position;
      const ServiceTimes service = energy.service(iotd.dataBits());
      routeHoverJ += service.energyJ;
      hoverS += service.wptSeconds + service.collectSeconds;
      dataBits += iotd.dataBits();
      if (checkFigures) {
        const std::string where = fmt::format("{} stop {} (IoTD {})", uav, k + 1, check.idOf(stop.iotd));
        check.figure(where + " t_wpt_s", stop.wptSeconds, service.wptSeconds);
        check.figure(where + " t_collect_s", stop.collectSeconds, service.collectSeconds);
        check.figure(where + " energy_j", stop.energyJ, service.energyJ);
      }
    }
    fly(route.stops.size(), scenario.depot, "the depot");
    const double routeFlightJ = distance * scenario.uav.flightPowerW / scenario.uav.speedMps;
    const double routeEnergyJ = routeFlightJ + routeHoverJ;

    if (dataBits > storageBits * (1.0 + kCapacitySlack))
      check.add(fmt::format("{} collects {} MB, more than its storage of {} MB", uav,
                            units::bitsToMb(dataBits), scenario.uav.storageMb));
    if (routeEnergyJ > batteryJ * (1.0 + kCapacitySlack))
      check.add(fmt::format("{} needs {:.3f} J (flight {:.3f} J + hover {:.3f} J), more than its "
                            "battery of {:.3f} J",
                            uav, routeEnergyJ, routeFlightJ, routeHoverJ, batteryJ));
    if (checkFigures) {
      if (route.uav != static_cast<int>(r) + 1)
        check.add(fmt::format("route {} is numbered UAV {}", r + 1, route.uav));
      check.figure(uav + " distance_m", route.distanceM, distance);
      check.figure(uav + " energy_j", route.energyJ, routeEnergyJ);
      check.figure(uav + " data_mb", route.dataMb, units::bitsToMb(dataBits));
      check.figure(uav + " duration_s", route.durationS, distance / scenario.uav.speedMps + hoverS);
      if (route.makespanS) check.figure(uav + " makespan_s", *route.makespanS, distance / scenario.uav.speedMps + hoverS);
      makespan = std::max(makespan, distance / scenario.uav.speedMps + hoverS);
    }
    totalDistance += distance;
    flightJ += routeFlightJ;
    hoverJ += routeHoverJ;
  }

  if (checkFigures) {
    if (claimed.uavCount != static_cast<int>(claimed.routes.size()))
      check.add(fmt::format("uav_count is stated as {} but the plan has {} routes", claimed.uavCount,
                            claimed.routes.size()));
    check.figure("total_distance_m", claimed.totalDistanceM, totalDistance);
    check.figure("flight_energy_j", claimed.flightEnergyJ, flightJ);
    check.figure("hover_energy_j", claimed.hoverEnergyJ, hoverJ);
    check.figure("total_energy_j", claimed.totalEnergyJ, flightJ + hoverJ);
    if (claimed.makespanS) check.figure("makespan_s", *claimed.makespanS, makespan);
  }
  return result;
}

Verification verifyPlan(const Scenario& scenario, const Plan& plan) {
  PlanReport bare;
  // Round no-fly zones the oracle says where each detouring leg flies; whether that path is
  // clear is checked above as a stated one is.
  const auto paths = geometry::clearPathsOf(scenario);
  const std::size_t n = scenario.iotds.size();
  auto positionOf = [&](std::size_t iotd) { return iotd < n ? scenario.iotds[iotd].position : scenario.depot; };
  for (std::size_t r = 0; r < plan.routes.size(); ++r) {
    RouteReport route;
    route.uav = static_cast<int>(r) + 1;
    Point at = scenario.depot;
    for (std::size_t iotd : plan.routes[r].iotds) {
      route.stops.push_back({iotd, 0, 0, 0});
      if (paths) route.via.push_back(paths->detour(at, positionOf(iotd)));
      at = positionOf(iotd);
    }
    if (paths) route.via.push_back(paths->detour(at, scenario.depot));
    bare.routes.push_back(std::move(route));
  }
  return verifyPlan(scenario, bare, /*checkFigures=*/false);
}

}  // namespace autowpt
