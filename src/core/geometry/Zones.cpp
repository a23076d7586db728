#include "geometry/Zones.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace autowpt::geometry {

namespace {

/// The tolerance of a length among points of magnitude up to `scale` (double rounding of field
/// coordinates of up to thousands of kilometres stays far below it).
double lengthTolerance(double scale) { return 1e-9 * (1.0 + scale); }

double magnitude(Point p) { return std::max(std::abs(p.x), std::abs(p.y)); }

bool onSegment(Point p, Point a, Point b) {
  return distanceToSegment(p, a, b) <= lengthTolerance(std::max({magnitude(p), magnitude(a), magnitude(b)}));
}

/// −1, 0 or 1: the side of a–b that c lies on, 0 within the tolerance (c's distance to the line).
int side(Point a, Point b, Point c) {
  const double length = std::sqrt((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y));
  const double tolerance = lengthTolerance(std::max({magnitude(a), magnitude(b), magnitude(c)})) * std::max(length, 1e-300);
  const double z = cross(a, b, c);
  return z > tolerance ? 1 : z < -tolerance ? -1 : 0;
}

/// Whether the interiors of a–b and c–d cross at one point (each segment's ends strictly on
/// either side of the other's line).
bool properlyCross(Point a, Point b, Point c, Point d) {
  return side(a, b, c) * side(a, b, d) < 0 && side(c, d, a) * side(c, d, b) < 0;
}

/// Why a ring is not a simple polygon: "" when it is one.
std::string ringDefect(const Ring& ring) {
  const std::size_t m = ring.size();
  if (m < 3) return "has fewer than 3 corners";
  for (const Point& p : ring)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return "has a corner that is not a finite number";
  double scale = 0.0;
  for (const Point& p : ring) scale = std::max(scale, magnitude(p));
  for (std::size_t i = 0; i < m; ++i)
    if (std::sqrt(squaredDistance(ring[i], ring[(i + 1) % m])) <= lengthTolerance(scale))
      return "has two equal consecutive corners (" + std::to_string(i + 1) + " and " + std::to_string((i + 1) % m + 1) + ")";
  for (std::size_t i = 0; i < m; ++i) {
    const Point a = ring[i], b = ring[(i + 1) % m];
    // The next edge may only share its first corner: turning straight back is a spike.
    const Point c = ring[(i + 2) % m];
    if (side(a, b, c) == 0 && (c.x - b.x) * (b.x - a.x) + (c.y - b.y) * (b.y - a.y) < 0.0)
      return "folds back on itself at corner " + std::to_string((i + 1) % m + 1);
    for (std::size_t j = i + 2; j < m; ++j) {
      if (i == 0 && j == m - 1) continue;  // the closing edge is adjacent to the first
      if (segmentsTouch(a, b, ring[j], ring[(j + 1) % m]))
        return "crosses or touches itself (edges " + std::to_string(i + 1) + " and " + std::to_string(j + 1) + ")";
    }
  }
  // A simple ring's signed area is its area (a bowtie's halves would cancel: refused above).
  if (std::abs(signedArea2(ring)) <= lengthTolerance(scale) * lengthTolerance(scale)) return "encloses no area";
  return "";
}

bool ringsTouch(const Ring& r, const Ring& s) {
  for (std::size_t i = 0; i < r.size(); ++i)
    for (std::size_t j = 0; j < s.size(); ++j)
      if (segmentsTouch(r[i], r[(i + 1) % r.size()], s[j], s[(j + 1) % s.size()])) return true;
  return false;
}

}  // namespace

double cross(Point o, Point a, Point b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

double squaredDistanceToSegment(Point p, Point a, Point b) {
  const double dx = b.x - a.x, dy = b.y - a.y, length2 = dx * dx + dy * dy;
  double t = length2 > 0.0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return squaredDistance(p, {a.x + t * dx, a.y + t * dy});
}

// sqrt of squares, not hypot: coordinates are bounded (±1e7 m), and hypot is several times slower
// in the oracle's inner loops.
double distanceToSegment(Point p, Point a, Point b) { return std::sqrt(squaredDistanceToSegment(p, a, b)); }

double signedArea2(const Ring& ring) {
  double area = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Point p = ring[i], q = ring[(i + 1) % ring.size()];
    area += p.x * q.y - q.x * p.y;
  }
  return area;
}

bool segmentsTouch(Point a, Point b, Point c, Point d) {
  if (properlyCross(a, b, c, d)) return true;
  return onSegment(c, a, b) || onSegment(d, a, b) || onSegment(a, c, d) || onSegment(b, c, d);
}

bool onRing(Point p, const Ring& ring) {
  for (std::size_t i = 0; i < ring.size(); ++i)
    if (onSegment(p, ring[i], ring[(i + 1) % ring.size()])) return true;
  return false;
}

bool insideRing(Point p, const Ring& ring) {
  if (ring.size() < 3 || onRing(p, ring)) return false;
  bool inside = false;  // crossings of the ray to +x, each edge half-open in y
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Point a = ring[i], b = ring[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y)) inside = !inside;
  }
  return inside;
}

std::string zoneDefect(const Zone& zone) {
  if (std::string why = ringDefect(zone.outer); !why.empty()) return "its polygon " + why;
  for (std::size_t h = 0; h < zone.holes.size(); ++h) {
    const Ring& hole = zone.holes[h];
    const std::string which = "its hole " + std::to_string(h + 1);
    if (std::string why = ringDefect(hole); !why.empty()) return which + " " + why;
    if (ringsTouch(hole, zone.outer) || !insideRing(hole.front(), zone.outer)) return which + " is not strictly inside its polygon";
    for (std::size_t k = 0; k < h; ++k)
      if (ringsTouch(hole, zone.holes[k]) || insideRing(hole.front(), zone.holes[k]) || insideRing(zone.holes[k].front(), hole))
        return which + " overlaps or touches hole " + std::to_string(k + 1);
  }
  return "";
}

bool insideZone(Point p, const Zone& zone) {
  if (!insideRing(p, zone.outer)) return false;
  for (const Ring& hole : zone.holes)
    if (insideRing(p, hole) || onRing(p, hole)) return false;
  return true;
}

std::pair<Point, Point> grownBox(const Zone& zone, double margin) {
  Point lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
  for (const Point& p : zone.outer) lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)}, hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  return {{lo.x - margin, lo.y - margin}, {hi.x + margin, hi.y + margin}};
}

double distanceToZone(Point p, const Zone& zone) {
  if (insideZone(p, zone) || onRing(p, zone.outer)) return 0.0;
  double nearest = INFINITY;
  auto edges = [&](const Ring& ring) {
    for (std::size_t i = 0; i < ring.size(); ++i) nearest = std::min(nearest, distanceToSegment(p, ring[i], ring[(i + 1) % ring.size()]));
  };
  edges(zone.outer);
  for (const Ring& hole : zone.holes) edges(hole);
  return nearest <= lengthTolerance(magnitude(p)) ? 0.0 : nearest;
}

bool legEntersZone(Point a, Point b, const Zone& zone) {
  // Crossing an edge's interior passes from one side of the boundary to the other: one of them
  // is the zone's. Otherwise the leg meets the boundary only at points (corners, touches) or
  // along edges; between two such points it is wholly inside or wholly outside, which one point
  // of each piece tells.
  std::vector<double> at = {0.0, 1.0};
  const double dx = b.x - a.x, dy = b.y - a.y, length2 = dx * dx + dy * dy;
  if (length2 == 0.0) return insideZone(a, zone);
  auto boundary = [&](const Ring& ring) {
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const Point c = ring[i], d = ring[(i + 1) % ring.size()];
      if (properlyCross(a, b, c, d)) return true;
      for (Point q : {c, d})
        if (onSegment(q, a, b)) at.push_back(std::clamp(((q.x - a.x) * dx + (q.y - a.y) * dy) / length2, 0.0, 1.0));
    }
    return false;
  };
  if (boundary(zone.outer)) return true;
  for (const Ring& hole : zone.holes)
    if (boundary(hole)) return true;
  std::sort(at.begin(), at.end());
  const double minimum = lengthTolerance(std::max(magnitude(a), magnitude(b))) / std::sqrt(length2);
  for (std::size_t k = 0; k + 1 < at.size(); ++k) {
    if (at[k + 1] - at[k] <= minimum) continue;
    const double t = 0.5 * (at[k] + at[k + 1]);
    if (insideZone({a.x + t * dx, a.y + t * dy}, zone)) return true;
  }
  return false;
}

}  // namespace autowpt::geometry
