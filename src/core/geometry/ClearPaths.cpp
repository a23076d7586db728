#include "geometry/ClearPaths.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>

namespace autowpt::geometry {

namespace {

double pointSegment(Point p, Point a, Point b) {
  const double dx = b.x - a.x, dy = b.y - a.y, length2 = dx * dx + dy * dy;
  const double t = length2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / length2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

/// The distance from leg a–b to `zone`: 0 when it enters it, else to its nearest edge.
double legDistance(Point a, Point b, const Zone& zone) {
  if (legEntersZone(a, b, zone)) return 0.0;
  double nearest = std::numeric_limits<double>::infinity();
  auto edges = [&](const Ring& ring) {
    for (std::size_t i = 0; i < ring.size(); ++i) nearest = std::min(nearest, segmentDistance(a, b, ring[i], ring[(i + 1) % ring.size()]));
  };
  edges(zone.outer);
  for (const Ring& hole : zone.holes) edges(hole);
  return nearest;
}

double length(Point a, Point b) { return std::hypot(b.x - a.x, b.y - a.y); }

}  // namespace

double segmentDistance(Point a, Point b, Point c, Point d) {
  if (segmentsTouch(a, b, c, d)) return 0.0;
  return std::min({pointSegment(a, c, d), pointSegment(b, c, d), pointSegment(c, a, b), pointSegment(d, a, b)});
}

ClearPaths::ClearPaths(std::vector<Zone> zones, double clearanceM, int arcPoints) : zones_(std::move(zones)), clearance_(clearanceM) {
  if (!(clearanceM >= 0.0) || !std::isfinite(clearanceM)) throw std::invalid_argument("ClearPaths: the clearance must be finite and ≥ 0");
  if (arcPoints < 4) throw std::invalid_argument("ClearPaths: at least 4 arc points");
  for (const Zone& z : zones_)
    if (!zoneDefect(z).empty()) throw std::invalid_argument("ClearPaths: zone " + z.name + ": " + zoneDefect(z));
  // Around each corner the corners of a regular polygon circumscribing the clearance's circle
  // (a hair outside it, so that rounding keeps its edges clear); the corner itself without one.
  const double radius = clearanceM / std::cos(M_PI / arcPoints) * (1.0 + 1e-9);
  auto addAround = [&](Point corner) {
    if (clearanceM == 0.0) {
      nodes_.push_back(corner);
      return;
    }
    for (int k = 0; k < arcPoints; ++k) {
      const double angle = 2.0 * M_PI * (k + 0.5) / arcPoints;
      const Point p{corner.x + radius * std::cos(angle), corner.y + radius * std::sin(angle)};
      if (clear(p)) nodes_.push_back(p);
    }
  };
  for (const Zone& z : zones_) {
    for (const Point& corner : z.outer) addAround(corner);
    for (const Ring& hole : z.holes)
      for (const Point& corner : hole) addAround(corner);
  }
  visible_.assign(nodes_.size(), {});
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    for (std::size_t j = i + 1; j < nodes_.size(); ++j)
      if (legClear(nodes_[i], nodes_[j])) {
        visible_[i].push_back(static_cast<int>(j));
        visible_[j].push_back(static_cast<int>(i));
      }
}

double ClearPaths::distanceToZones(Point p) const {
  double nearest = std::numeric_limits<double>::infinity();
  for (const Zone& z : zones_) nearest = std::min(nearest, distanceToZone(p, z));
  return nearest;
}

bool ClearPaths::clear(Point p) const {
  for (const Zone& z : zones_) {
    if (clearance_ == 0.0 ? insideZone(p, z) : distanceToZone(p, z) < clearance_) return false;
  }
  return true;
}

bool ClearPaths::legClear(Point a, Point b) const {
  for (const Zone& z : zones_) {
    if (clearance_ == 0.0 ? legEntersZone(a, b, z) : legDistance(a, b, z) < clearance_) return false;
  }
  return true;
}

ClearPath ClearPaths::shortest(Point a, Point b) const {
  if (!clear(a) || !clear(b)) return {};
  if (legClear(a, b)) return {{a, b}, length(a, b)};
  // Dijkstra over the candidates, the start (index V) and the end (index V + 1).
  const int V = static_cast<int>(nodes_.size()), start = V, end = V + 1;
  auto at = [&](int i) { return i == start ? a : i == end ? b : nodes_[static_cast<std::size_t>(i)]; };
  std::vector<char> fromStart(static_cast<std::size_t>(V)), toEnd(static_cast<std::size_t>(V));
  for (int i = 0; i < V; ++i) {
    fromStart[static_cast<std::size_t>(i)] = legClear(a, nodes_[static_cast<std::size_t>(i)]);
    toEnd[static_cast<std::size_t>(i)] = legClear(nodes_[static_cast<std::size_t>(i)], b);
  }
  std::vector<double> best(static_cast<std::size_t>(V + 2), std::numeric_limits<double>::infinity());
  std::vector<int> before(static_cast<std::size_t>(V + 2), -1);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  best[static_cast<std::size_t>(start)] = 0.0;
  queue.push({0.0, start});
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > best[static_cast<std::size_t>(u)]) continue;
    if (u == end) break;
    auto relax = [&](int v) {
      const double through = d + length(at(u), at(v));
      if (through < best[static_cast<std::size_t>(v)]) {
        best[static_cast<std::size_t>(v)] = through;
        before[static_cast<std::size_t>(v)] = u;
        queue.push({through, v});
      }
    };
    if (u == start) {
      for (int v = 0; v < V; ++v)
        if (fromStart[static_cast<std::size_t>(v)]) relax(v);
      continue;
    }
    for (int v : visible_[static_cast<std::size_t>(u)]) relax(v);
    if (toEnd[static_cast<std::size_t>(u)]) relax(end);
  }
  if (!std::isfinite(best[static_cast<std::size_t>(end)])) return {};
  ClearPath path;
  path.lengthM = best[static_cast<std::size_t>(end)];
  for (int v = end; v != -1; v = before[static_cast<std::size_t>(v)]) path.waypoints.push_back(at(v));
  std::reverse(path.waypoints.begin(), path.waypoints.end());
  return path;
}

}  // namespace autowpt::geometry
