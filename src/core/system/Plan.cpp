#include "system/Plan.h"

namespace autowpt {

Plan PlanReport::plan() const {
  Plan result;
  result.solver = solver;
  result.model = model;
  result.computeMs = computeMs;
  result.timeLimitS = timeLimitS;
  result.interrupted = interrupted;
  for (const RouteReport& route : routes) {
    Route r;
    for (const StopReport& stop : route.stops) r.iotds.push_back(stop.iotd);
    result.routes.push_back(std::move(r));
  }
  return result;
}

const std::vector<Point>& RouteReport::viaOf(std::size_t leg) const {
  static const std::vector<Point> straight;
  return leg < via.size() ? via[leg] : straight;
}

double routeDistance(const ProblemData& problem, const std::vector<std::size_t>& iotds) {
  if (iotds.empty()) return 0.0;
  double length = problem.distanceToDepot(iotds.front()) + problem.distanceToDepot(iotds.back());
  for (std::size_t k = 1; k < iotds.size(); ++k) length += problem.distance(iotds[k - 1], iotds[k]);
  return length;
}

PlanReport evaluatePlan(const ProblemData& problem, const Plan& plan) {
  const EnergyModel& energy = problem.energyModel();
  PlanReport report;
  report.scenarioName = problem.scenario().name;
  report.solver = plan.solver;
  report.model = plan.model;
  report.computeMs = plan.computeMs;
  report.timeLimitS = plan.timeLimitS;
  report.interrupted = plan.interrupted;
  report.uavCount = static_cast<int>(plan.routes.size());
  report.makespanS = 0.0;
  for (std::size_t r = 0; r < plan.routes.size(); ++r) {
    const Route& route = plan.routes[r];
    RouteReport out;
    out.uav = static_cast<int>(r) + 1;
    out.distanceM = routeDistance(problem, route.iotds);
    double hoverJ = 0.0, hoverS = 0.0, dataBits = 0.0;
    for (std::size_t iotd : route.iotds) {
      const ServiceTimes& s = problem.service(iotd);
      out.stops.push_back({iotd, s.wptSeconds, s.collectSeconds, s.energyJ});
      hoverJ += s.energyJ;
      hoverS += s.wptSeconds + s.collectSeconds;
      dataBits += problem.dataBits(iotd);
    }
    const double flightJ = energy.flightEnergy(out.distanceM);
    out.energyJ = flightJ + hoverJ;
    out.dataMb = units::bitsToMb(dataBits);
    out.durationS = energy.flightSeconds(out.distanceM) + hoverS;
    out.makespanS = out.durationS;
    if (problem.clearPaths() && !route.iotds.empty()) {
      // The path of each leg that detours round a zone, for the plan file and the verifier.
      std::size_t from = ProblemData::kDepot;
      for (std::size_t iotd : route.iotds) {
        out.via.push_back(problem.detour(from, iotd));
        from = iotd;
      }
      out.via.push_back(problem.detour(from, ProblemData::kDepot));
      bool straight = true;
      for (const auto& leg : out.via) straight = straight && leg.empty();
      if (straight) out.via.clear();
    }
    report.makespanS = std::max(report.makespanS.value_or(0.0), out.durationS);
    report.flightEnergyJ += flightJ;
    report.hoverEnergyJ += hoverJ;
    report.totalDistanceM += out.distanceM;
    report.routes.push_back(std::move(out));
  }
  report.totalEnergyJ = report.flightEnergyJ + report.hoverEnergyJ;
  return report;
}

}  // namespace autowpt
