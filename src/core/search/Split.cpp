#include "search/Split.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace autowpt::search {

std::vector<Route> splitTour(const ProblemData& problem, const std::vector<std::size_t>& tour) {
  const std::size_t n = tour.size();
  if (n == 0) return {};
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // best[k]: least flight distance of the first k IoTDs of the tour as whole routes; routes[k]
  // how many routes that takes (ties: fewer); from[k] where the last of those routes starts.
  // The hover energy is the same for every split, so distance alone decides.
  std::vector<double> best(n + 1, kInf);
  std::vector<std::size_t> routes(n + 1, 0), from(n + 1, 0);
  best[0] = 0.0;
  const double perMetre = problem.flightJoulesPerMetre();
  const double battery = problem.batteryJ(), storage = problem.storageBits();
  for (std::size_t i = 0; i < n; ++i) {
    if (best[i] == kInf) continue;
    double bits = 0.0, usedJ = 0.0, path = 0.0, worstJ = 0.0;
    for (std::size_t j = i; j < n; ++j) {
      const std::size_t v = tour[j];
      bits += problem.dataBits(v);
      if (bits > storage) break;  // storage only fills: no longer route fits either
      const double hop = j == i ? problem.distanceToDepot(v) : problem.distance(tour[j - 1], v);
      path += hop;
      usedJ += perMetre * hop + problem.hoverEnergy(v);
      // The mask's rule at this stop: what is used, plus the way home, within the battery.
      worstJ = std::max(worstJ, usedJ + perMetre * problem.distanceToDepot(v));
      if (worstJ > battery) break;  // the running maximum only grows
      const double total = best[i] + path + problem.distanceToDepot(v);
      const std::size_t count = routes[i] + 1;
      // Ties within round-off go to fewer routes, then to the earlier cut.
      const double slack = 1e-12 * std::max(1.0, total);
      if (total < best[j + 1] - slack || (total <= best[j + 1] + slack && count < routes[j + 1])) {
        best[j + 1] = total;
        routes[j + 1] = count;
        from[j + 1] = i;
      }
    }
  }
  if (best[n] == kInf) throw std::logic_error("splitTour: some IoTD fits no route of its own");
  std::vector<Route> out(routes[n]);
  for (std::size_t k = n, r = routes[n]; k > 0; k = from[k]) {
    Route& route = out[--r];
    route.iotds.assign(tour.begin() + static_cast<std::ptrdiff_t>(from[k]), tour.begin() + static_cast<std::ptrdiff_t>(k));
  }
  return out;
}

Plan splitPlan(const ProblemData& problem, const Plan& plan) {
  std::vector<std::size_t> tour;
  tour.reserve(problem.size());
  for (const Route& route : plan.routes) tour.insert(tour.end(), route.iotds.begin(), route.iotds.end());
  Plan out = plan;
  out.routes = splitTour(problem, tour);
  return out;
}

}  // namespace autowpt::search
