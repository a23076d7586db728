#include "search/SearchData.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace autowpt::search {

namespace {
/// The nodes of the k least (distance, node) pairs, nearest first (ties to the lower node).
std::vector<int> nearestOf(std::vector<std::pair<double, int>>& candidates, int k) {
  std::partial_sort(candidates.begin(), candidates.begin() + k, candidates.end());
  std::vector<int> list;
  list.reserve(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) list.push_back(candidates[static_cast<std::size_t>(i)].second);
  return list;
}
}  // namespace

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
  flights_ = problem.flights();
}

namespace {

/// Each client's k nearest by `distance`, by scanning every pair.
template <typename Distance>
std::vector<std::vector<int>> nearestByScan(const SearchData& data, int k, const Distance& distance) {
  const int n = data.numClients();
  k = std::max(0, std::min(k, n - 1));
  std::vector<std::vector<int>> lists(static_cast<std::size_t>(n) + 1);
  std::vector<std::pair<double, int>> candidates;
  candidates.reserve(static_cast<std::size_t>(n));
  for (int u = 1; u <= n; ++u) {
    candidates.clear();
    for (int v = 1; v <= n; ++v)
      if (v != u) candidates.emplace_back(distance(u, v), v);
    // Ties by node number keep the lists, and so the search, deterministic.
    lists[static_cast<std::size_t>(u)] = nearestOf(candidates, k);
  }
  return lists;
}

/// The same from a grid searched ring by ring (nearestNeighbours' comment); by scan up to 500.
template <typename Distance>
std::vector<std::vector<int>> nearestByRings(const SearchData& data, int k, const Distance& distance) {
  constexpr int kScanUpTo = 500;
  const int n = data.numClients();
  k = std::max(0, std::min(k, n - 1));
  if (n <= kScanUpTo || k == 0) return nearestByScan(data, k, distance);
  double minX = INFINITY, maxX = -INFINITY, minY = INFINITY, maxY = -INFINITY;
  for (int u = 1; u <= n; ++u) {
    minX = std::min(minX, data.x(u)), maxX = std::max(maxX, data.x(u));
    minY = std::min(minY, data.y(u)), maxY = std::max(maxY, data.y(u));
  }
  const double width = maxX - minX, height = maxY - minY;
  // About two clients per cell; a degenerate (collinear) field gets cells along its long side.
  double cell = std::sqrt(std::max(width * height, 1e-12) * 2.0 / n);
  cell = std::max(cell, std::max(width, height) * 2.0 / n);
  if (!(cell > 0.0) || !std::isfinite(cell)) return nearestByScan(data, k, distance);  // every client on one spot
  const int gx = static_cast<int>(width / cell) + 1, gy = static_cast<int>(height / cell) + 1;
  auto cellX = [&](int u) { return std::min(gx - 1, static_cast<int>((data.x(u) - minX) / cell)); };
  auto cellY = [&](int u) { return std::min(gy - 1, static_cast<int>((data.y(u) - minY) / cell)); };
  // Clients sorted by cell (a counting sort): cell c holds members[start[c] … start[c + 1]).
  std::vector<int> start(static_cast<std::size_t>(gx) * gy + 1, 0), members(static_cast<std::size_t>(n));
  for (int u = 1; u <= n; ++u) ++start[static_cast<std::size_t>(cellY(u)) * gx + cellX(u) + 1];
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int u = 1; u <= n; ++u) members[static_cast<std::size_t>(fill[static_cast<std::size_t>(cellY(u)) * gx + cellX(u)]++)] = u;

  // A point outside ring r lies farther than r·cell from u; under rounding, a distance D is
  // below every such point's once D + 0.5 < r·cell.
  const double slack = data.roundedDistances() ? 0.5 : 0.0;
  std::vector<std::vector<int>> lists(static_cast<std::size_t>(n) + 1);
  std::vector<std::pair<double, int>> candidates, kth;
  for (int u = 1; u <= n; ++u) {
    candidates.clear();
    const int cx = cellX(u), cy = cellY(u);
    for (int r = 0;; ++r) {
      for (int y = cy - r; y <= cy + r; ++y) {
        if (y < 0 || y >= gy) continue;
        const bool edge = y == cy - r || y == cy + r;
        for (int x = cx - r; x <= cx + r; x += edge ? 1 : 2 * r) {
          if (x >= 0 && x < gx) {
            const std::size_t c = static_cast<std::size_t>(y) * gx + x;
            for (int m = start[c]; m < start[c + 1]; ++m) {
              const int v = members[static_cast<std::size_t>(m)];
              if (v != u) candidates.emplace_back(distance(u, v), v);
            }
          }
          if (!edge && r == 0) break;
        }
      }
      const bool everything = cx - r <= 0 && cy - r <= 0 && cx + r >= gx - 1 && cy + r >= gy - 1;
      if (static_cast<int>(candidates.size()) >= k) {
        kth.assign(candidates.begin(), candidates.end());
        std::nth_element(kth.begin(), kth.begin() + (k - 1), kth.end());
        if (kth[static_cast<std::size_t>(k - 1)].first + slack < r * cell || everything) break;
      } else if (everything) {
        break;
      }
    }
    lists[static_cast<std::size_t>(u)] = nearestOf(candidates, k);
  }
  return lists;
}

/// Round no-fly zones: client u's k nearest by flown distance (ties to the lower node), from
/// its nearest by straight distance (`byStraight`, nearest first): a flown distance is found in
/// that order until the next straight one, a lower bound, is above the k-th flown so far (no
/// later client can be nearer); when `byStraight` ends first, every client is bounded so.
std::vector<int> nearestFlown(const SearchData& data, int u, const std::vector<int>& byStraight, int k) {
  if (k == 0) return {};
  auto straight = [&](int v) { return data.straightDistance(u, v); };
  std::vector<std::pair<double, int>> least;  // a max-heap of the k least (flown, node) so far
  auto nearEnough = [&](int v) {  // a hair of slack: a path's length is a sum of roundings
    return static_cast<int>(least.size()) < k || straight(v) <= least.front().first * (1.0 + 1e-12);
  };
  auto consider = [&](int v) {
    least.emplace_back(data.distance(u, v), v);
    std::push_heap(least.begin(), least.end());
    if (static_cast<int>(least.size()) > k) {
      std::pop_heap(least.begin(), least.end());
      least.pop_back();
    }
  };
  bool settled = false;
  for (int v : byStraight) {
    if (!nearEnough(v)) {
      settled = true;
      break;
    }
    consider(v);
  }
  if (!settled && static_cast<int>(byStraight.size()) < data.numClients() - 1) {
    std::vector<char> seen(static_cast<std::size_t>(data.numClients()) + 1, 0);
    for (int v : byStraight) seen[static_cast<std::size_t>(v)] = 1;
    for (int v = 1; v <= data.numClients(); ++v)
      if (v != u && !seen[static_cast<std::size_t>(v)] && nearEnough(v)) consider(v);
  }
  std::sort_heap(least.begin(), least.end());
  std::vector<int> list;
  list.reserve(least.size());
  for (const auto& [metres, v] : least) list.push_back(v);
  return list;
}

}  // namespace

std::vector<std::vector<int>> nearestNeighboursByScan(const SearchData& data, int k) {
  return nearestByScan(data, k, [&](int u, int v) { return data.distance(u, v); });
}

std::vector<std::vector<int>> nearestNeighbours(const SearchData& data, int k) {
  if (!data.flownRoundZones()) return nearestByRings(data, k, [&](int u, int v) { return data.distance(u, v); });
  // Round no-fly zones a flown distance not yet known costs a path search, and the rings (or,
  // at N ≤ 500, the scan) would find one for every client they pass: twice k nearest by straight
  // distance first, then only the flown distances that can be among the k least.
  const int n = data.numClients();
  k = std::max(0, std::min(k, n - 1));
  const auto byStraight = nearestByRings(data, std::min(n - 1, 2 * k), [&](int u, int v) { return data.straightDistance(u, v); });
  std::vector<std::vector<int>> lists(static_cast<std::size_t>(n) + 1);
  for (int u = 1; u <= n; ++u) lists[static_cast<std::size_t>(u)] = nearestFlown(data, u, byStraight[static_cast<std::size_t>(u)], k);
  return lists;
}

}  // namespace autowpt::search
