#include "search/Improver.h"

#include <algorithm>
#include <chrono>
#include <limits>

namespace autowpt::search {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Removes a client and the routed clients nearest to it.
std::vector<int> ruin(SearchSolution& s, const std::vector<std::vector<int>>& neighbours, int count, Rng& rng) {
  const int n = s.data().numClients();
  const int seed = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(n)));
  std::vector<int> removed{seed};
  for (int v : neighbours[static_cast<std::size_t>(seed)]) {
    if (static_cast<int>(removed.size()) >= count) break;
    removed.push_back(v);
  }
  s.removeClients(removed);
  return removed;
}

/// String removal after Christiaens and Vanden Berghe (2020), "Slack induction by string
/// removals": from a random client, the routes of it and of its nearest neighbours each lose one
/// string of consecutive clients that holds that neighbour, of a random length up to the mean
/// route's, until `count` are out.
std::vector<int> ruinStrings(SearchSolution& s, const std::vector<std::vector<int>>& neighbours, int count, Rng& rng) {
  const int n = s.data().numClients();
  const int seed = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(n)));
  int routed = 0, routes = 0;
  for (int r = 0; r < s.numRoutes(); ++r)
    if (s.route(r).numClients() > 0) routed += s.route(r).numClients(), ++routes;
  const int meanRoute = std::max(1, routes > 0 ? routed / routes : 1);
  std::vector<int> removed;
  std::vector<char> routeTaken(static_cast<std::size_t>(s.numRoutes()), 0);
  std::vector<int> around{seed};
  around.insert(around.end(), neighbours[static_cast<std::size_t>(seed)].begin(), neighbours[static_cast<std::size_t>(seed)].end());
  for (int v : around) {
    const int left = count - static_cast<int>(removed.size());
    if (left <= 0) break;
    const int r = s.routeOf(v);
    if (r < 0 || routeTaken[static_cast<std::size_t>(r)]) continue;
    routeTaken[static_cast<std::size_t>(r)] = 1;
    const SearchRoute& route = s.route(r);
    const int length = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(std::min({route.numClients(), meanRoute, left}))));
    // The string's first position, so that it holds v: from max(1, p − length + 1) to min(p, last − length + 1).
    const int p = s.positionOf(v), lo = std::max(1, p - length + 1), hi = std::min(p, route.numClients() - length + 1);
    const int first = lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo + 1)));
    for (int k = first; k < first + length; ++k) removed.push_back(route.at(k));
  }
  s.removeClients(removed);
  return removed;
}

/// Inserts each client at its cheapest feasible position next to one of its neighbours or at
/// either end of any route; a new route where nothing fits.
void recreate(SearchSolution& s, std::vector<int> clients, const std::vector<std::vector<int>>& neighbours, Rng& rng) {
  const SearchData& data = s.data();
  for (std::size_t i = clients.size(); i > 1; --i) std::swap(clients[i - 1], clients[rng.below(i)]);
  for (int u : clients) {
    double bestDelta = std::numeric_limits<double>::infinity();
    int bestRoute = -1, bestAfter = -1;
    auto consider = [&](int r, int after) {
      const SearchRoute& route = s.route(r);
      if (after < 0 || after >= route.endPosition()) return;
      const int a = route.at(after), b = route.at(after + 1);
      const double delta = data.distance(a, u) + data.distance(u, b) - data.distance(a, b);
      if (delta >= bestDelta) return;
      const Segment whole = route.whole();
      if (!data.fits({0, 0, whole.distanceM + delta, whole.dataBits + data.dataBits(u), whole.hoverJ + data.hoverJ(u)})) return;
      bestDelta = delta;
      bestRoute = r;
      bestAfter = after;
    };
    for (int v : neighbours[static_cast<std::size_t>(u)]) {
      if (!s.isRouted(v)) continue;
      consider(s.routeOf(v), s.positionOf(v));
      consider(s.routeOf(v), s.positionOf(v) - 1);
    }
    for (int r = 0; r < s.numRoutes(); ++r) {
      if (s.route(r).numClients() == 0) continue;
      consider(r, 0);
      consider(r, s.route(r).endPosition() - 1);
    }
    if (bestRoute < 0) {
      s.addRoute({u});
    } else {
      s.setRoute(bestRoute, spliceVisits(s.route(bestRoute), bestAfter + 1, bestAfter, {u}));
    }
  }
}

bool isFeasible(const SearchSolution& s) {
  for (int r = 0; r < s.numRoutes(); ++r)
    if (!s.data().fits(s.route(r).whole())) return false;
  return true;
}

/// Twice the mean distance from an IoTD to its nearest neighbour, as energy: what moving one
/// IoTD to another route typically costs. Scales the storage penalty.
double typicalDetourJ(const SearchData& data, const std::vector<std::vector<int>>& neighbours) {
  double sum = 0.0;
  int count = 0;
  for (int u = 1; u <= data.numClients(); ++u)
    if (!neighbours[static_cast<std::size_t>(u)].empty()) {
      sum += data.distance(u, neighbours[static_cast<std::size_t>(u)].front());
      ++count;
    }
  return count ? 2.0 * data.flightJoulesPerMetre() * sum / count : 1.0;
}

double meanDataBits(const SearchData& data) {
  double sum = 0.0;
  for (int u = 1; u <= data.numClients(); ++u) sum += data.dataBits(u);
  return data.numClients() ? sum / data.numClients() : 0.0;
}

}  // namespace

Plan joinRoutesAtTheDepot(const ProblemData& problem, Plan plan) {
  constexpr double kAtDepotM = 1e-9;
  struct Totals {
    double metres = 0.0, bits = 0.0, hoverJ = 0.0;
  };
  auto totals = [&](const Route& route) {
    Totals t;
    for (std::size_t k = 0; k < route.iotds.size(); ++k) {
      const std::size_t i = route.iotds[k];
      t.bits += problem.dataBits(i);
      t.hoverJ += problem.hoverEnergy(i);
      t.metres += k == 0 ? problem.distanceToDepot(i) : problem.distance(route.iotds[k - 1], i);
    }
    if (!route.iotds.empty()) t.metres += problem.distanceToDepot(route.iotds.back());
    return t;
  };
  auto atDepot = [&](std::size_t i) { return problem.distanceToDepot(i) <= kAtDepotM; };
  std::vector<Totals> sums;
  for (const Route& route : plan.routes) sums.push_back(totals(route));
  const double perMetre = problem.flightJoulesPerMetre();
  for (std::size_t a = 0; a < plan.routes.size(); ++a) {
    const Route& ra = plan.routes[a];
    if (ra.iotds.empty() || !(atDepot(ra.iotds.front()) || atDepot(ra.iotds.back()))) continue;
    for (std::size_t b = 0; b < plan.routes.size(); ++b) {
      Route& rb = plan.routes[b];
      if (b == a || rb.iotds.empty()) continue;
      const Totals joined{sums[a].metres + sums[b].metres, sums[a].bits + sums[b].bits, sums[a].hoverJ + sums[b].hoverJ};
      if (joined.bits > problem.storageBits() || perMetre * joined.metres + joined.hoverJ > problem.batteryJ() * (1.0 - 1e-12)) continue;
      // a's depot end meets b's depot arc: the two depot legs that go are a's zero leg and b's
      // leg, replaced by the same leg of b, so the distance is unchanged.
      std::vector<std::size_t> moved = ra.iotds;
      if (atDepot(moved.back())) {  // a … then b
        moved.insert(moved.end(), rb.iotds.begin(), rb.iotds.end());
      } else {  // b then a reversed, ending at the depot end
        std::reverse(moved.begin(), moved.end());
        moved.insert(moved.begin(), rb.iotds.begin(), rb.iotds.end());
      }
      rb.iotds = std::move(moved);
      sums[b] = joined;
      plan.routes[a].iotds.clear();
      sums[a] = Totals{};
      break;
    }
  }
  std::erase_if(plan.routes, [](const Route& route) { return route.iotds.empty(); });
  return plan;
}

Plan improvePlan(const ProblemData& problem, const Plan& start, const ImproveOptions& options, ImproveStats* stats) {
  const auto begin = Clock::now();
  const SearchData data(problem);
  ImproveStats local;
  ImproveStats& st = stats ? *stats : local;
  st = ImproveStats{};

  SearchSolution current(data, start);
  st.initialEnergyJ = current.energyJ();
  st.trace.emplace_back(0.0, st.initialEnergyJ);
  if (data.numClients() < 2) {
    Plan plan = current.toPlan();
    st.localOptimumEnergyJ = st.finalEnergyJ = st.initialEnergyJ;
    return plan;
  }
  Rng rng(options.seed);
  const bool timed = options.timeLimitSeconds > 0.0;
  // Every descent, the first included, stops at the deadline: the budget holds at any N.
  const auto deadline = timed ? begin + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.timeLimitSeconds))
                              : Clock::time_point::max();
  const auto neighbours = nearestNeighbours(data, options.neighbours);
  LocalSearch search(data, neighbours, options.moves);
  search.setDeadline(deadline);
  st.movesToLocalOptimum = search.run(current, rng);
  if (options.penalisedDescent && !search.stoppedAtDeadline()) {
    // From that optimum, a second descent that may cross infeasible plans: penalised search
    // with rising penalties until feasible, then strict search again. The better is kept.
    SearchSolution crossing = current;
    const double perBit = typicalDetourJ(data, neighbours) / std::max(1.0, meanDataBits(data));
    for (double factor : {0.2, 1.0, 10.0, 100.0, 1000.0}) {
      LocalSearchOptions penalised = options.moves;
      penalised.storagePenaltyJPerBit = factor * perBit;
      penalised.batteryPenalty = factor;
      LocalSearch penalisedSearch(data, neighbours, penalised);
      penalisedSearch.setDeadline(deadline);
      penalisedSearch.run(crossing, rng);
    }
    if (isFeasible(crossing)) {
      LocalSearch polish(data, neighbours, options.moves);
      polish.setDeadline(deadline);
      st.movesToLocalOptimum += polish.run(crossing, rng);
      if (crossing.energyJ() < current.energyJ() - 1e-9) current.restore(crossing);
    }
  }
  current.dropEmptyRoutes();
  st.peakRoutes = static_cast<std::size_t>(current.numRoutes());
  st.localOptimumEnergyJ = current.energyJ();
  st.secondsToLocalOptimum = secondsSince(begin);
  st.trace.emplace_back(st.secondsToLocalOptimum, st.localOptimumEnergyJ);

  double currentEnergy = st.localOptimumEnergyJ;
  SearchSolution best = current;
  double bestEnergy = currentEnergy;
  SearchSolution candidate = current;
  const int n = data.numClients();
  const int meanRoute = current.numRoutes() > 0 ? n / current.numRoutes() : n;
  const int automaticMax = std::clamp(meanRoute / 2, 12, 25);
  const int maxRemoved = std::max(1, std::min(options.maxRemoved > 0 ? options.maxRemoved : automaticMax, n / 2));
  const int minRemoved = std::max(1, std::min(options.minRemoved > 0 ? options.minRemoved : std::max(3, automaticMax / 5), maxRemoved));
  const bool counted = options.maxIterations != std::numeric_limits<std::size_t>::max();
  while ((timed || counted) && st.iterations < options.maxIterations) {
    const double elapsed = secondsSince(begin);
    if (timed && elapsed >= options.timeLimitSeconds) break;
    const double progress = timed ? elapsed / options.timeLimitSeconds
                                  : static_cast<double>(st.iterations) / static_cast<double>(options.maxIterations);
    ++st.iterations;

    candidate.restore(current);
    const int count = minRemoved + static_cast<int>(rng.below(static_cast<std::uint64_t>(maxRemoved - minRemoved + 1)));
    const bool strings = options.ruin == RuinKind::Strings || (options.ruin == RuinKind::Mixed && rng.below(2) == 0);
    std::vector<int> removed = strings ? ruinStrings(candidate, search.neighbours(), count, rng) : ruin(candidate, search.neighbours(), count, rng);
    recreate(candidate, std::move(removed), search.neighbours(), rng);
    search.runAroundChanges(candidate, rng);
    // Routes the search emptied go: kept, they pile up over iterations and every later pass
    // (and SWAP*'s route-pair memory) grows with them.
    st.peakRoutes = std::max(st.peakRoutes, static_cast<std::size_t>(candidate.numRoutes()));
    candidate.dropEmptyRoutes();
    const double energy = candidate.energyJ();
    // Threshold accepting: a slightly worse plan may be taken early on, never late. The
    // threshold falls with the square of the time left (on the tuning scenarios, better than
    // a linear fall at N = 1000 and no worse on the paper preset).
    const double left = 1.0 - progress;
    if (energy < currentEnergy + options.initialThreshold * left * left * currentEnergy) {
      current.restore(candidate);
      currentEnergy = energy;
      if (energy < bestEnergy - 1e-9) {
        best.restore(candidate);
        bestEnergy = energy;
        st.trace.emplace_back(secondsSince(begin), bestEnergy);
      }
    }
  }
  st.finalEnergyJ = bestEnergy;
  st.seconds = secondsSince(begin);
  return joinRoutesAtTheDepot(problem, best.toPlan());
}

}  // namespace autowpt::search
