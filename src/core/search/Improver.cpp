#include "search/Improver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "system/Parallel.h"

namespace autowpt::search {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Clock::time_point secondsAfter(Clock::time_point start, double seconds) {
  return start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

bool stopRequested(const ImproveOptions& options) { return options.stop && options.stop->load(std::memory_order_relaxed); }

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

/// Excess storage and battery priced in J (per bit, per J): what a penalised recreate pays.
struct ExcessPrice {
  double perBit = 0.0, perJ = 0.0;
};

/// Inserts each client at its cheapest feasible position next to one of its neighbours or at
/// either end of any route; a new route where nothing fits. With `excess`, every position is
/// allowed and priced by its extra energy plus the excess storage and battery it adds: nothing
/// opens a route, so the plan may come out infeasible (route elimination's start).
void recreate(SearchSolution& s, std::vector<int> clients, const std::vector<std::vector<int>>& neighbours, Rng& rng,
              const ExcessPrice* excess = nullptr) {
  const SearchData& data = s.data();
  auto priced = [&](const Segment& w) {
    return excess->perBit * std::max(0.0, w.dataBits - data.storageBits()) + excess->perJ * std::max(0.0, data.energyJ(w) - data.batteryJ());
  };
  for (std::size_t i = clients.size(); i > 1; --i) std::swap(clients[i - 1], clients[rng.below(i)]);
  for (int u : clients) {
    double bestCost = std::numeric_limits<double>::infinity();
    int bestRoute = -1, bestAfter = -1;
    auto consider = [&](int r, int after) {
      const SearchRoute& route = s.route(r);
      if (after < 0 || after >= route.endPosition()) return;
      const int a = route.at(after), b = route.at(after + 1);
      const Segment whole = route.whole();
      // Round no-fly zones a place that cannot win on the distances known or straight (below the
      // flown ones) is passed over without a path search: the same choice as with every
      // distance at hand (a–b is the route's own leg, known).
      if (!excess && data.flownRoundZones()) {
        const double least = data.atLeast(a, u) + data.atLeast(u, b) - data.distance(a, b);
        if (least >= bestCost || !data.fits({0, 0, whole.distanceM + least, whole.dataBits + data.dataBits(u), whole.hoverJ + data.hoverJ(u)}))
          return;
      }
      const double delta = data.distance(a, u) + data.distance(u, b) - data.distance(a, b);
      const Segment grown{0, 0, whole.distanceM + delta, whole.dataBits + data.dataBits(u), whole.hoverJ + data.hoverJ(u)};
      double cost = delta;
      if (excess) {
        cost = data.flightJoulesPerMetre() * delta + priced(grown) - priced(whole);
      } else if (delta >= bestCost || !data.fits(grown)) {
        return;
      }
      if (cost >= bestCost) return;
      bestCost = cost;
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

/// The moves of a penalised search: excess storage at `factor` × perBit J a bit, excess battery
/// at `factor` J a J.
LocalSearchOptions penalisedMoves(LocalSearchOptions moves, double factor, double perBit) {
  moves.storagePenaltyJPerBit = factor * perBit;
  moves.batteryPenalty = factor;
  return moves;
}

/// The spread of the perturbations' outcomes: the median |energy change| of the last
/// kWindow candidates whose energy differed from the current plan's.
class OutcomeSpread {
 public:
  void add(double change) {
    if (std::abs(change) <= 1e-9) return;  // the same plan again: says nothing of the spread
    if (window_.size() < kWindow) window_.push_back(std::abs(change));
    else window_[next_] = std::abs(change);
    next_ = (next_ + 1) % kWindow;
  }
  /// 0 until a few outcomes are in (nothing worse is accepted before).
  double median() const {
    if (window_.size() < 16) return 0.0;
    scratch_ = window_;
    auto middle = scratch_.begin() + static_cast<std::ptrdiff_t>(scratch_.size() / 2);
    std::nth_element(scratch_.begin(), middle, scratch_.end());
    return *middle;
  }

 private:
  static constexpr std::size_t kWindow = 256;
  std::vector<double> window_;
  mutable std::vector<double> scratch_;
  std::size_t next_ = 0;
};

/// The best distinct plans accepted so far (energies apart by more than a millijoule), best
/// first: where a stalled search restarts.
class Elite {
 public:
  explicit Elite(std::size_t size) : size_(size) {}
  void offer(const SearchSolution& s, double energy) {
    if (size_ == 0) return;
    if (members_.size() == size_ && energy >= members_.back().first) return;
    for (const auto& m : members_)
      if (std::abs(m.first - energy) <= 1e-3) return;
    auto at = std::find_if(members_.begin(), members_.end(), [&](const auto& m) { return energy < m.first; });
    members_.insert(at, {energy, s});
    if (members_.size() > size_) members_.pop_back();
  }
  bool empty() const { return members_.empty(); }
  const std::pair<double, SearchSolution>& draw(Rng& rng) const { return members_[rng.below(members_.size())]; }

 private:
  std::size_t size_;
  std::vector<std::pair<double, SearchSolution>> members_;
};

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

/// One fewer UAV, for instances whose routes are nearly full: a strict recreate cannot empty a
/// route there (each of its IoTDs fits nowhere else, so it reopens one), and a plan with 23
/// routes where 22 would do stays so (a 99 %-loaded CVRP instance kept 23 in 10 s). The
/// lighter of two random routes is emptied into the others at their cheapest places whatever
/// storage and battery say, penalised descents with rising penalties push the excess out, and a
/// strict descent polishes what is left. False when it ends infeasible (the candidate is then
/// rejected).
bool eliminateRoute(SearchSolution& s, std::vector<LocalSearch>& ladder, const ExcessPrice& firstPrice, LocalSearch& strict, Rng& rng) {
  int routes = 0;
  for (int r = 0; r < s.numRoutes(); ++r) routes += s.route(r).numClients() > 0;
  if (routes < 2) return false;
  auto randomRoute = [&] {
    while (true) {
      const int r = static_cast<int>(rng.below(static_cast<std::uint64_t>(s.numRoutes())));
      if (s.route(r).numClients() > 0) return r;
    }
  };
  int victim = randomRoute();
  const int other = randomRoute();
  if (s.route(other).whole().dataBits < s.route(victim).whole().dataBits) victim = other;
  const std::vector<int>& visits = s.route(victim).visits();
  std::vector<int> clients(visits.begin() + 1, visits.end() - 1);
  const long since = s.clock();
  s.removeClients(clients);
  recreate(s, std::move(clients), strict.neighbours(), rng, &firstPrice);
  for (std::size_t level = 0; level < ladder.size() && !isFeasible(s); ++level) {
    for (int r = 0; r < s.numRoutes(); ++r)
      if (!s.data().fits(s.route(r).whole())) s.touchRoute(r);
    ladder[level].runAroundChanges(s, rng);
  }
  if (!isFeasible(s)) return false;
  for (int r = 0; r < s.numRoutes(); ++r)
    if (s.route(r).modifiedAt() > since) s.touchRoute(r);
  strict.runAroundChanges(s, rng);
  return true;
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

namespace {

/// From the start's local optimum (`search` ran to it), with penalised_descent a second descent
/// that may cross infeasible plans: penalised search with rising penalties until feasible, then
/// strict search again; the better plan is kept in `current`. Returns the polish's moves.
std::size_t penalisedDescent(const SearchData& data, const std::vector<std::vector<int>>& neighbours, SearchSolution& current,
                             const ImproveOptions& options, double perBit, Clock::time_point deadline, Rng& rng) {
  SearchSolution crossing = current;
  const bool timed = options.timeLimitSeconds > 0.0;
  const auto penalisedDeadline =
      timed ? std::min(deadline, secondsAfter(Clock::now(), options.penalisedShare * options.timeLimitSeconds)) : deadline;
  for (double factor : {0.2, 1.0, 10.0, 100.0, 1000.0}) {
    LocalSearch penalisedSearch(data, neighbours, penalisedMoves(options.moves, factor, perBit));
    penalisedSearch.setDeadline(penalisedDeadline);
    penalisedSearch.setStopFlag(options.stop);
    penalisedSearch.run(crossing, rng);
  }
  if (!isFeasible(crossing)) return 0;
  LocalSearch polish(data, neighbours, options.moves);
  polish.setDeadline(penalisedDeadline);
  polish.setStopFlag(options.stop);
  const std::size_t moves = polish.run(crossing, rng);
  if (crossing.energyJ() < current.energyJ() - 1e-9) current.restore(crossing);
  return moves;
}

/// How many IoTDs one ruin removes, drawn from [min, max].
struct RuinSizes {
  int min = 1, max = 1;
};
RuinSizes ruinSizes(const ImproveOptions& options, int n, int routes) {
  const int meanRoute = routes > 0 ? n / routes : n;
  const int automaticMax = std::clamp(meanRoute / 2, 12, 25);
  RuinSizes r;
  r.max = std::max(1, std::min(options.maxRemoved > 0 ? options.maxRemoved : automaticMax, n / 2));
  r.min = std::max(1, std::min(options.minRemoved > 0 ? options.minRemoved : std::max(3, automaticMax / 5), r.max));
  return r;
}

/// Route elimination: its penalised descents, one search per penalty (each keeps its own
/// memory), and how often it has been tried and ended feasible. The first penalty is ten typical
/// detours per mean IoTD's excess data: at one, a descent merges the routes into a few overfull
/// ones (a depot leg saves more than the penalty costs) that no later penalty splits again, as no
/// empty route is left to split into.
struct Elimination {
  std::vector<LocalSearch> ladder;
  ExcessPrice firstPrice;
  double fewestRoutes = 0.0;  ///< no plan flies fewer UAVs than storage and hover energy alone need
  int tried = 0, feasible = 0;

  Elimination(const SearchData& data, const LocalSearch& search, const ImproveOptions& options, double perBit, Clock::time_point deadline) {
    const std::vector<double> factors = {10.0, 100.0, 1000.0};
    for (double factor : factors) {
      ladder.emplace_back(data, search.neighbours(), penalisedMoves(options.moves, factor, perBit));
      ladder.back().setDeadline(deadline);
      ladder.back().setStopFlag(options.stop);
    }
    firstPrice = ExcessPrice{factors.front() * perBit, factors.front()};
    double totalBits = 0.0, totalHoverJ = 0.0;
    for (int u = 1; u <= data.numClients(); ++u) totalBits += data.dataBits(u), totalHoverJ += data.hoverJ(u);
    fewestRoutes = std::max(std::ceil(totalBits / data.storageBits() - 1e-9), std::ceil(totalHoverJ / data.batteryJ() - 1e-9));
  }

  /// Whether this perturbation eliminates a route. Its penalised descents may cost 150 ordinary
  /// perturbations where displacing the excess takes long chains of moves: they get at most
  /// their share of the search's effort, and are tried as often as they pay: the rate falls with
  /// the share of them that end feasible (where bin packing is hard, 2 in 55 end feasible at 150
  /// perturbations' cost each; on a 99 %-full instance 80 in 90 do).
  bool chosen(int routes, const LocalSearch& search, const ImproveOptions& options, Rng& rng) const {
    std::size_t ladderWork = 0;
    for (const LocalSearch& l : ladder) ladderWork += l.work();
    const double effortShare = static_cast<double>(ladderWork) / static_cast<double>(std::max<std::size_t>(1, ladderWork + search.work()));
    const double rate = options.eliminationRate * (feasible + 1.0) / (tried + 2.0);
    return routes > fewestRoutes && effortShare <= options.eliminationEffort && rate > 0.0 && rng.uniform() < rate;
  }
};

/// One perturbation of `candidate` (a copy of the current plan, of `routes` routes): a route
/// elimination, or a ruin and recreate with a local search around the change. False: an
/// elimination that ended infeasible (the candidate is not to be judged).
bool perturb(SearchSolution& candidate, int routes, LocalSearch& search, Elimination& elimination, const ImproveOptions& options,
             RuinSizes sizes, Rng& rng) {
  if (elimination.chosen(routes, search, options, rng)) {
    ++elimination.tried;
    if (!eliminateRoute(candidate, elimination.ladder, elimination.firstPrice, search, rng)) return false;
    ++elimination.feasible;
    return true;
  }
  const int count = sizes.min + static_cast<int>(rng.below(static_cast<std::uint64_t>(sizes.max - sizes.min + 1)));
  const bool strings = options.ruin == RuinKind::Strings || (options.ruin == RuinKind::Mixed && rng.below(2) == 0);
  std::vector<int> removed = strings ? ruinStrings(candidate, search.neighbours(), count, rng) : ruin(candidate, search.neighbours(), count, rng);
  recreate(candidate, std::move(removed), search.neighbours(), rng);
  search.runAroundChanges(candidate, rng);
  return true;
}

/// Threshold accepting: how much worse than the current plan a candidate may be and still be
/// taken, a little early on, nothing late. The threshold falls with the square of the time left
/// (on the tuning scenarios, better than a linear fall at N = 1000 and no worse on the paper
/// preset); with spread_threshold it is a share of the recent outcomes' median (kept in `spread`).
double acceptedWorsening(const ImproveOptions& options, OutcomeSpread& spread, double currentEnergy, double energy, double progress) {
  const double left = 1.0 - progress;
  double threshold = options.initialThreshold * currentEnergy;
  if (options.spreadThreshold > 0.0) {  // the default path keeps no window
    spread.add(energy - currentEnergy);
    threshold = options.spreadThreshold * spread.median();
  }
  return threshold * left * left;
}

}  // namespace

ImproveOptions optionsForStart(const ImproveOptions& requested, const Plan& start) {
  ImproveOptions options = requested;
  std::size_t routed = 0, routes = 0;
  for (const Route& route : start.routes)
    if (!route.iotds.empty()) routed += route.iotds.size(), ++routes;
  if (routes == 0) return options;
  const double meanRoute = static_cast<double>(routed) / static_cast<double>(routes);
  if (meanRoute > requested.longRouteClients && requested.longRouteSwapStarNeighbours > 0)
    options.moves.swapStarNeighbours = std::min(options.moves.swapStarNeighbours, requested.longRouteSwapStarNeighbours);
  if (meanRoute <= requested.shortRouteClients && requested.shortRouteNeighbours > 0)
    options.neighbours = std::min(options.neighbours, requested.shortRouteNeighbours);
  return options;
}

namespace {

/// The share of the whole search's budget one run of the perturbation loop spans: each epoch of
/// a search on several threads continues the acceptance threshold's fall where the last ended.
struct Span {
  double from = 0.0, to = 1.0;
};

/// Ruin and recreate from the local optimum `current` until `begin` + options.timeLimitSeconds
/// (or options.maxIterations perturbations); returns the best plan seen. `trace`, when given,
/// gets every new best (seconds since `begin`, energy).
SearchSolution perturbFromLocalOptimum(const SearchData& data, SearchSolution& current, LocalSearch& search, const ImproveOptions& options,
                                       double perBit, Clock::time_point begin, Clock::time_point deadline, Span span, Rng& rng,
                                       ImproveStats& st, std::vector<std::pair<double, double>>* trace) {
  double currentEnergy = current.energyJ();
  SearchSolution best = current;
  double bestEnergy = currentEnergy;
  SearchSolution candidate = current;
  const int n = data.numClients();
  const RuinSizes sizes = ruinSizes(options, n, current.numRoutes());
  const bool timed = options.timeLimitSeconds > 0.0;
  const bool counted = options.maxIterations != std::numeric_limits<std::size_t>::max();
  // At the fewest routes storage and hover energy allow an elimination cannot succeed: not tried.
  Elimination elimination(data, search, options, perBit, deadline);
  OutcomeSpread spread;
  Elite elite(options.restartAfter > 0.0 ? static_cast<std::size_t>(std::max(1, options.eliteSize)) : 0);
  elite.offer(current, currentEnergy);
  const std::size_t stallLimit = static_cast<std::size_t>(std::max(1.0, std::ceil(options.restartAfter * n)));
  std::size_t sinceBest = 0;  // perturbations since the last new best or restart
  const bool growing = options.neighboursEarly > 0 && options.neighboursEarly < options.neighbours;
  while ((timed || counted) && st.iterations < options.maxIterations) {
    const double elapsed = secondsSince(begin);
    if (timed && elapsed >= options.timeLimitSeconds) break;
    if (stopRequested(options)) break;
    const double runProgress = timed ? elapsed / options.timeLimitSeconds
                                     : static_cast<double>(st.iterations) / static_cast<double>(options.maxIterations);
    const double progress = span.from + (span.to - span.from) * runProgress;
    ++st.iterations;
    if (options.restartAfter > 0.0 && ++sinceBest > stallLimit && !elite.empty()) {
      const auto& [energy, plan] = elite.draw(rng);
      current.restore(plan);
      currentEnergy = energy;
      sinceBest = 0;
      ++st.restarts;
    }
    if (growing)
      search.setNeighbourLimit(options.neighboursEarly + static_cast<int>(std::lround((options.neighbours - options.neighboursEarly) * progress)));

    candidate.restore(current);
    if (!perturb(candidate, current.numRoutes(), search, elimination, options, sizes, rng)) continue;
    // Routes the search emptied go: kept, they pile up over iterations and every later pass
    // (and SWAP*'s route-pair memory) grows with them.
    st.peakRoutes = std::max(st.peakRoutes, static_cast<std::size_t>(candidate.numRoutes()));
    candidate.dropEmptyRoutes();
    const double energy = candidate.energyJ();
    if (energy < currentEnergy + acceptedWorsening(options, spread, currentEnergy, energy, progress)) {
      current.restore(candidate);
      currentEnergy = energy;
      elite.offer(current, currentEnergy);
      if (energy < bestEnergy - 1e-9) {
        best.restore(candidate);
        bestEnergy = energy;
        sinceBest = 0;
        if (trace) trace->emplace_back(secondsSince(begin), bestEnergy);
      }
    }
  }
  return best;
}

/// The search on several threads (ImproveOptions::threads): in epochs, every thread searches the
/// whole plan from the same start with a seed of its own, and all go on from the best of them.
/// Each thread has its own solution and local search (its route stamps and memory are its
/// own); the shared data is read only.
SearchSolution searchSideBySide(const SearchData& data, SearchSolution current, const std::vector<std::vector<int>>& neighbours,
                                const ImproveOptions& options, double perBit, Clock::time_point begin, Clock::time_point deadline,
                                int searches, Rng& rng, ImproveStats& st) {
  const double limit = options.timeLimitSeconds;
  const double length = epochLength(options);
  ImproveOptions epochOptions = options;
  while (!stopRequested(options)) {
    const double elapsed = secondsSince(begin), left = limit - elapsed;
    if (left <= 0.0) break;
    const double epoch = left < 1.5 * length ? left : length;
    const Span span{elapsed / limit, std::min(1.0, (elapsed + epoch) / limit)};
    epochOptions.timeLimitSeconds = epoch;
    std::vector<std::uint64_t> seeds;
    for (int k = 0; k < searches; ++k) seeds.push_back(rng.next());
    const Plan from = current.toPlan();
    std::vector<std::optional<SearchSolution>> results(static_cast<std::size_t>(searches));
    std::vector<ImproveStats> epochStats(static_cast<std::size_t>(searches));
    forEachInParallel(results.size(), results.size(), [&](std::size_t k) {
      const auto epochBegin = Clock::now();
      const auto epochEnd = std::min(deadline, secondsAfter(epochBegin, epoch));
      SearchSolution start(data, from);
      LocalSearch search(data, neighbours, options.moves);
      search.setDeadline(epochEnd);
      search.setStopFlag(options.stop);
      Rng own(seeds[k]);
      results[k].emplace(perturbFromLocalOptimum(data, start, search, epochOptions, perBit, epochBegin, epochEnd, span, own, epochStats[k], nullptr));
    });
    std::size_t bestSearch = 0;  // the lowest energy, ties to the first thread: the same on any schedule
    for (std::size_t k = 0; k < results.size(); ++k) {
      st.iterations += epochStats[k].iterations;
      st.restarts += epochStats[k].restarts;
      st.peakRoutes = std::max(st.peakRoutes, epochStats[k].peakRoutes);
      if (results[k]->energyJ() < results[bestSearch]->energyJ() - 1e-9) bestSearch = k;
    }
    if (results[bestSearch]->energyJ() < current.energyJ() - 1e-9) {
      // Rebuilt on this thread's data: the winner's route stamps came from its own search.
      current = SearchSolution(data, results[bestSearch]->toPlan());
      st.trace.emplace_back(secondsSince(begin), current.energyJ());
    }
  }
  return current;
}

}  // namespace

double epochLength(const ImproveOptions& options) { return std::max(options.epochSeconds, options.epochShare * options.timeLimitSeconds); }

int parallelSearches(const ImproveOptions& options, int clients, bool roundZones) {
  const int threads = threadsOrEveryCore(options.threads);
  // Round no-fly zones the flown distances are found as asked and kept: one thread.
  if (threads < 2 || roundZones || clients < options.fewestClientsSideBySide) return 1;
  // An iteration count is the reproducible budget: one search.
  if (options.maxIterations != std::numeric_limits<std::size_t>::max()) return 1;
  if (options.timeLimitSeconds < 2.0 * options.epochSeconds) return 1;  // two of the shortest epochs at least
  return threads;
}

Plan improvePlan(const ProblemData& problem, const Plan& start, const ImproveOptions& requested, ImproveStats* stats) {
  const auto begin = Clock::now();
  const ImproveOptions options = optionsForStart(requested, start);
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
  const auto deadline = timed ? secondsAfter(begin, options.timeLimitSeconds) : Clock::time_point::max();
  const auto neighbours = nearestNeighbours(data, options.neighbours);
  LocalSearch search(data, neighbours, options.moves);
  search.setDeadline(deadline);
  search.setStopFlag(options.stop);
  const bool growing = options.neighboursEarly > 0 && options.neighboursEarly < options.neighbours;
  if (growing) search.setNeighbourLimit(options.neighboursEarly);
  // The storage penalty's scale: what moving one IoTD elsewhere typically costs, per mean IoTD's data.
  const double perBit = typicalDetourJ(data, neighbours) / std::max(1.0, meanDataBits(data));
  st.movesToLocalOptimum = search.run(current, rng);
  if (options.penalisedDescent && !search.stoppedAtDeadline())
    st.movesToLocalOptimum += penalisedDescent(data, neighbours, current, options, perBit, deadline, rng);
  current.dropEmptyRoutes();
  st.peakRoutes = static_cast<std::size_t>(current.numRoutes());
  st.localOptimumEnergyJ = current.energyJ();
  st.secondsToLocalOptimum = secondsSince(begin);
  st.trace.emplace_back(st.secondsToLocalOptimum, st.localOptimumEnergyJ);

  const int searches = parallelSearches(options, data.numClients(), data.flownRoundZones());
  st.searches = static_cast<std::size_t>(searches);
  SearchSolution best = searches > 1 ? searchSideBySide(data, current, neighbours, options, perBit, begin, deadline, searches, rng, st)
                                     : perturbFromLocalOptimum(data, current, search, options, perBit, begin, deadline, Span{}, rng, st, &st.trace);
  st.finalEnergyJ = best.energyJ();
  st.seconds = secondsSince(begin);
  st.stopped = stopRequested(options);
  return joinRoutesAtTheDepot(problem, best.toPlan());
}

}  // namespace autowpt::search
