#pragma once
// The distance oracle of no-fly zones (issue 48): the shortest path between two points that stays
// at least the clearance away from every zone. A leg is clear when its distance to every zone is
// the clearance or more (exact, geometry/Zones.h); the shortest clear path bends only around
// zones' convex corners (a hole's corners that point into it), where it follows an arc of the
// clearance's radius, flown here as the corners of a polygon circumscribing that arc
// (`arcPoints` a full turn: a detour at most 1/cos(π/arcPoints) of the exact one around each
// corner, 2 % at the default 16; with no clearance the corners themselves, exactly). Candidates
// are those points that are clear; the path is the shortest over the clear legs between them
// whose legs are tangent at both ends (a shortest path turns round what it bends at): an A*
// search from the candidates near the leg (a detour is mostly a few % longer than the straight
// leg), which tests a leg from an end only when it reaches it; a whole row (distancesFrom) is one
// Dijkstra. A leg reads only the edges of the zones whose box, grown by the clearance, it
// crosses (bench_clear_paths, docs/benchmarks.md).

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cmath>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "geometry/Zones.h"

namespace autowpt::geometry {

struct ClearPath {
  std::vector<Point> waypoints;  ///< from the start to the end, both included; empty: no clear path
  double lengthM = 0.0;
};

class ClearPaths {
 public:
  /// `zones` must be well-formed (zoneDefect ""), `clearanceM` ≥ 0, `arcPoints` ≥ 4. `prune`
  /// false keeps every clear leg between candidates, tangent or not (the tests' reference).
  ClearPaths(std::vector<Zone> zones, double clearanceM, int arcPoints = 16, bool prune = true);

  /// The distance from `p` to the nearest zone (0 inside one), +inf without zones.
  double distanceToZones(Point p) const;
  /// Whether `p` is at least the clearance from every zone.
  bool clear(Point p) const;
  /// Whether the leg a–b keeps at least the clearance from every zone.
  bool legClear(Point a, Point b) const;
  /// The shortest clear path a → b (a straight leg when it is clear); no waypoints when either
  /// end is not clear or no path exists (an end walled in).
  ClearPath shortest(Point a, Point b) const;
  /// What searches learn of one stop's legs to the candidates, for the next search from that
  /// stop (a caller's, one per stop, candidates().size() entries, zeroed): per candidate,
  /// unknown, joined (a tangent clear leg) or apart. Threads may share one.
  using LegMemo = std::atomic<std::uint8_t>;
  /// For ends known to be clear: whether the straight leg is clear, and (when it is not) the
  /// length of the shortest path, +inf when there is none; the memos, when given, a's and b's.
  bool legClearBetweenClear(Point a, Point b) const { return endpointsFreeLegClear(a, b); }
  double detourLength(Point a, Point b, LegMemo* fromA = nullptr, LegMemo* toB = nullptr) const;
  /// The waypoints the shortest clear path a → b turns at, its ends left out: none when the leg
  /// is straight (or no path exists). What a plan file states for a leg.
  std::vector<Point> detour(Point a, Point b) const;

  /// The shortest clear distance between every two of `points`, row-major n × n and symmetric
  /// (what planners read): one search from each point instead of one a pair. +inf where no path
  /// exists or a point is not clear (0 on the diagonal).
  std::vector<double> distanceTable(const std::vector<Point>& points) const;

  /// The shortest clear distance from `from` to each of `to` (+inf where none): one search.
  std::vector<double> distancesFrom(Point from, const std::vector<Point>& to) const;

  const std::vector<Point>& candidates() const { return nodes_; }
  double clearanceM() const { return clearance_; }

 private:
  struct Edge {
    Point a, b;
    int zone;
  };
  /// Whether a shortest path may leave node i for q: only along a line tangent to the polygon
  /// node i lies on (the circumscribing polygon round its corner, or with no clearance the zone's
  /// own ring), which lies wholly on one side of it.
  bool towards(std::size_t i, Point q) const;
  bool endpointsFreeLegClear(Point a, Point b) const;
  /// The candidates a clear leg from `p` reaches, tangent at the candidate.
  std::vector<int> linksOf(Point p) const;
  /// shortest() for clear ends.
  ClearPath between(Point a, Point b) const;
  /// between() when the straight leg is not clear.
  ClearPath pathAround(Point a, Point b, LegMemo* fromA, LegMemo* toB) const;
  /// The shortest path a → b (neither straight nor walled in) that is at most `bound` long (+inf:
  /// any); none when there is no such path.
  ClearPath searchWithin(Point a, Point b, double bound, LegMemo* fromA, LegMemo* toB) const;
  static constexpr std::uint8_t kUnknown = 0, kJoined = 1, kApart = 2;
  /// Whether a tangent clear leg joins candidate v to p (by the memo, when it knows).
  bool joins(LegMemo* memo, std::size_t v, Point p) const;
  /// a → b given spread(a)'s `best`, when the straight leg is not clear: the least best[v] + |vb|
  /// over the candidates v a tangent clear leg joins to b.
  double nearestThrough(const std::vector<double>& best, Point b) const;
  /// Every candidate's distance from `p` over the graph (`links` = linksOf(p)), into `best`.
  void spread(Point p, const std::vector<int>& links, std::vector<double>& best) const;
  /// a → b given spread(a)'s `best` and linksOf(b): straight when clear, else by the graph.
  double through(Point a, const std::vector<double>& best, Point b, const std::vector<int>& linksOfB) const;

  std::vector<Zone> zones_;
  double clearance_;
  std::vector<Edge> edges_;                ///< every zone's edges, a zone's together
  struct Box {
    Point lo, hi;  ///< the zone's (or a run of its edges') box grown by the clearance
    int first, end;  ///< its edges in edges_
    int firstBlock = 0, endBlock = 0;  ///< a zone's runs of edges in blocks_
  };
  std::vector<Box> boxes_;
  static constexpr int kBlock = 8;
  std::vector<Box> blocks_;
  /// Whether the leg a–b meets `box` (a zone's box grown by the clearance).
  bool crossesBox(Point a, Point b, const Box& box) const;
  /// The grown boxes on a uniform grid: per cell, the zones whose box overlaps it.
  struct BoxGrid {
    Point lo;
    int side = 1;
    double cellW = 1, cellH = 1;
    std::vector<std::vector<int>> cells;  ///< row-major, side × side
    // Clamped before the cast: a point far outside the grid maps to its edge.
    int column(double x) const { return static_cast<int>(std::clamp((x - lo.x) / cellW, 0.0, side - 1.0)); }
    int row(double y) const { return static_cast<int>(std::clamp((y - lo.y) / cellH, 0.0, side - 1.0)); }
  };
  BoxGrid grid_;
  void buildBoxGrid();
  /// Calls visit(zone) for each zone whose grown box may meet the segment a–b, each once, until
  /// visit returns false (then false).
  template <typename Visit>
  bool forZonesAlong(Point a, Point b, Visit&& visit) const;
  /// The candidates on a uniform grid (counting-sorted: cell c holds members[start[c] … start[c + 1])).
  struct CandidateGrid {
    Point lo{0, 0}, hi{0, 0};
    int side = 1;
    double cellW = 1, cellH = 1;
    std::vector<int> start, members;
    int column(double x) const { return static_cast<int>(std::clamp((x - lo.x) / cellW, 0.0, side - 1.0)); }
    int row(double y) const { return static_cast<int>(std::clamp((y - lo.y) / cellH, 0.0, side - 1.0)); }
  };
  CandidateGrid candidateGrid_;
  void buildCandidateGrid();
  /// Calls visit(v) for every candidate v with |av| + |vb| ≤ bound (every one for +inf), in
  /// cell order.
  template <typename Visit>
  void forCandidatesWithin(Point a, Point b, double bound, Visit&& visit) const;
  std::vector<Point> nodes_;               ///< the clear corner points
  /// Per node, what towards() reads: its position, its neighbours on the polygon it lies on
  /// relative to it, and the farther neighbour's squared distance.
  struct Tangent {
    double x, y, beforeX, beforeY, afterX, afterY, reachSquared;
  };
  std::vector<Tangent> tangents_;
  static void throughKeys(const Tangent* tangents, const double* best, std::size_t count, double bx, double by, bool prune, double* key);
  bool prune_ = true;
  /// detour()'s answers by their ends (a leg asked for again costs a lookup), at most kDetoursKept.
  struct LegKey {
    double ax, ay, bx, by;
    bool operator==(const LegKey&) const = default;
  };
  struct LegHash {
    std::size_t operator()(const LegKey& k) const {
      const std::hash<double> h;
      return h(k.ax) ^ (h(k.ay) * 31) ^ (h(k.bx) * 1009) ^ (h(k.by) * 100003);
    }
  };
  static constexpr std::size_t kDetoursKept = 1'000'000;
  mutable std::mutex detourMutex_;
  mutable std::unordered_map<LegKey, std::vector<Point>, LegHash> detours_;
  mutable std::mutex rowMutex_;  ///< distancesFrom()'s last question and answer
  mutable Point lastRowFrom_{NAN, NAN};
  mutable std::vector<Point> lastRowTo_;
  mutable std::vector<double> lastRow_;
  std::vector<std::vector<std::pair<int, double>>> visible_;  ///< per node, the nodes a clear leg reaches, and its length
};

/// The oracle of a scenario's zones and clearance, built once and shared: a scenario read, then
/// validated and planned, prepares it once (the last few are kept; thread-safe). Null without zones.
std::shared_ptr<const ClearPaths> clearPathsOf(const Scenario& scenario);


}  // namespace autowpt::geometry
