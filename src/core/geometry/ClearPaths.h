#pragma once
// The distance oracle of no-fly zones (issue 48): the shortest path between two points that stays
// at least the clearance away from every zone. A leg is clear when its distance to every zone is
// the clearance or more (exact, geometry/Zones.h); the shortest clear path bends only around
// zones' corners, where it follows an arc of the clearance's radius, flown here as the corners of
// a polygon circumscribing that arc (`arcPoints` a full turn: a detour at most 1/cos(π/arcPoints)
// of the exact one around each corner, 2 % at the default 16; with no clearance the corners
// themselves, exactly). Candidates are those points clear of every zone; the path is the
// shortest over the legs between them that are clear (Dijkstra).
//
// This first version tests every pair of candidates (O(V²·E) to prepare): correct on any zones,
// quick for tens of zones of few corners; the spatial index and pruning of the targets
// come next.

#include <vector>

#include "geometry/Zones.h"

namespace autowpt::geometry {

struct ClearPath {
  std::vector<Point> waypoints;  ///< from the start to the end, both included; empty: no clear path
  double lengthM = 0.0;
};

class ClearPaths {
 public:
  /// `zones` must be well-formed (zoneDefect ""), `clearanceM` ≥ 0, `arcPoints` ≥ 4.
  ClearPaths(std::vector<Zone> zones, double clearanceM, int arcPoints = 16);

  /// The distance from `p` to the nearest zone (0 inside one), +inf without zones.
  double distanceToZones(Point p) const;
  /// Whether `p` is at least the clearance from every zone.
  bool clear(Point p) const;
  /// Whether the leg a–b keeps at least the clearance from every zone.
  bool legClear(Point a, Point b) const;
  /// The shortest clear path a → b (a straight leg when it is clear); no waypoints when either
  /// end is not clear or no path exists (an end walled in).
  ClearPath shortest(Point a, Point b) const;

  const std::vector<Point>& candidates() const { return nodes_; }

 private:
  std::vector<Zone> zones_;
  double clearance_;
  std::vector<Point> nodes_;                     ///< the clear corner points
  std::vector<std::vector<int>> visible_;        ///< per node, the nodes a clear leg reaches
};

/// The distance between segments a–b and c–d (0 when they touch).
double segmentDistance(Point a, Point b, Point c, Point d);

}  // namespace autowpt::geometry
