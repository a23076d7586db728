#include "search/LocalSearch.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>

namespace autowpt::search {

const char* moveName(MoveKind kind) {
  switch (kind) {
    case MoveKind::Relocate: return "relocate";
    case MoveKind::Swap: return "swap";
    case MoveKind::TwoOpt: return "2-opt";
    case MoveKind::TwoOptStar: return "2-opt*";
    case MoveKind::SwapStar: return "swap*";
  }
  return "?";
}

LocalSearch::LocalSearch(const SearchData& data, std::vector<std::vector<int>> neighbours, LocalSearchOptions options)
    : data_(data),
      neighbours_(std::move(neighbours)),
      options_(options),
      lastTested_(static_cast<std::size_t>(data.numClients()) + 1, -1) {
  double starJ = 0.0;
  for (int u = 1; u <= data.numClients(); ++u) starJ += data.hoverJ(u) + 2.0 * data.flightJoulesPerMetre() * data.distance(0, u);
  minGainJ_ = std::max(kMinGainJ, kRelativeMinGain * starJ);
}

double LocalSearch::routeCost(double distanceM, double dataBits, double hoverJ) const {
  const double energy = data_.flightJoulesPerMetre() * distanceM + hoverJ;
  double cost = energy;
  const double excessData = dataBits - data_.storageBits();
  const double excessEnergy = energy - data_.batteryJ();
  if (excessData > 0.0) cost += strict() ? INFINITY : options_.storagePenaltyJPerBit * excessData;
  if (excessEnergy > 0.0) cost += strict() ? INFINITY : options_.batteryPenalty * excessEnergy;
  return cost;
}

void LocalSearch::report(MoveKind kind, double before, const SearchSolution& s) {
  ++applied_;
  if (observer_) observer_(kind, before, s.energyJ(), s);
}

std::size_t LocalSearch::run(SearchSolution& s, Rng& rng) {
  applied_ = 0;
  std::vector<int> order(static_cast<std::size_t>(data_.numClients()));
  std::iota(order.begin(), order.end(), 1);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);

  stoppedAtDeadline_ = false;
  for (bool improved = true; improved;) {
    improved = false;
    for (int u : order) {
      if (!s.isRouted(u)) continue;
      if (deadlinePassed()) return applied_;
      improved = tryMovesOf(s, u, true) || improved;
    }
    if (!improved && options_.swapStar && options_.betweenRoutes) improved = swapStarPass(s);
  }
  s.takeTouched();  // every client was searched: nothing is pending
  return applied_;
}

std::size_t LocalSearch::runAroundChanges(SearchSolution& s, Rng& rng) {
  applied_ = 0;
  stoppedAtDeadline_ = false;
  std::vector<char> queued(static_cast<std::size_t>(data_.numClients()) + 1, 0);
  std::vector<int> queue, searched;  // searched: every client this run looked at
  auto enqueueTouched = [&] {
    std::vector<int> touched = s.takeTouched();
    for (std::size_t i = touched.size(); i > 1; --i) std::swap(touched[i - 1], touched[rng.below(i)]);
    for (int c : touched)
      if (!queued[static_cast<std::size_t>(c)]) {
        queued[static_cast<std::size_t>(c)] = 1;
        queue.push_back(c);
      }
  };
  enqueueTouched();
  while (true) {
    // Taken from the back: a client a move just touched is searched next, while its
    // neighbourhood is still the one that changed.
    while (!queue.empty()) {
      const int u = queue.back();
      queue.pop_back();
      queued[static_cast<std::size_t>(u)] = 0;
      if (!s.isRouted(u)) continue;
      if (deadlinePassed()) return applied_;
      searched.push_back(u);
      if (tryMovesOf(s, u, false)) enqueueTouched();
    }
    if (!(options_.swapStar && options_.betweenRoutes) || !swapStarPass(s, &searched)) break;
    searched.clear();
    enqueueTouched();
  }
  return applied_;
}

bool LocalSearch::deadlinePassed() {
  // Read once per client (a few hundred moves tried): cheap, and at N = 10 000 the first
  // descent alone would otherwise overrun any budget.
  const bool stopRequested = stop_ && stop_->load(std::memory_order_relaxed);
  if (!stopRequested && (deadline_ == std::chrono::steady_clock::time_point::max() || std::chrono::steady_clock::now() < deadline_))
    return false;
  stoppedAtDeadline_ = true;
  return true;
}

bool LocalSearch::tryMovesOf(SearchSolution& s, int u, bool skipUnchanged) {
  const long tested = lastTested_[static_cast<std::size_t>(u)];
  lastTested_[static_cast<std::size_t>(u)] = s.clock();
  const auto& near = neighbours_[static_cast<std::size_t>(u)];
  const std::size_t count = std::min(near.size(), static_cast<std::size_t>(neighbourLimit_));
  work_ += kMovesPerNeighbour * count;
  bool improved = false;
  for (std::size_t j = 0; j < count; ++j) {
    const int v = near[j];
    if (!s.isRouted(v)) continue;
    if (skipUnchanged && s.route(s.routeOf(u)).modifiedAt() <= tested && s.route(s.routeOf(v)).modifiedAt() <= tested) continue;
    const bool moved = (options_.relocate && tryRelocate(s, u, v)) || (options_.swap && trySwap(s, u, v)) ||
                       (options_.twoOpt && tryTwoOpt(s, u, v)) || (options_.twoOptStar && tryTwoOptStar(s, u, v));
    improved = improved || moved;
  }
  return improved;
}

bool LocalSearch::swapStarPass(SearchSolution& s, const std::vector<int>* around) {
  const int routes = s.numRoutes();
  if (static_cast<int>(pairTested_.size()) < routes) pairTested_.resize(static_cast<std::size_t>(routes));
  for (auto& row : pairTested_) row.resize(static_cast<std::size_t>(routes), -1);
  // Route pairs worth trying: some IoTD of one has one of its nearest few in the other (all k
  // neighbours would pair nearly every route with every other at N = 1000).
  std::vector<std::vector<bool>> adjacent(static_cast<std::size_t>(routes), std::vector<bool>(static_cast<std::size_t>(routes), false));
  const int count = around ? static_cast<int>(around->size()) : data_.numClients();
  for (int i = 0; i < count; ++i) {
    const int u = around ? (*around)[static_cast<std::size_t>(i)] : i + 1;
    if (!s.isRouted(u)) continue;
    const auto& near = neighbours_[static_cast<std::size_t>(u)];
    const int limit = std::min(static_cast<int>(near.size()), options_.swapStarNeighbours);
    for (int j = 0; j < limit; ++j)
      if (const int v = near[static_cast<std::size_t>(j)]; s.isRouted(v) && s.routeOf(v) != s.routeOf(u))
        adjacent[static_cast<std::size_t>(std::min(s.routeOf(u), s.routeOf(v)))][static_cast<std::size_t>(std::max(s.routeOf(u), s.routeOf(v)))] = true;
  }
  bool improved = false;
  for (int a = 0; a < routes; ++a)
    for (int b = a + 1; b < routes; ++b) {
      if (!adjacent[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)]) continue;
      // A pair costs |a| · |b| insertions (round no-fly zones, path searches): the clock is read
      // between pairs, as between clients.
      if (deadlinePassed()) return improved;
      long& tested = pairTested_[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
      if (s.route(a).modifiedAt() <= tested && s.route(b).modifiedAt() <= tested) continue;
      tested = s.clock();
      improved = trySwapStar(s, a, b) || improved;
    }
  return improved;
}

namespace {

using TopInsertions = LocalSearch::TopInsertions;

/// Extra metres and place for inserting a client into a route once the visit at position
/// `removed` is gone: the best of its three cheapest places not next to that visit, or the
/// removed visit's own place, which costs `inPlace`.
std::pair<double, int> bestInsertionWithout(const TopInsertions& top, int removed, double inPlace) {
  double best = inPlace;
  int place = removed - 1;  // in the removed visit's place (after its predecessor)
  for (int k = 0; k < 3; ++k)
    if (top.after[k] >= 0 && top.after[k] != removed - 1 && top.after[k] != removed && top.cost[k] < best) {
      best = top.cost[k];
      place = top.after[k];
    }
  return {best, place};
}

/// out[k] = distance from (x, y) to (xs[k], ys[k]), rounded as SearchData::distance rounds:
/// the same operations in the same order, so the same values, several at a time where the CPU
/// has AVX2 (the loop vectorises; this file is built without errno for sqrt).
__attribute__((target_clones("avx2", "default"))) void distancesFrom(double x, double y, const double* xs, const double* ys,
                                                                     int count, bool rounded, double* out) {
  for (int k = 0; k < count; ++k) {
    const double dx = x - xs[k], dy = y - ys[k];
    out[k] = std::sqrt(dx * dx + dy * dy);
  }
  if (rounded)
    for (int k = 0; k < count; ++k) out[k] = std::floor(out[k] + 0.5);
}

/// out[k] = |first[k]| + |second[k]| − edge[k]: the price of each place k of one client, from
/// its row of a SWAP* table (second = first + 1) and the arcs it would break.
__attribute__((target_clones("avx2", "default"))) void sumsAlongRow(const double* first, const double* second, const double* edge,
                                                                    int count, double* out) {
  for (int k = 0; k < count; ++k) out[k] = std::fabs(first[k]) + std::fabs(second[k]) - edge[k];
}

/// out[k] = |first[k]| + |second[k]| − edge: place p of every client of the other route, from
/// rows p and p + 1 of a SWAP* table and the arc p breaks.
__attribute__((target_clones("avx2", "default"))) void sumsAcrossRows(const double* first, const double* second, double edge, int count,
                                                                     double* out) {
  for (int k = 0; k < count; ++k) out[k] = std::fabs(first[k]) + std::fabs(second[k]) - edge;
}

}  // namespace

void LocalSearch::markUnknownDistances(const SearchRoute& a, const SearchRoute& b) {
  // Its own function: once a route pair, and a line of its own in a profile.
  const int endA = a.endPosition(), endB = b.endPosition(), width = endB + 1;
  unknownInRow_.assign(static_cast<std::size_t>(endA + 1), 0);
  unknownInColumn_.assign(static_cast<std::size_t>(endB + 1), 0);
  for (int p = 0; p <= endA; ++p) {
    double* row = &table_[static_cast<std::size_t>(p * width)];
    data_.knownOrNegated(a.at(p), b.visits().data(), width, row);
    // The sign bits counted without branches (the loop vectorises).
    int inRow = 0;
    for (int q = 0; q <= endB; ++q) {
      const int negative = static_cast<int>(std::bit_cast<std::uint64_t>(row[q]) >> 63);
      inRow += negative;
      unknownInColumn_[static_cast<std::size_t>(q)] += negative;
    }
    unknownInRow_[static_cast<std::size_t>(p)] = inRow;
  }
}

bool LocalSearch::trySwapStar(SearchSolution& s, int ra, int rb) {
  // Round no-fly zones a distance not yet known costs a path search (two routes from the depot
  // reach far apart). Above options_.lazySwapStarAbove clients the table holds what is known
  // and, negated, the straight leg where a distance is not (a lower bound, which settles most
  // places and exchanges before any search; the sign bit tells them apart, a distance is never
  // negative): the same places and moves as with every distance at hand (a test). At or below
  // it, every distance of the pair is found at once (fewer checks per move). Two instances, so
  // that the search without zones compiles as if the lazy one were not there (it ran 15 %
  // slower with both in one body).
  if (data_.flownRoundZones() && data_.numClients() > options_.lazySwapStarAbove) return trySwapStarOf<true>(s, ra, rb);
  return trySwapStarOf<false>(s, ra, rb);
}

LocalSearch::CachedInsertions* LocalSearch::insertionCacheOf(int r) {
  const std::size_t row = static_cast<std::size_t>(data_.numClients()) + 1, index = static_cast<std::size_t>(r);
  if (!options_.cacheSwapStarPlaces || index >= kMaxInsertionCacheBytes / (row * sizeof(CachedInsertions))) return nullptr;
  if (insertionCache_.size() <= index) insertionCache_.resize(index + 1);
  auto& entries = insertionCache_[index];
  if (entries.empty()) entries.resize(row);
  return entries.data();
}

template <bool lazy>
bool LocalSearch::trySwapStarOf(SearchSolution& s, int ra, int rb) {
  const SearchRoute& a = s.route(ra);
  const SearchRoute& b = s.route(rb);
  if (a.numClients() == 0 || b.numClients() == 0) return false;
  // Everything below comes from one table of distances between the two routes' visits, depots
  // included: dist(p, q) = d(a[p], b[q]), (|a| + 2) × (|b| + 2) square roots for the pair.
  const int endA = a.endPosition(), endB = b.endPosition(), width = endB + 1;
  work_ += static_cast<std::size_t>((endA + 1) * width);
  table_.resize(static_cast<std::size_t>((endA + 1) * width));
  xs_.resize(static_cast<std::size_t>(width));
  ys_.resize(static_cast<std::size_t>(width));
  if (data_.flownRoundZones() && !lazy) {
    for (int p = 0; p <= endA; ++p)
      for (int q = 0; q <= endB; ++q) table_[static_cast<std::size_t>(p * width + q)] = data_.distance(a.at(p), b.at(q));
  } else {
    // The straight legs (several square roots at a time); round zones what is known then
    // replaces them, read from a byte a pair (FlightDistances::leg), and the rest is negated.
    for (int q = 0; q <= endB; ++q) xs_[static_cast<std::size_t>(q)] = data_.x(b.at(q)), ys_[static_cast<std::size_t>(q)] = data_.y(b.at(q));
    for (int p = 0; p <= endA; ++p)
      distancesFrom(data_.x(a.at(p)), data_.y(a.at(p)), xs_.data(), ys_.data(), width, data_.roundedDistances(), &table_[static_cast<std::size_t>(p * width)]);
    if constexpr (lazy) markUnknownDistances(a, b);
  }
  auto unknown = [&](int p, int q) { return lazy && std::signbit(table_[static_cast<std::size_t>(p * width + q)]); };
  // Always inlined: out of line (GCC 12's choice once trySwapStar grew), the search without
  // zones, which reads every distance through it, was a third slower.
  auto dist = [&](int p, int q) __attribute__((always_inline)) {
    double& d = table_[static_cast<std::size_t>(p * width + q)];
    // Found now; unknownInRow_/Column_ still count it, so a later client may take the bounded
    // way where the plain one would do (the same places).
    if (unknown(p, q)) d = data_.distance(a.at(p), b.at(q));
    return d;
  };
  // dist(p, q) where known, else the straight leg: no search.
  auto atLeast = [&](int p, int q) {
    const double d = table_[static_cast<std::size_t>(p * width + q)];
    return lazy ? std::fabs(d) : d;
  };
  // The three cheapest places of each client of one route in the other. Round zones, where a
  // client's row (column) of the table has an unknown distance, first only the three places of
  // least bound (no search), kept where its cheapest will be, so that one bound reads either;
  // its places are priced (path searches) when an exchange of it passes the bounds below, most
  // never are.
  intoB_.assign(static_cast<std::size_t>(endA), TopInsertions{});
  intoA_.assign(static_cast<std::size_t>(endB), TopInsertions{});
  auto intoBCost = [&](int p, int q) { return dist(p, q) + dist(p, q + 1) - b.segment(q, q + 1).distanceM; };
  auto intoACost = [&](int q, int p) { return dist(p, q) + dist(p + 1, q) - a.segment(p, p + 1).distanceM; };
  auto intoBBound = [&](int p, int q) { return atLeast(p, q) + atLeast(p, q + 1) - b.segment(q, q + 1).distanceM; };
  auto intoABound = [&](int q, int p) { return atLeast(p, q) + atLeast(p + 1, q) - a.segment(p, p + 1).distanceM; };
  if constexpr (lazy) {
    pricedB_.assign(static_cast<std::size_t>(endA), 1);
    pricedA_.assign(static_cast<std::size_t>(endB), 1);
  }
  // Each client's three cheapest places (kept in, or read from, the cache of the route they are
  // in), or round zones, where its row (column) holds an unknown distance and the cache has
  // nothing, its three least bounds (not yet `priced`).
  CachedInsertions* const cacheA = insertionCacheOf(ra);
  CachedInsertions* const cacheB = insertionCacheOf(rb);
  const std::uint64_t keyA = a.contentKey(), keyB = b.contentKey();
  // Every place's price is |d1| + |d2| − the arc it breaks: where the table is known, the cost
  // (cost() above), where not, the bound (bound() above), the same sums in the same order. So
  // all of a client's places are summed at once (a loop that vectorises) and then offered in
  // order, few of them passing add()'s first comparison.
  edgeA_.resize(static_cast<std::size_t>(endA));
  edgeB_.resize(static_cast<std::size_t>(endB));
  for (int p = 0; p < endA; ++p) edgeA_[static_cast<std::size_t>(p)] = a.segment(p, p + 1).distanceM;
  for (int q = 0; q < endB; ++q) edgeB_[static_cast<std::size_t>(q)] = b.segment(q, q + 1).distanceM;
  placeSums_.resize(static_cast<std::size_t>(std::max(endA, endB)));
  double* const sums = placeSums_.data();
  // A's clients into B: client p's places are row p of the table.
  for (int p = 1; p < endA; ++p) {
    const auto i = static_cast<std::size_t>(p);
    CachedInsertions* const entry = cacheB ? &cacheB[a.at(p)] : nullptr;
    if (entry && entry->routeKey == keyB) {
      intoB_[i] = entry->top;
      if constexpr (lazy) pricedB_[i] = entry->priced;
      continue;
    }
    const double* row = &table_[i * static_cast<std::size_t>(width)];
    sumsAlongRow(row, row + 1, edgeB_.data(), endB, sums);
    for (int q = 0; q < endB; ++q) intoB_[i].add(sums[q], q);
    const bool exact = !lazy || unknownInRow_[i] == 0;
    if constexpr (lazy) pricedB_[i] = exact;
    if (entry) *entry = {keyB, intoB_[i], exact};
  }
  // B's clients into A: client q's places are column q, summed a pair of rows at a time.
  columnCached_.assign(static_cast<std::size_t>(endB), 0);
  int columnsLeft = endB - 1;
  for (int q = 1; q < endB; ++q) {
    const auto i = static_cast<std::size_t>(q);
    if (CachedInsertions* const entry = cacheA ? &cacheA[b.at(q)] : nullptr; entry && entry->routeKey == keyA) {
      intoA_[i] = entry->top;
      if constexpr (lazy) pricedA_[i] = entry->priced;
      columnCached_[i] = 1;
      --columnsLeft;
    }
  }
  for (int p = 0; p < endA && columnsLeft > 0; ++p) {
    const double* row = &table_[static_cast<std::size_t>(p) * static_cast<std::size_t>(width)];
    sumsAcrossRows(row, row + width, edgeA_[static_cast<std::size_t>(p)], endB, sums);
    for (int q = 1; q < endB; ++q)
      if (!columnCached_[static_cast<std::size_t>(q)]) intoA_[static_cast<std::size_t>(q)].add(sums[q], p);
  }
  for (int q = 1; q < endB; ++q) {
    const auto i = static_cast<std::size_t>(q);
    if (columnCached_[i]) continue;
    const bool exact = !lazy || unknownInColumn_[i] == 0;
    if constexpr (lazy) pricedA_[i] = exact;
    if (cacheA) cacheA[b.at(q)] = {keyA, intoA_[i], exact};
  }
  // A client's three cheapest places in place of its three least bounds: those three priced,
  // then only a place whose bound is not above the third cheapest so far (ties to the lower
  // place, as add() in order): the same three as pricing every place, few searches.
  auto price = [&](TopInsertions& top, int client, int places, const auto& bound, const auto& cost) {
    const TopInsertions least = top;
    top = TopInsertions{};
    for (int m = 0; m < 3; ++m)
      if (least.after[m] >= 0) top.addInAnyOrder(cost(client, least.after[m]), least.after[m]);
    for (int k = 0; k < places; ++k)
      if (k != least.after[0] && k != least.after[1] && k != least.after[2] && bound(client, k) <= top.cost[2])
        top.addInAnyOrder(cost(client, k), k);
  };
  // Per position: the arc that closes the gap a removed visit leaves, and the metres saved.
  auto removal = [&](const SearchRoute& route, std::vector<double>& shortcut, std::vector<double>& saving) {
    shortcut.assign(static_cast<std::size_t>(route.endPosition()), 0.0);
    saving.assign(static_cast<std::size_t>(route.endPosition()), 0.0);
    for (int p = 1; p < route.endPosition(); ++p) {
      shortcut[static_cast<std::size_t>(p)] = data_.distance(route.at(p - 1), route.at(p + 1));
      saving[static_cast<std::size_t>(p)] = shortcut[static_cast<std::size_t>(p)] - route.segment(p - 1, p + 1).distanceM;
    }
  };
  removal(a, shortcutA_, savingA_);
  removal(b, shortcutB_, savingB_);
  const Segment wholeA = a.whole(), wholeB = b.whole();
  const double f = data_.flightJoulesPerMetre();
  const double costBefore = routeCost(wholeA) + routeCost(wholeB);

  // Read once: the lazy search writes distances it finds into table_, which the compiler must
  // then assume may change options_ and data_ (all doubles) and reads them again every pair.
  const bool strictly = strict();
  const double storageBits = data_.storageBits();
  double bestDelta = -minGainJ_;
  int bestP = -1, bestQ = -1, placeU = -1, placeV = -1;
  for (int p = 1; p < a.endPosition(); ++p) {
    const int u = a.at(p);
    const double removeU = savingA_[static_cast<std::size_t>(p)], shortcutU = shortcutA_[static_cast<std::size_t>(p)];
    const double dataU = data_.dataBits(u);
    for (int q = 1; q < b.endPosition(); ++q) {
      const int v = b.at(q);
      const double dataA = wholeA.dataBits - dataU + data_.dataBits(v);
      const double dataB = wholeB.dataBits - data_.dataBits(v) + dataU;
      if (strictly && (dataA > storageBits || dataB > storageBits)) continue;
      const double removeV = savingB_[static_cast<std::size_t>(q)];
      const TopInsertions& topV = intoA_[static_cast<std::size_t>(q)];
      const TopInsertions& topU = intoB_[static_cast<std::size_t>(p)];
      // v in u's place joins a[p − 1] and a[p + 1] through v; u in v's place likewise. Round
      // zones these are bounds where a distance is unknown, as topV and topU are where a client
      // is not priced yet.
      const double vLow = atLeast(p - 1, q) + atLeast(p + 1, q) - shortcutU;
      const double uLow = atLeast(p, q - 1) + atLeast(p, q + 1) - shortcutB_[static_cast<std::size_t>(q)];
      // No insertion costs less than the cheapest place or the own place: a bound that
      // settles most pairs before the places next to the removed visit are sorted out (one
      // bound for every pair, so that the common case is as cheap with zones as without).
      if (strictly && f * (removeU + removeV + std::min(vLow, topV.cost[0]) + std::min(uLow, topU.cost[0])) >= bestDelta) continue;
      double vInPlace = vLow, uInPlace = uLow;
      if constexpr (lazy) {
        const bool pricedV = pricedA_[static_cast<std::size_t>(q)], pricedU = pricedB_[static_cast<std::size_t>(p)];
        if (!pricedV || !pricedU || unknown(p - 1, q) || unknown(p + 1, q) || unknown(p, q - 1) || unknown(p, q + 1)) {
          // The whole price from the bounds (a route's cost grows with its length), which few
          // pairs that passed beat; then what the move reads is found.
          const double lowA = removeU + bestInsertionWithout(topV, p, vLow).first, lowB = removeV + bestInsertionWithout(topU, q, uLow).first;
          const double low = routeCost(wholeA.distanceM + lowA, dataA, wholeA.hoverJ - data_.hoverJ(u) + data_.hoverJ(v)) +
                             routeCost(wholeB.distanceM + lowB, dataB, wholeB.hoverJ - data_.hoverJ(v) + data_.hoverJ(u)) - costBefore;
          if (low >= bestDelta) continue;
          if (!pricedV || !pricedU) {
            if (deadlinePassed()) return false;  // pricing places may search many paths
            if (!pricedV) {
              price(intoA_[static_cast<std::size_t>(q)], q, endA, intoABound, intoACost);
              pricedA_[static_cast<std::size_t>(q)] = 1;
              if (cacheA) cacheA[v] = {keyA, intoA_[static_cast<std::size_t>(q)], true};
            }
            if (!pricedU) {
              price(intoB_[static_cast<std::size_t>(p)], p, endB, intoBBound, intoBCost);
              pricedB_[static_cast<std::size_t>(p)] = 1;
              if (cacheB) cacheB[u] = {keyB, intoB_[static_cast<std::size_t>(p)], true};
            }
          }
          vInPlace = dist(p - 1, q) + dist(p + 1, q) - shortcutU;
          uInPlace = dist(p, q - 1) + dist(p, q + 1) - shortcutB_[static_cast<std::size_t>(q)];
          if (strictly && f * (removeU + removeV + std::min(vInPlace, topV.cost[0]) + std::min(uInPlace, topU.cost[0])) >= bestDelta) continue;
        }
      }
      const auto [insertV, afterV] = bestInsertionWithout(topV, p, vInPlace);
      const auto [insertU, afterU] = bestInsertionWithout(topU, q, uInPlace);
      const double deltaA = removeU + insertV, deltaB = removeV + insertU;
      if (f * (deltaA + deltaB) >= bestDelta && strictly) continue;  // cheap bound: penalties only add
      const double delta =
          routeCost(wholeA.distanceM + deltaA, dataA, wholeA.hoverJ - data_.hoverJ(u) + data_.hoverJ(v)) +
          routeCost(wholeB.distanceM + deltaB, dataB, wholeB.hoverJ - data_.hoverJ(v) + data_.hoverJ(u)) - costBefore;
      if (delta >= bestDelta) continue;
      bestDelta = delta;
      bestP = p;
      bestQ = q;
      placeV = afterV;
      placeU = afterU;
    }
  }
  if (bestP < 0) return false;

  // Rebuild both routes: drop the swapped visit, insert the incoming one after `place`
  // (positions refer to the route before the removal).
  auto rebuild = [](const SearchRoute& route, int removed, int place, int incoming) {
    std::vector<int> out;
    out.reserve(route.visits().size());
    for (int p = 0; p <= route.endPosition(); ++p) {
      if (p != removed) out.push_back(route.at(p));
      if (p == place) out.push_back(incoming);
    }
    return out;
  };
  const double before = s.energyJ();
  const int u = a.at(bestP), v = b.at(bestQ);
  std::vector<int> newA = rebuild(a, bestP, placeV, v);
  std::vector<int> newB = rebuild(b, bestQ, placeU, u);
  s.setRoute(ra, std::move(newA));
  s.setRoute(rb, std::move(newB));
  report(MoveKind::SwapStar, before, s);
  return true;
}

bool LocalSearch::tryRelocate(SearchSolution& s, int u, int v) {
  const int ru = s.routeOf(u), pu = s.positionOf(u), rv = s.routeOf(v), pv = s.positionOf(v);
  if (ru != rv && !options_.betweenRoutes) return false;
  const SearchRoute& a = s.route(ru);
  const SearchRoute& b = s.route(rv);
  const int clientsAfterU = a.endPosition() - pu;
  // Strictly, a feasible move changes the energy by its flight alone (hover moves with the
  // IoTDs), so the few arcs it breaks and makes settle most candidates before any route is
  // priced. The segment starts at u; v's neighbours in its route are the insertion arcs' ends.
  const int before = b.at(pv - 1), after = b.at(pv + 1);
  const double uToV = strict() ? data_.distance(u, v) : 0.0, uToBefore = strict() ? data_.distance(u, before) : 0.0,
               uToAfter = strict() ? data_.distance(u, after) : 0.0;
  for (int length = 1; length <= options_.maxSegment && length <= clientsAfterU; ++length) {
    const int last = pu + length - 1;
    // A longer segment carries more data: once b cannot store it, it cannot store longer ones.
    if (strict() && ru != rv && b.whole().dataBits + a.segment(pu, last).dataBits > data_.storageBits()) break;
    bool afterV = true, beforeV = true;  // whether inserting after v (before v) may improve
    if (strict()) {
      const int end = a.at(last);
      const double removal = data_.distance(a.at(pu - 1), a.at(last + 1)) - a.segment(pu - 1, pu).distanceM - a.segment(last, last + 1).distanceM;
      const double endToV = data_.distance(end, v);
      // After v: v–u…end–after or v–end…u–after; before v: before–u…end–v or before–end…u–v.
      const double intoAfter = std::min(uToV + data_.distance(end, after), endToV + uToAfter) - b.segment(pv, pv + 1).distanceM;
      const double intoBefore = std::min(uToBefore + endToV, data_.distance(before, end) + uToV) - b.segment(pv - 1, pv).distanceM;
      const double f = data_.flightJoulesPerMetre();
      afterV = improves(f * (removal + intoAfter) - 0.5 * minGainJ_);
      beforeV = improves(f * (removal + intoBefore) - 0.5 * minGainJ_);
    }
    // Insert the segment that starts at u right after v, or right before v.
    if ((afterV && relocateSegment(s, ru, pu, length, rv, pv)) || (beforeV && relocateSegment(s, ru, pu, length, rv, pv - 1))) return true;
  }
  return false;
}

bool LocalSearch::relocateSegment(SearchSolution& s, int ru, int pu, int length, int rv, int after) {
  const SearchRoute& a = s.route(ru);
  const SearchRoute& b = s.route(rv);
  const int last = pu + length - 1;  // last position of the moved segment
  if (ru == rv && after >= pu - 1 && after <= last) return false;  // no change
  const Segment moved = a.segment(pu, last);
  double bestDelta = 0.0;
  int bestOrientation = -1;
  for (int reversed = 0; reversed < 2; ++reversed) {
    const Segment seg = reversed ? moved.reversed() : moved;
    double delta;
    if (ru != rv) {
      const Segment newA = data_.merge(a.segment(0, pu - 1), a.segment(last + 1, a.endPosition()));
      const Segment newB = data_.merge(b.segment(0, after), seg, b.segment(after + 1, b.endPosition()));
      delta = routeCost(newA) + routeCost(newB) - routeCost(a.whole()) - routeCost(b.whole());
    } else {
      const Segment route = after < pu ? data_.merge(a.segment(0, after), seg, a.segment(after + 1, pu - 1),
                                                     a.segment(last + 1, a.endPosition()))
                                       : data_.merge(a.segment(0, pu - 1), a.segment(last + 1, after), seg,
                                                     a.segment(after + 1, a.endPosition()));
      delta = routeCost(route) - routeCost(a.whole());
    }
    if (improves(delta) && delta < bestDelta) {
      bestDelta = delta;
      bestOrientation = reversed;
    }
  }
  if (bestOrientation < 0) return false;

  const double before = s.energyJ();
  std::vector<int> segment(a.visits().begin() + pu, a.visits().begin() + last + 1);
  if (bestOrientation == 1) std::reverse(segment.begin(), segment.end());
  if (ru != rv) {
    std::vector<int> newB = spliceVisits(b, after + 1, after, segment);  // insert after `after`
    std::vector<int> newA = spliceVisits(a, pu, last, {});
    s.setRoute(ru, std::move(newA));
    s.setRoute(rv, std::move(newB));
  } else {
    const auto& visits = a.visits();
    std::vector<int> route;
    route.reserve(visits.size());
    for (int p = 0; p < static_cast<int>(visits.size()); ++p) {
      if (p >= pu && p <= last) continue;
      route.push_back(visits[static_cast<std::size_t>(p)]);
      if (p == after) route.insert(route.end(), segment.begin(), segment.end());
    }
    s.setRoute(ru, std::move(route));
  }
  report(MoveKind::Relocate, before, s);
  return true;
}

bool LocalSearch::trySwap(SearchSolution& s, int u, int v) {
  const int ru = s.routeOf(u), rv = s.routeOf(v);
  if (ru == rv || !options_.betweenRoutes) return false;
  const int pu = s.positionOf(u), pv = s.positionOf(v);
  const SearchRoute& a = s.route(ru);
  const SearchRoute& b = s.route(rv);
  // Exchange the segment of 1 … maxSwapSegment IoTDs that starts at u with the one at v.
  // Strictly, as in tryRelocate: storage first, then the boundary arcs (u's and v's
  // predecessors' arcs are the same for every segment length), and only then the routes.
  const double uFromBefore = strict() ? data_.distance(b.at(pv - 1), u) : 0.0, vFromBefore = strict() ? data_.distance(a.at(pu - 1), v) : 0.0;
  for (int la = 1; la <= options_.maxSwapSegment && pu + la <= a.endPosition(); ++la)
    for (int lb = 1; lb <= options_.maxSwapSegment && pv + lb <= b.endPosition(); ++lb) {
      const int endA = pu + la - 1, endB = pv + lb - 1;
      if (strict()) {
        const double change = b.segment(pv, endB).dataBits - a.segment(pu, endA).dataBits;  // data a gains, b loses
        if (a.whole().dataBits + change > data_.storageBits() || b.whole().dataBits - change > data_.storageBits()) continue;
        const double arcs = vFromBefore + data_.distance(b.at(endB), a.at(endA + 1)) + uFromBefore + data_.distance(a.at(endA), b.at(endB + 1)) -
                            a.segment(pu - 1, pu).distanceM - a.segment(endA, endA + 1).distanceM - b.segment(pv - 1, pv).distanceM -
                            b.segment(endB, endB + 1).distanceM;
        if (!improves(data_.flightJoulesPerMetre() * arcs - 0.5 * minGainJ_)) continue;
      }
      const Segment newA = data_.merge(a.segment(0, pu - 1), b.segment(pv, endB), a.segment(endA + 1, a.endPosition()));
      const Segment newB = data_.merge(b.segment(0, pv - 1), a.segment(pu, endA), b.segment(endB + 1, b.endPosition()));
      const double delta = routeCost(newA) + routeCost(newB) - routeCost(a.whole()) - routeCost(b.whole());
      if (!improves(delta)) continue;
      const double before = s.energyJ();
      const std::vector<int> fromA(a.visits().begin() + pu, a.visits().begin() + endA + 1);
      const std::vector<int> fromB(b.visits().begin() + pv, b.visits().begin() + endB + 1);
      std::vector<int> visitsA = spliceVisits(a, pu, endA, fromB);
      std::vector<int> visitsB = spliceVisits(b, pv, endB, fromA);
      s.setRoute(ru, std::move(visitsA));
      s.setRoute(rv, std::move(visitsB));
      report(MoveKind::Swap, before, s);
      return true;
    }
  return false;
}

bool LocalSearch::tryTwoOpt(SearchSolution& s, int u, int v) {
  const int r = s.routeOf(u);
  if (r != s.routeOf(v)) return false;
  const SearchRoute& route = s.route(r);
  const int lo = std::min(s.positionOf(u), s.positionOf(v)), hi = std::max(s.positionOf(u), s.positionOf(v));
  // Reverse lo+1 … hi (joins lo–hi and lo+1–hi+1), or lo … hi−1 (joins lo−1–hi−1 and lo–hi).
  const int from[2] = {lo + 1, lo}, to[2] = {hi, hi - 1};
  for (int variant = 0; variant < 2; ++variant) {
    if (to[variant] - from[variant] < 1) continue;
    const Segment candidate = data_.merge(route.segment(0, from[variant] - 1),
                                          route.segment(from[variant], to[variant]).reversed(),
                                          route.segment(to[variant] + 1, route.endPosition()));
    if (!improves(routeCost(candidate) - routeCost(route.whole()))) continue;
    const double before = s.energyJ();
    std::vector<int> visits = route.visits();
    std::reverse(visits.begin() + from[variant], visits.begin() + to[variant] + 1);
    s.setRoute(r, std::move(visits));
    report(MoveKind::TwoOpt, before, s);
    return true;
  }
  return false;
}

bool LocalSearch::tryTwoOptStar(SearchSolution& s, int u, int v) {
  const int ru = s.routeOf(u), rv = s.routeOf(v);
  if (ru == rv || !options_.betweenRoutes) return false;
  const int pu = s.positionOf(u), pv = s.positionOf(v);
  const SearchRoute& a = s.route(ru);
  const SearchRoute& b = s.route(rv);
  const double old = routeCost(a.whole()) + routeCost(b.whole());
  // Tails exchanged: u → next(v) …, v → next(u) ….
  {
    const Segment newA = data_.merge(a.segment(0, pu), b.segment(pv + 1, b.endPosition()));
    const Segment newB = data_.merge(b.segment(0, pv), a.segment(pu + 1, a.endPosition()));
    if (improves(routeCost(newA) + routeCost(newB) - old)) {
      const double before = s.energyJ();
      std::vector<int> visitsA(a.visits().begin(), a.visits().begin() + pu + 1);
      visitsA.insert(visitsA.end(), b.visits().begin() + pv + 1, b.visits().end());
      std::vector<int> visitsB(b.visits().begin(), b.visits().begin() + pv + 1);
      visitsB.insert(visitsB.end(), a.visits().begin() + pu + 1, a.visits().end());
      s.setRoute(ru, std::move(visitsA));
      s.setRoute(rv, std::move(visitsB));
      report(MoveKind::TwoOptStar, before, s);
      return true;
    }
  }
  // Heads joined: … u → v … back to the depot reversed; the two remainders form the other route.
  {
    const Segment newA = data_.merge(a.segment(0, pu), b.segment(0, pv).reversed());
    const Segment newB = data_.merge(a.segment(pu + 1, a.endPosition()).reversed(), b.segment(pv + 1, b.endPosition()));
    if (improves(routeCost(newA) + routeCost(newB) - old)) {
      const double before = s.energyJ();
      std::vector<int> visitsA(a.visits().begin(), a.visits().begin() + pu + 1);
      visitsA.insert(visitsA.end(), b.visits().rend() - pv - 1, b.visits().rend());
      std::vector<int> visitsB(a.visits().rbegin(), a.visits().rend() - pu - 1);
      visitsB.insert(visitsB.end(), b.visits().begin() + pv + 1, b.visits().end());
      s.setRoute(ru, std::move(visitsA));
      s.setRoute(rv, std::move(visitsB));
      report(MoveKind::TwoOptStar, before, s);
      return true;
    }
  }
  return false;
}

}  // namespace autowpt::search
