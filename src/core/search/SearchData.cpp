#include "search/SearchData.h"

#include <algorithm>
#include <numeric>

namespace autowpt::search {

SearchData::SearchData(const ProblemData& problem)
    : flightJPerM_(problem.flightJoulesPerMetre()),
      batteryJ_(problem.batteryJ()),
      storageBits_(problem.storageBits()),
      rounded_(problem.scenario().distanceRule == DistanceRule::RoundedEuclidean) {
  const std::size_t n = problem.size();
  x_.reserve(n + 1);
  y_.reserve(n + 1);
  data_.reserve(n + 1);
  hover_.reserve(n + 1);
  x_.push_back(problem.depot().x);
  y_.push_back(problem.depot().y);
  data_.push_back(0.0);
  hover_.push_back(0.0);
  for (std::size_t i = 0; i < n; ++i) {
    x_.push_back(problem.position(i).x);
    y_.push_back(problem.position(i).y);
    data_.push_back(problem.dataBits(i));
    hover_.push_back(problem.hoverEnergy(i));
  }
}

std::vector<std::vector<int>> nearestNeighbours(const SearchData& data, int k) {
  const int n = data.numClients();
  k = std::max(0, std::min(k, n - 1));
  std::vector<std::vector<int>> lists(static_cast<std::size_t>(n) + 1);
  std::vector<std::pair<double, int>> candidates;
  candidates.reserve(static_cast<std::size_t>(n));
  for (int u = 1; u <= n; ++u) {
    candidates.clear();
    for (int v = 1; v <= n; ++v)
      if (v != u) candidates.emplace_back(data.distance(u, v), v);
    // Ties by node number keep the lists, and so the search, deterministic.
    std::partial_sort(candidates.begin(), candidates.begin() + k, candidates.end());
    auto& list = lists[static_cast<std::size_t>(u)];
    list.reserve(static_cast<std::size_t>(k));
    for (int i = 0; i < k; ++i) list.push_back(candidates[static_cast<std::size_t>(i)].second);
  }
  return lists;
}

}  // namespace autowpt::search
