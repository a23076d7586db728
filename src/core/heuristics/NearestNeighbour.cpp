#include "heuristics/NearestNeighbour.h"

#include <limits>
#include <stdexcept>

namespace autowpt::heuristics {

Plan solveNearestNeighbour(const ProblemData& problem) {
  const std::size_t n = problem.size();
  const double flightJPerM = problem.flightJoulesPerMetre();
  std::vector<bool> served(n, false);
  std::size_t servedCount = 0;
  Plan plan;
  plan.solver = "nearest";

  while (servedCount < n) {
    Route route;
    double batteryLeftJ = problem.batteryJ();
    double storageLeftBits = problem.storageBits();
    Point at = problem.depot();
    for (;;) {
      std::size_t best = n;
      double bestDistance = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i) {
        if (served[i] || problem.dataBits(i) > storageLeftBits) continue;
        const double d = problem.scenario().distance(at, problem.position(i));
        if (d >= bestDistance) continue;
        const double needJ = flightJPerM * (d + problem.distanceToDepot(i)) + problem.hoverEnergy(i);
        if (batteryLeftJ - needJ < 0.0) continue;
        best = i;
        bestDistance = d;
      }
      if (best == n) break;  // nothing fits: back to the depot
      served[best] = true;
      ++servedCount;
      route.iotds.push_back(best);
      batteryLeftJ -= flightJPerM * bestDistance + problem.hoverEnergy(best);
      storageLeftBits -= problem.dataBits(best);
      at = problem.position(best);
    }
    // validateScenario guarantees every IoTD fits a fresh UAV, so a route is never empty.
    if (route.iotds.empty()) throw std::logic_error("nearest: an IoTD fits no fresh UAV");
    plan.routes.push_back(std::move(route));
  }
  return plan;
}

}  // namespace autowpt::heuristics
