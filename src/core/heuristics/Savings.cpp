#include "heuristics/Savings.h"

#include <algorithm>
#include <cstdint>

#include "search/SearchData.h"

namespace autowpt::heuristics {

namespace {

struct Saving {
  double value;
  std::int32_t i, j;  // IoTD indices, i < j
};

constexpr std::size_t kAllPairsUpTo = 3000;
constexpr int kNeighbourPairs = 100;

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

}  // namespace

Plan solveSavings(const ProblemData& problem, double lambda, double mu, double nu) {
  const std::size_t n = problem.size();
  std::vector<Saving> savings;
  double meanData = 0.0, meanDepot = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    meanData += problem.dataBits(i) / static_cast<double>(n);
    meanDepot += problem.distanceToDepot(i) / static_cast<double>(n);
  }
  auto add = [&](std::size_t i, std::size_t j) {
    const double di = problem.distanceToDepot(i), dj = problem.distanceToDepot(j), dij = problem.distance(i, j);
    const double s = di + dj - lambda * dij + mu * std::abs(di - dj) +
                     nu * meanDepot * (problem.dataBits(i) + problem.dataBits(j)) / (meanData > 0 ? meanData : 1.0);
    if (s > 0.0) savings.push_back({s, static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)});
  };
  if (n <= kAllPairsUpTo) {
    savings.reserve(n * (n - (n > 0 ? 1 : 0)) / 2);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) add(i, j);
  } else {
    const search::SearchData data(problem);
    std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
    const auto neighbours = search::nearestNeighbours(data, kNeighbourPairs);
    for (std::size_t u = 1; u <= n; ++u)
      for (int v : neighbours[u]) {
        const auto i = static_cast<std::int32_t>(u - 1), j = static_cast<std::int32_t>(v - 1);
        pairs.emplace_back(std::min(i, j), std::max(i, j));
      }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    for (const auto& [i, j] : pairs) add(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
  }
  std::sort(savings.begin(), savings.end(), [](const Saving& a, const Saving& b) {
    if (a.value != b.value) return a.value > b.value;
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  });
  Chains chains(problem);
  for (const Saving& s : savings)
    chains.tryMerge(s.i, s.j, problem.distanceToDepot(static_cast<std::size_t>(s.i)) +
                                  problem.distanceToDepot(static_cast<std::size_t>(s.j)) -
                                  problem.distance(static_cast<std::size_t>(s.i), static_cast<std::size_t>(s.j)));
  return chains.plan();
}

}  // namespace autowpt::heuristics
