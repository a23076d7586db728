#include "heuristics/Savings.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "search/Improver.h"
#include "search/LocalSearch.h"
#include "search/SearchData.h"
#include "system/Parallel.h"

namespace autowpt::heuristics {

namespace {

struct Saving {
  double ranked;  // shaped saving, decides the order
  double metres;  // true saving d(0,i) + d(0,j) − d(i,j)
  std::int32_t i, j;  // IoTD indices, i < j
};

constexpr std::size_t kAllPairsUpTo = 200;
constexpr int kNeighbourPairs = 100;
constexpr std::size_t kPolished = 8;

/// Routes as doubly linked chains with their summaries; merging relabels the smaller chain.
class Chains {
 public:
  explicit Chains(const ProblemData& p) : problem_(p) {
    const std::size_t n = p.size();
    next_.assign(n, -1);
    prev_.assign(n, -1);
    chainOf_.resize(n);
    chains_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      chainOf_[i] = static_cast<std::int32_t>(i);
      chains_[i] = {static_cast<std::int32_t>(i), static_cast<std::int32_t>(i), 2.0 * p.distanceToDepot(i),
                    p.dataBits(i), p.hoverEnergy(i), 1};
    }
  }

  /// Merges the chains ending in i and j if both are chain ends of different chains and the
  /// result fits; the saving is that of the pair.
  void tryMerge(std::int32_t i, std::int32_t j, double saving) {
    std::int32_t a = chainOf_[static_cast<std::size_t>(i)], b = chainOf_[static_cast<std::size_t>(j)];
    if (a == b || !isEnd(i) || !isEnd(j)) return;
    const Chain& ca = chains_[static_cast<std::size_t>(a)];
    const Chain& cb = chains_[static_cast<std::size_t>(b)];
    const double data = ca.dataBits + cb.dataBits;
    const double distance = ca.distanceM + cb.distanceM - saving;
    const double energy = problem_.flightJoulesPerMetre() * distance + ca.hoverJ + cb.hoverJ;
    if (data > problem_.storageBits() || energy > problem_.batteryJ()) return;
    // Orient: … → i then j → …
    if (ca.first == i && ca.size > 1) reverse(a);
    if (cb.last == j && cb.size > 1) reverse(b);
    const Chain& head = chains_[static_cast<std::size_t>(a)];
    const Chain& tail = chains_[static_cast<std::size_t>(b)];
    const Chain merged{head.first, tail.last, distance, data, head.hoverJ + tail.hoverJ, head.size + tail.size};
    // Keep the larger chain's label; relabel before linking, while the chains are apart.
    const bool keepA = head.size >= tail.size;
    const std::int32_t keep = keepA ? a : b, drop = keepA ? b : a;
    relabel(drop, keep);
    next_[static_cast<std::size_t>(i)] = j;
    prev_[static_cast<std::size_t>(j)] = i;
    chains_[static_cast<std::size_t>(keep)] = merged;
    chains_[static_cast<std::size_t>(drop)].size = 0;
  }

  Plan plan() const {
    Plan plan;
    for (std::size_t c = 0; c < chains_.size(); ++c) {
      if (chains_[c].size == 0) continue;
      Route route;
      for (std::int32_t v = chains_[c].first; v >= 0; v = next_[static_cast<std::size_t>(v)])
        route.iotds.push_back(static_cast<std::size_t>(v));
      plan.routes.push_back(std::move(route));
    }
    // Order routes by their first IoTD so the output does not depend on label bookkeeping.
    std::sort(plan.routes.begin(), plan.routes.end(),
              [](const Route& x, const Route& y) { return x.iotds.front() < y.iotds.front(); });
    return plan;
  }

 private:
  struct Chain {
    std::int32_t first, last;
    double distanceM;  // depot → … → depot
    double dataBits;
    double hoverJ;
    std::int32_t size;
  };

  bool isEnd(std::int32_t v) const {
    return prev_[static_cast<std::size_t>(v)] < 0 || next_[static_cast<std::size_t>(v)] < 0;
  }
  void reverse(std::int32_t c) {
    Chain& chain = chains_[static_cast<std::size_t>(c)];
    for (std::int32_t v = chain.first; v >= 0;) {
      const std::int32_t after = next_[static_cast<std::size_t>(v)];
      std::swap(next_[static_cast<std::size_t>(v)], prev_[static_cast<std::size_t>(v)]);
      v = after;
    }
    std::swap(chain.first, chain.last);
  }
  void relabel(std::int32_t from, std::int32_t to) {
    for (std::int32_t v = chains_[static_cast<std::size_t>(from)].first; v >= 0; v = next_[static_cast<std::size_t>(v)])
      chainOf_[static_cast<std::size_t>(v)] = to;
  }
  const ProblemData& problem_;
  std::vector<std::int32_t> next_, prev_, chainOf_;
  std::vector<Chain> chains_;
};


/// The IoTD pairs whose savings are ranked: all pairs up to kAllPairsUpTo IoTDs, pairs of
/// neighbours beyond (the far pairs are never the ones worth merging).
std::vector<std::pair<std::int32_t, std::int32_t>> candidatePairs(const ProblemData& problem) {
  const std::size_t n = problem.size();
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  if (n <= kAllPairsUpTo) {
    pairs.reserve(n * (n - (n > 0 ? 1 : 0)) / 2);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) pairs.emplace_back(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j));
    return pairs;
  }
  const search::SearchData data(problem);
  const auto neighbours = search::nearestNeighbours(data, kNeighbourPairs);
  for (std::size_t u = 1; u <= n; ++u)
    for (int v : neighbours[u]) {
      const auto i = static_cast<std::int32_t>(u - 1), j = static_cast<std::int32_t>(v - 1);
      pairs.emplace_back(std::min(i, j), std::max(i, j));
    }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

Plan mergeBySavings(const ProblemData& problem, const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs,
                    SavingsShape shape) {
  std::vector<Saving> savings;
  savings.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    const double di = problem.distanceToDepot(static_cast<std::size_t>(i));
    const double dj = problem.distanceToDepot(static_cast<std::size_t>(j));
    const double dij = problem.distance(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
    const double ranked = di + dj - shape.lambda * dij + shape.mu * std::abs(di - dj);
    // Zero savings merge too (ranked last): IoTDs on the depot's own position would otherwise
    // fly a UAV each, for the same energy.
    if (ranked >= 0.0 && di + dj - dij >= 0.0) savings.push_back({ranked, di + dj - dij, i, j});
  }
  std::sort(savings.begin(), savings.end(), [](const Saving& a, const Saving& b) {
    if (a.ranked != b.ranked) return a.ranked > b.ranked;
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  });
  // Merges are ranked by the shaped saving but priced by the true one.
  Chains chains(problem);
  for (const Saving& s : savings) chains.tryMerge(s.i, s.j, s.metres);
  return chains.plan();
}

}  // namespace

Plan clarkeWright(const ProblemData& problem, SavingsShape shape) {
  return mergeBySavings(problem, candidatePairs(problem), shape);
}

namespace {
std::size_t strideFor(std::size_t n, std::size_t shapeStride) {
  return std::max<std::size_t>({1, n / 1000, shapeStride});
}
}  // namespace

std::size_t savingsShapeCount(std::size_t n, std::size_t shapeStride) {
  const std::size_t stride = strideFor(n, shapeStride);
  return (kSavingsShapes + stride - 1) / stride;
}

Plan solveSavings(const ProblemData& problem, std::size_t threads, std::size_t shapeStride) {
  const auto pairs = candidatePairs(problem);
  // The shape grid: λ 0.5 … 2.0 and μ 0 … 1.4 in steps of 0.1 (240 shapes). Savings plans
  // react to the shape erratically, so many cheap passes beat a few careful ones. Above 1000
  // IoTDs every k-th shape is kept, so the work stays about that of 1000 IoTDs.
  std::vector<SavingsShape> shapes;
  for (int l = 5; l <= 20; ++l)
    for (int m = 0; m <= 14; ++m) shapes.push_back({l / 10.0, m / 10.0});
  const std::size_t stride = strideFor(problem.size(), shapeStride);
  // The shapes are independent: they run side by side on the cores there are (N = 10 000:
  // 2.3 s on one core of the 2-core machine).
  const std::size_t shapeThreads = problem.size() >= 200 ? std::min<std::size_t>(8, threadsOrEveryCore(threads)) : 1;
  std::vector<std::pair<double, Plan>> ranked((shapes.size() + stride - 1) / stride);
  forEachInParallel(ranked.size(), shapeThreads, [&](std::size_t k) {
    Plan plan = mergeBySavings(problem, pairs, shapes[k * stride]);
    ranked[k] = {evaluatePlan(problem, plan).totalEnergyJ, std::move(plan)};
  });
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });

  // The best few get a route-by-route polish (2-opt and or-opt inside each route; no IoTD
  // changes its UAV); the least total energy wins. Above 1000 IoTDs fewer (as fewer shapes
  // run): the polish is most of the time there.
  const std::size_t polished = std::max<std::size_t>(2, kPolished / stride);
  const search::SearchData data(problem);
  const auto neighbours = search::nearestNeighbours(data, 40);
  search::LocalSearchOptions polish;
  polish.betweenRoutes = false;
  std::vector<std::pair<double, Plan>> polishedPlans(std::min(polished, ranked.size()));
  forEachInParallel(polishedPlans.size(), shapeThreads, [&](std::size_t k) {
    search::SearchSolution solution(data, ranked[k].second);
    Rng rng(1);
    search::LocalSearch(data, neighbours, polish).run(solution, rng);
    polishedPlans[k] = {solution.energyJ(), solution.toPlan()};
  });
  Plan best;
  double bestEnergy = std::numeric_limits<double>::infinity();
  for (auto& [energy, plan] : polishedPlans)  // in rank order: ties go to the better-ranked shape, as before
    if (energy < bestEnergy - 1e-9) {
      bestEnergy = energy;
      best = std::move(plan);
    }
  return search::joinRoutesAtTheDepot(problem, std::move(best));
}

}  // namespace autowpt::heuristics
