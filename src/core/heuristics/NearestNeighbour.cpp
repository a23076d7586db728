#include "heuristics/NearestNeighbour.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

namespace autowpt::heuristics {

namespace {

/// The unserved IoTDs in a uniform grid of about two per cell, so "the nearest that fits" looks
/// at the cells around the UAV ring by ring instead of at every IoTD: O(N) work per step
/// became about O(1) for the nearby case, which is what lets a million IoTDs finish.
class UnservedGrid {
 public:
  explicit UnservedGrid(const ProblemData& problem) : problem_(problem) {
    const std::size_t n = problem.size();
    Point lo = problem.depot(), hi = problem.depot();
    for (std::size_t i = 0; i < n; ++i) {
      const Point p = problem.position(i);
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    origin_ = lo;
    const double width = std::max(hi.x - lo.x, 1e-9), height = std::max(hi.y - lo.y, 1e-9);
    const double cells = std::max(1.0, static_cast<double>(n) / 2.0);
    // Square cells of about two IoTDs each; for a thin field (all on a line) no thinner than
    // its length over the cell count, or the cells would number in the millions.
    cell_ = std::max(std::sqrt(width * height / cells), std::max(width, height) / cells);
    columns_ = std::max<long>(1, static_cast<long>(std::ceil(width / cell_)) + 1);
    rows_ = std::max<long>(1, static_cast<long>(std::ceil(height / cell_)) + 1);
    cells_.resize(static_cast<std::size_t>(columns_ * rows_));
    slot_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      auto& c = cells_[static_cast<std::size_t>(cellOf(problem.position(i)))];
      slot_[i] = c.size();
      c.push_back(i);
    }
  }

  void remove(std::size_t i) {
    auto& c = cells_[static_cast<std::size_t>(cellOf(problem_.position(i)))];
    const std::size_t at = slot_[i];
    c[at] = c.back();
    slot_[c[at]] = at;
    c.pop_back();
  }

  /// Improves (best, bestDistance) with the nearest unserved member that `fits` (ties to the
  /// lower index, as a scan over all would choose), looking no farther than `maxDistance`.
  template <typename Fits>
  void nearest(Point at, double maxDistance, const Fits& fits, std::size_t& best, double& bestDistance) const {
    const long cx = column(at.x), cy = row(at.y);
    // Rounded distances (CVRPLIB) may be up to 0.5 m below the Euclidean one.
    const double slack = problem_.scenario().distanceRule == DistanceRule::RoundedEuclidean ? 0.5 : 0.0;
    const long maxRing = std::max(columns_, rows_) + 1;
    for (long ring = 0; ring <= maxRing; ++ring) {
      // Every IoTD in this ring is at least (ring − 1) cells away.
      const double lowerBound = (static_cast<double>(ring) - 1.0) * cell_ - slack;
      if (lowerBound > bestDistance || lowerBound > maxDistance) break;
      for (long y = cy - ring; y <= cy + ring; ++y) {
        if (y < 0 || y >= rows_) continue;
        const bool edgeRow = y == cy - ring || y == cy + ring;
        for (long x = cx - ring; x <= cx + ring; x += edgeRow ? 1 : 2 * ring) {
          if (x >= 0 && x < columns_) {
            for (std::size_t i : cells_[static_cast<std::size_t>(y * columns_ + x)]) {
              const double d = problem_.scenario().distance(at, problem_.position(i));
              if (d > bestDistance || (d == bestDistance && i > best)) continue;
              if (!fits(i, d)) continue;
              best = i;
              bestDistance = d;
            }
          }
          if (ring == 0) break;
        }
      }
    }
  }

 private:
  long column(double x) const { return std::clamp(static_cast<long>((x - origin_.x) / cell_), 0L, columns_ - 1); }
  long row(double y) const { return std::clamp(static_cast<long>((y - origin_.y) / cell_), 0L, rows_ - 1); }
  long cellOf(Point p) const { return row(p.y) * columns_ + column(p.x); }

  const ProblemData& problem_;
  Point origin_;
  double cell_ = 1.0;
  long columns_ = 1, rows_ = 1;
  std::vector<std::vector<std::size_t>> cells_;
  std::vector<std::size_t> slot_;  ///< each IoTD's place in its cell
};

}  // namespace

Plan solveNearestNeighbour(const ProblemData& problem) {
  const std::size_t n = problem.size();
  const double flightJPerM = problem.flightJoulesPerMetre();
  UnservedGrid unserved(problem);
  double minHoverJ = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) minHoverJ = std::min(minHoverJ, problem.hoverEnergy(i));
  // The least datum still unserved (a min-heap, served entries dropped when they surface): a
  // UAV whose storage is below it is done without searching the field for what cannot fit.
  std::vector<std::pair<double, std::size_t>> byData;
  for (std::size_t i = 0; i < n; ++i) byData.emplace_back(problem.dataBits(i), i);
  std::make_heap(byData.begin(), byData.end(), std::greater<>());
  std::vector<char> served(n, 0);
  auto leastUnservedData = [&] {
    while (!byData.empty() && served[byData.front().second]) {
      std::pop_heap(byData.begin(), byData.end(), std::greater<>());
      byData.pop_back();
    }
    return byData.empty() ? std::numeric_limits<double>::infinity() : byData.front().first;
  };
  std::size_t servedCount = 0;
  Plan plan;
  plan.solver = "nearest";

  while (servedCount < n) {
    Route route;
    double batteryLeftJ = problem.batteryJ();
    double storageLeftBits = problem.storageBits();
    Point at = problem.depot();
    for (;;) {
      // Nothing can fit when the storage is below every datum, or the battery below the way
      // home plus the least hover (every candidate's detour home is at least the direct way).
      if (storageLeftBits < leastUnservedData()) break;
      // (Rounded distances may break the triangle inequality by up to a metre.)
      const double roundingM = problem.scenario().distanceRule == DistanceRule::RoundedEuclidean ? 1.0 : 0.0;
      const double homeM = problem.scenario().distance(at, problem.depot()) - roundingM;
      if (batteryLeftJ - (flightJPerM * homeM + minHoverJ) < 0.0) break;
      // A candidate d away needs at least flight·d: no need to look farther than that allows.
      const double reachM = flightJPerM > 0.0 ? batteryLeftJ / flightJPerM : std::numeric_limits<double>::infinity();
      const auto fits = [&](std::size_t i, double d) {
        if (problem.dataBits(i) > storageLeftBits) return false;
        const double needJ = flightJPerM * (d + problem.distanceToDepot(i)) + problem.hoverEnergy(i);
        return batteryLeftJ - needJ >= 0.0;
      };
      std::size_t best = n;
      double bestDistance = std::numeric_limits<double>::infinity();
      unserved.nearest(at, reachM, fits, best, bestDistance);
      if (best == n) break;  // nothing fits: back to the depot
      unserved.remove(best);
      served[best] = 1;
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
