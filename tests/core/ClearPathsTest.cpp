// The no-fly zones' distance oracle (geometry/ClearPaths.h): straight when clear, around zones
// within the stated bound of the exact detour, exactly the brute force over corner orderings
// without a clearance, every leg of every path clear, and no path where none exists.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "geometry/ClearPaths.h"

namespace autowpt::geometry {
namespace {

Zone box(double x0, double y0, double x1, double y1, std::string name = "box") {
  return {std::move(name), {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, {}};
}

double pathLength(const std::vector<Point>& w) {
  double total = 0.0;
  for (std::size_t i = 1; i < w.size(); ++i) total += std::hypot(w[i].x - w[i - 1].x, w[i].y - w[i - 1].y);
  return total;
}

void expectFlyable(const ClearPaths& oracle, const ClearPath& path, Point a, Point b) {
  ASSERT_GE(path.waypoints.size(), 2u);
  EXPECT_EQ(path.waypoints.front(), a);
  EXPECT_EQ(path.waypoints.back(), b);
  EXPECT_NEAR(path.lengthM, pathLength(path.waypoints), 1e-9 * (1 + path.lengthM));
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) EXPECT_TRUE(oracle.legClear(path.waypoints[i - 1], path.waypoints[i])) << i;
}

TEST(ClearPaths, AClearLegIsStraightAndAStopInsideAZoneHasNoPath) {
  const ClearPaths none({}, 10.0);
  const ClearPath straight = none.shortest({0, 0}, {30, 40});
  EXPECT_DOUBLE_EQ(straight.lengthM, 50.0);
  EXPECT_EQ(straight.waypoints.size(), 2u);
  const ClearPaths one({box(0, 0, 10, 10)}, 5.0);
  EXPECT_EQ(one.shortest({-20, 20}, {30, 20}).waypoints.size(), 2u);  // 10 m above the box: clear
  EXPECT_TRUE(one.shortest({5, 5}, {30, 30}).waypoints.empty());      // a stop inside the zone
  EXPECT_TRUE(one.shortest({12, 5}, {30, 30}).waypoints.empty());     // within its clearance
  EXPECT_TRUE(one.clear({15, 5}));                                    // exactly at the clearance
  EXPECT_FALSE(one.legClear({-20, 12}, {30, 12}));
  EXPECT_TRUE(one.legClear({-20, 15}, {30, 15}));  // along the clearance's edge
}

TEST(ClearPaths, AroundOneZoneTheDetourIsWithinTheArcBoundOfTheExactOne) {
  // The exact shortest path from (−D, 0) to (D, 0) over the square [−s, s]² grown by c: tangents
  // to the corners' circles, their arcs and the straight run over the top.
  const double s = 10, c = 5, D = 60;
  double previous = INFINITY;
  for (int arcPoints : {8, 16, 32}) {
    const ClearPaths oracle({box(-s, -s, s, s)}, c, arcPoints);
    const Point a{-D, 0}, b{D, 0};
    const ClearPath path = oracle.shortest(a, b);
    expectFlyable(oracle, path, a, b);
    const double cx = -s, cy = s, ax = cx - a.x, ay = cy - a.y, toCentre = std::hypot(ax, ay);
    const double tangent = std::sqrt(toCentre * toCentre - c * c);
    const double alpha = std::asin(c / toCentre), heading = std::atan2(ay, ax) + alpha;  // the tangent's direction
    // The tangent point's normal points at heading + π/2; the arc turns it to straight up.
    const double arc = c * heading;
    const double exact = 2 * (tangent + arc) + 2 * s;
    EXPECT_GE(path.lengthM, exact - 1e-6) << arcPoints;
    EXPECT_LE(path.lengthM, exact / std::cos(M_PI / arcPoints) + 1e-6) << arcPoints;
    EXPECT_LE(path.lengthM, previous + 1e-9) << arcPoints;  // more arc points, never a longer detour
    previous = path.lengthM;
  }
}

/// The shortest path over every ordering of every subset of the zones' corners (no clearance).
double bruteForce(const ClearPaths& oracle, const std::vector<Point>& corners, Point a, Point b) {
  double best = oracle.legClear(a, b) ? std::hypot(b.x - a.x, b.y - a.y) : INFINITY;
  std::vector<char> used(corners.size(), 0);
  std::function<void(Point, double, int)> extend = [&](Point at, double sofar, int depth) {
    if (sofar >= best) return;
    if (oracle.legClear(at, b)) best = std::min(best, sofar + std::hypot(b.x - at.x, b.y - at.y));
    if (depth == 5) return;
    for (std::size_t k = 0; k < corners.size(); ++k) {
      if (used[k] || !oracle.legClear(at, corners[k])) continue;
      used[k] = 1;
      extend(corners[k], sofar + std::hypot(corners[k].x - at.x, corners[k].y - at.y), depth + 1);
      used[k] = 0;
    }
  };
  extend(a, 0.0, 0);
  return best;
}

TEST(ClearPaths, WithoutAClearanceThePathIsTheBruteForceOverCornerOrderings) {
  std::mt19937_64 rng(4801);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  int detours = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // Two or three boxes and a triangle; touching or overlapping ones act as their union.
    std::vector<Zone> zones;
    for (int k = 0; k < 2 + trial % 2; ++k) {
      const double x = u(rng), y = u(rng);
      zones.push_back(box(x, y, x + 5 + u(rng) / 4, y + 5 + u(rng) / 4));
    }
    const double tx = u(rng), ty = u(rng);
    zones.push_back({"triangle", {{tx, ty}, {tx + 20, ty + 3}, {tx + 6, ty + 18}}, {}});
    const ClearPaths oracle(zones, 0.0);
    std::vector<Point> corners;
    for (const Zone& z : zones) corners.insert(corners.end(), z.outer.begin(), z.outer.end());
    for (int leg = 0; leg < 5; ++leg) {
      const Point a{u(rng), u(rng)}, b{u(rng), u(rng)};
      if (!oracle.clear(a) || !oracle.clear(b)) continue;
      const ClearPath path = oracle.shortest(a, b);
      const double expected = bruteForce(oracle, corners, a, b);
      if (!std::isfinite(expected)) continue;  // needs more than 5 corners: beyond the brute force
      expectFlyable(oracle, path, a, b);
      EXPECT_NEAR(path.lengthM, expected, 1e-9 * (1 + expected)) << "trial " << trial << " leg " << leg;
      detours += path.waypoints.size() > 2;
    }
  }
  EXPECT_GT(detours, 20);  // most cases go round something
}

TEST(ClearPaths, AStopWalledInHasNoPathAndEveryPathOfRandomFieldsKeepsItsClearance) {
  Zone walls = box(0, 0, 100, 100, "walls");
  walls.holes = {{{20, 20}, {80, 20}, {80, 80}, {20, 80}}};
  const ClearPaths courtyard({walls}, 5.0);
  EXPECT_TRUE(courtyard.shortest({50, 50}, {150, 50}).waypoints.empty());
  EXPECT_EQ(courtyard.shortest({40, 40}, {60, 60}).waypoints.size(), 2u);

  std::mt19937_64 rng(4802);
  std::uniform_real_distribution<double> u(0.0, 1000.0);
  int paths = 0;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<Zone> zones;
    for (int k = 0; k < 6; ++k) {
      const double x = u(rng), y = u(rng);
      zones.push_back(box(x, y, x + 30 + u(rng) / 10, y + 30 + u(rng) / 10));
    }
    const double c = 5 + u(rng) / 50;
    const ClearPaths oracle(zones, c);
    for (int leg = 0; leg < 10; ++leg) {
      const Point a{u(rng), u(rng)}, b{u(rng), u(rng)};
      if (!oracle.clear(a) || !oracle.clear(b)) continue;
      const ClearPath path = oracle.shortest(a, b);
      ASSERT_FALSE(path.waypoints.empty()) << "trial " << trial << ": open field, a path must exist";
      expectFlyable(oracle, path, a, b);
      EXPECT_GE(path.lengthM, std::hypot(b.x - a.x, b.y - a.y) - 1e-9);
      // Densely along the path: never closer to a zone than the clearance.
      for (std::size_t i = 1; i < path.waypoints.size(); ++i)
        for (int s = 0; s <= 200; ++s) {
          const Point p = path.waypoints[i - 1], q = path.waypoints[i];
          const double t = s / 200.0;
          EXPECT_GE(oracle.distanceToZones({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)}), c * (1 - 1e-9));
        }
      ++paths;
    }
  }
  EXPECT_GT(paths, 50);
}

TEST(ClearPaths, KeepingOnlyTangentLegsNeverLengthensAPath) {
  std::mt19937_64 rng(4803);
  std::uniform_real_distribution<double> u(0.0, 600.0);
  int compared = 0;
  for (int trial = 0; trial < 24; ++trial) {
    std::vector<Zone> zones;
    for (int k = 0; k < 5; ++k) {
      const double x = u(rng), y = u(rng);
      zones.push_back({"tri", {{x, y}, {x + 40 + u(rng) / 10, y + 5}, {x + 10, y + 35 + u(rng) / 10}}, {}});
    }
    zones.push_back(box(u(rng), u(rng), 650, 650));
    std::vector<Zone> valid;
    for (const Zone& z : zones)
      if (zoneDefect(z).empty()) valid.push_back(z);
    const double c = trial % 4 == 0 ? 0.0 : 3 + u(rng) / 60;  // no clearance too: the rings' own corners
    const ClearPaths pruned(valid, c, 16, true), every(valid, c, 16, false);
    for (int leg = 0; leg < 12; ++leg) {
      const Point a{u(rng), u(rng)}, b{u(rng), u(rng)};
      const ClearPath p = pruned.shortest(a, b), e = every.shortest(a, b);
      ASSERT_EQ(p.waypoints.empty(), e.waypoints.empty());
      if (p.waypoints.empty()) continue;
      EXPECT_NEAR(p.lengthM, e.lengthM, 1e-9 * (1 + e.lengthM)) << "trial " << trial << " leg " << leg;
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
}

TEST(ClearPaths, TheDistanceTableIsEveryPairsShortestPath) {
  std::mt19937_64 rng(4804);
  std::uniform_real_distribution<double> u(0.0, 800.0);
  std::vector<Zone> zones;
  for (int k = 0; k < 8; ++k) {
    const double x = u(rng), y = u(rng);
    zones.push_back(box(x, y, x + 40 + u(rng) / 10, y + 30 + u(rng) / 10));
  }
  Zone walls = box(900, 900, 1000, 1000, "walls");
  walls.holes = {{{920, 920}, {980, 920}, {980, 980}, {920, 980}}};
  zones.push_back(walls);
  for (double c : {0.0, 6.0}) {
    const ClearPaths oracle(zones, c);
    std::vector<Point> points;
    while (points.size() < 40) points.push_back({u(rng), u(rng)});
    points.push_back({950, 950});  // walled in
    const std::vector<double> table = oracle.distanceTable(points);
    const std::size_t n = points.size();
    ASSERT_EQ(table.size(), n * n);
    int finite = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        EXPECT_EQ(table[i * n + j], table[j * n + i]);
        if (i == j) {
          EXPECT_EQ(table[i * n + j], 0.0);
          continue;
        }
        const ClearPath path = oracle.shortest(points[i], points[j]);
        if (path.waypoints.empty()) {
          EXPECT_TRUE(std::isinf(table[i * n + j])) << i << " " << j;
        } else {
          EXPECT_NEAR(table[i * n + j], path.lengthM, 1e-9 * (1 + path.lengthM)) << "c " << c << ": " << i << " " << j;
          ++finite;
        }
      }
    EXPECT_GT(finite, 1000);
    EXPECT_TRUE(std::isinf(table[0 * n + (n - 1)]));  // to the walled-in point: none
  }
}

}  // namespace
}  // namespace autowpt::geometry
