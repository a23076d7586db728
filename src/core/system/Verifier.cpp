#include "system/Verifier.h"

#include <fmt/format.h>

#include <cmath>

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
  for (std::size_t r = 0; r < claimed.routes.size(); ++r) {
    const RouteReport& route = claimed.routes[r];
    const std::string uav = fmt::format("UAV {}", route.uav);
    if (route.stops.empty()) {
      check.add(uav + " serves no IoTD");
      continue;
    }
    // Fly depot → stops → depot in straight lines at constant altitude.
    double distance = 0.0, routeHoverJ = 0.0, hoverS = 0.0, dataBits = 0.0;
    Point at = scenario.depot;
    for (std::size_t k = 0; k < route.stops.size(); ++k) {
      const StopReport& stop = route.stops[k];
      const Iotd& iotd = scenario.iotds[stop.iotd];
      distance += scenario.distance(at, iotd.position);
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
    distance += scenario.distance(at, scenario.depot);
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
  for (std::size_t r = 0; r < plan.routes.size(); ++r) {
    RouteReport route;
    route.uav = static_cast<int>(r) + 1;
    for (std::size_t iotd : plan.routes[r].iotds) route.stops.push_back({iotd, 0, 0, 0});
    bare.routes.push_back(std::move(route));
  }
  return verifyPlan(scenario, bare, /*checkFigures=*/false);
}

}  // namespace autowpt
