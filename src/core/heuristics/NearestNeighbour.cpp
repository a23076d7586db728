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
/// became about O(1) for the nearby case. Cells and blocks of kBlock × kBlock cells keep their
/// least unserved datum (+inf when empty). As the served region around the depot grows, each
/// route's first search would otherwise walk every empty cell out to the frontier (a million
/// IoTDs: 38 s), and near a route's end, when only small data fit, a scan for them would read
/// every IoTD of the field: so the search starts at the first block ring holding anything that
/// fits and steps over blocks and cells that hold nothing that does.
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
    blockColumns_ = (columns_ + kBlock - 1) / kBlock;
    blockRows_ = (rows_ + kBlock - 1) / kBlock;
    cells_.resize(static_cast<std::size_t>(columns_ * rows_));
    cellLeast_.assign(cells_.size(), kNothing);
    blockLeast_.assign(static_cast<std::size_t>(blockColumns_ * blockRows_), kNothing);
    slot_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Point p = problem.position(i);
      auto& c = cells_[static_cast<std::size_t>(row(p.y) * columns_ + column(p.x))];
      slot_[i] = c.size();
      c.push_back(i);
      const double data = problem.dataBits(i);
      double& cellLeast = cellLeast_[static_cast<std::size_t>(row(p.y) * columns_ + column(p.x))];
      cellLeast = std::min(cellLeast, data);
      double& blockLeast = blockLeast_[blockOf(column(p.x), row(p.y))];
      blockLeast = std::min(blockLeast, data);
    }
  }

  void remove(std::size_t i) {
    const Point p = problem_.position(i);
    auto& c = cells_[static_cast<std::size_t>(row(p.y) * columns_ + column(p.x))];
    const std::size_t at = slot_[i];
    c[at] = c.back();
    slot_[c[at]] = at;
    c.pop_back();
    const long x = column(p.x), y = row(p.y);
    double least = kNothing;
    for (std::size_t member : c) least = std::min(least, problem_.dataBits(member));
    cellLeast_[static_cast<std::size_t>(y * columns_ + x)] = least;
    // The block's least datum from its cells' (at most kBlock² of them).
    const long bx0 = (x / kBlock) * kBlock, by0 = (y / kBlock) * kBlock;
    least = kNothing;
    for (long cy = by0; cy < std::min(rows_, by0 + kBlock); ++cy)
      for (long cx = bx0; cx < std::min(columns_, bx0 + kBlock); ++cx)
        least = std::min(least, cellLeast_[static_cast<std::size_t>(cy * columns_ + cx)]);
    blockLeast_[blockOf(x, y)] = least;
  }

  /// Improves (best, bestDistance) with the nearest unserved member that `fits` (ties to the
  /// lower index, as a scan over all would choose), looking no farther than `maxDistance`;
  /// members holding more than `storageBits` never fit.
  template <typename Fits>
  void nearest(Point at, std::size_t atIotd, double maxDistance, double storageBits, const Fits& fits, std::size_t& best, double& bestDistance) const {
    const long cx = column(at.x), cy = row(at.y);
    // Rounded distances (CVRPLIB) may be up to 0.5 m below the Euclidean one.
    const double slack = problem_.scenario().distanceRule == DistanceRule::RoundedEuclidean ? 0.5 : 0.0;
    // Rings are squares, distances circles: a ring reached at its corner (the depot in a
    // corner of a served quarter disc) holds far more cells than the disc; cells and blocks
    // wholly beyond the best distance so far are skipped by their rectangle's distance.
    auto beyond = [&](long x0, long y0, long x1, long y1) {  // cells x0 … x1, y0 … y1
      const double dx = std::max({0.0, origin_.x + static_cast<double>(x0) * cell_ - at.x, at.x - (origin_.x + static_cast<double>(x1 + 1) * cell_)});
      const double dy = std::max({0.0, origin_.y + static_cast<double>(y0) * cell_ - at.y, at.y - (origin_.y + static_cast<double>(y1 + 1) * cell_)});
      const double d = std::sqrt(dx * dx + dy * dy) - slack;
      return d > bestDistance || d > maxDistance;
    };
    auto scanCell = [&](long x, long y) {
      const auto at_ = static_cast<std::size_t>(y * columns_ + x);
      if (cellLeast_[at_] > storageBits || beyond(x, y, x, y)) return;
      for (std::size_t i : cells_[at_]) {
        // The flown distance (round no-fly zones never shorter than the straight one the
        // cells are skipped by).
        const double d = atIotd == ProblemData::kDepot ? problem_.distanceToDepot(i) : problem_.distance(atIotd, i);
        if (d > bestDistance || (d == bestDistance && i > best)) continue;
        if (!fits(i, d)) continue;
        best = i;
        bestDistance = d;
      }
    };
    // A line of cells from `first` to `last` along x at row `fixed` (or along y at column
    // `fixed`), stepping over blocks that are empty, hold nothing that fits or lie beyond.
    auto scanLine = [&](bool alongX, long fixed, long first, long last) {
      for (long t = first; t <= last;) {
        const long x = alongX ? t : fixed, y = alongX ? fixed : t;
        const long bx = x / kBlock * kBlock, by = y / kBlock * kBlock;
        if (blockLeast_[blockOf(x, y)] > storageBits || beyond(bx, by, bx + kBlock - 1, by + kBlock - 1)) {
          t = (t / kBlock + 1) * kBlock;
          continue;
        }
        scanCell(x, y);
        ++t;
      }
    };
    const long maxRing = std::max(columns_, rows_) + 1;
    for (long ring = firstRingWorthSearching(cx, cy, storageBits); ring <= maxRing; ++ring) {
      // Every IoTD in this ring is at least (ring − 1) cells away.
      const double lowerBound = (static_cast<double>(ring) - 1.0) * cell_ - slack;
      if (lowerBound > bestDistance || lowerBound > maxDistance) break;
      if (ring == 0) {
        scanCell(cx, cy);
        continue;
      }
      const long x0 = std::max(0L, cx - ring), x1 = std::min(columns_ - 1, cx + ring);
      const long y0 = std::max(0L, cy - ring + 1), y1 = std::min(rows_ - 1, cy + ring - 1);
      if (cy - ring >= 0) scanLine(true, cy - ring, x0, x1);
      if (cy + ring < rows_) scanLine(true, cy + ring, x0, x1);
      if (cx - ring >= 0) scanLine(false, cx - ring, y0, y1);
      if (cx + ring < columns_) scanLine(false, cx + ring, y0, y1);
    }
  }

 private:
  static constexpr long kBlock = 8;
  static constexpr double kNothing = std::numeric_limits<double>::infinity();  ///< least datum of no IoTD

  long column(double x) const { return std::clamp(static_cast<long>((x - origin_.x) / cell_), 0L, columns_ - 1); }
  long row(double y) const { return std::clamp(static_cast<long>((y - origin_.y) / cell_), 0L, rows_ - 1); }
  std::size_t blockOf(long x, long y) const { return static_cast<std::size_t>((y / kBlock) * blockColumns_ + x / kBlock); }

  /// The innermost cell ring around (cx, cy) that may hold an unserved IoTD of at most
  /// `storageBits`: block rings around its block are searched for the first that holds one
  /// (R); every cell closer than (R − 1)·kBlock + 1 rings lies in a block of a ring below R.
  long firstRingWorthSearching(long cx, long cy, double storageBits) const {
    const long bx = cx / kBlock, by = cy / kBlock;
    const long maxBlockRing = std::max(blockColumns_, blockRows_);
    for (long r = 0; r <= maxBlockRing; ++r) {
      for (long y = std::max(0L, by - r); y <= std::min(blockRows_ - 1, by + r); ++y) {
        const bool edgeRow = y == by - r || y == by + r;
        for (long x = bx - r; x <= bx + r; x += (edgeRow || r == 0) ? 1 : 2 * r)
          if (x >= 0 && x < blockColumns_ && blockLeast_[static_cast<std::size_t>(y * blockColumns_ + x)] <= storageBits)
            return r == 0 ? 0 : (r - 1) * kBlock + 1;
      }
    }
    return std::max(columns_, rows_) + 2;  // nothing unserved at all
  }

  const ProblemData& problem_;
  Point origin_;
  double cell_ = 1.0;
  long columns_ = 1, rows_ = 1;
  long blockColumns_ = 1, blockRows_ = 1;
  std::vector<std::vector<std::size_t>> cells_;
  std::vector<double> cellLeast_;  ///< least datum (bits) unserved in each cell; +inf if none
  std::vector<double> blockLeast_; ///< the same per block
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
    std::size_t atIotd = ProblemData::kDepot;
    for (;;) {
      // Nothing can fit when the storage is below every datum, or the battery below the way
      // home plus the least hover (every candidate's detour home is at least the direct way).
      if (storageLeftBits < leastUnservedData()) break;
      // (Rounded distances may break the triangle inequality by up to a metre.)
      const double roundingM = problem.scenario().distanceRule == DistanceRule::RoundedEuclidean ? 1.0 : 0.0;
      const double homeM = (atIotd == ProblemData::kDepot ? 0.0 : problem.distanceToDepot(atIotd)) - roundingM;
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
      unserved.nearest(at, atIotd, reachM, storageLeftBits, fits, best, bestDistance);
      if (best == n) break;  // nothing fits: back to the depot
      unserved.remove(best);
      served[best] = 1;
      ++servedCount;
      route.iotds.push_back(best);
      batteryLeftJ -= flightJPerM * bestDistance + problem.hoverEnergy(best);
      storageLeftBits -= problem.dataBits(best);
      at = problem.position(best);
      atIotd = best;
    }
    // validateScenario guarantees every IoTD fits a fresh UAV, so a route is never empty.
    if (route.iotds.empty()) throw std::logic_error("nearest: an IoTD fits no fresh UAV");
    plan.routes.push_back(std::move(route));
  }
  return plan;
}

}  // namespace autowpt::heuristics
