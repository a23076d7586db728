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

double length(Point a, Point b) { return std::hypot(b.x - a.x, b.y - a.y); }

double signedArea2(const Ring& ring) {
  double area = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Point p = ring[i], q = ring[(i + 1) % ring.size()];
    area += p.x * q.y - q.x * p.y;
  }
  return area;
}

/// The angle in (−π, π] of a − b.
double angleBetween(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

}  // namespace

double segmentDistance(Point a, Point b, Point c, Point d) {
  if (segmentsTouch(a, b, c, d)) return 0.0;
  return std::min({pointSegment(a, c, d), pointSegment(b, c, d), pointSegment(c, a, b), pointSegment(d, a, b)});
}

ClearPaths::ClearPaths(std::vector<Zone> zones, double clearanceM, int arcPoints, bool prune)
    : zones_(std::move(zones)), clearance_(clearanceM) {
  if (!(clearanceM >= 0.0) || !std::isfinite(clearanceM)) throw std::invalid_argument("ClearPaths: the clearance must be finite and ≥ 0");
  if (arcPoints < 4) throw std::invalid_argument("ClearPaths: at least 4 arc points");
  for (const Zone& z : zones_)
    if (!zoneDefect(z).empty()) throw std::invalid_argument("ClearPaths: zone " + z.name + ": " + zoneDefect(z));

  // The edge grid: cells about an edge long (and no smaller than the clearance), each listing the
  // edges whose box grown by the clearance overlaps it.
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY, total = 0.0;
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    auto add = [&](const Ring& ring) {
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Point a = ring[i], b = ring[(i + 1) % ring.size()];
        edges_.push_back({a, b, static_cast<int>(z)});
        total += length(a, b);
        x0 = std::min({x0, a.x, b.x}), y0 = std::min({y0, a.y, b.y}), x1 = std::max({x1, a.x, b.x}), y1 = std::max({y1, a.y, b.y});
      }
    };
    add(zones_[z].outer);
    for (const Ring& hole : zones_[z].holes) add(hole);
  }
  if (!edges_.empty()) {
    const double extent = std::max(x1 - x0, y1 - y0) + 2 * clearanceM;
    cell_ = std::max({total / static_cast<double>(edges_.size()), clearanceM, extent / 1024.0, 1e-6});
    origin_ = {x0 - clearanceM, y0 - clearanceM};
    columns_ = static_cast<int>((x1 - x0 + 2 * clearanceM) / cell_) + 1;
    rows_ = static_cast<int>((y1 - y0 + 2 * clearanceM) / cell_) + 1;
    cells_.assign(static_cast<std::size_t>(columns_) * static_cast<std::size_t>(rows_), {});
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      const Edge& edge = edges_[e];
      const int c0 = static_cast<int>((std::min(edge.a.x, edge.b.x) - clearanceM - origin_.x) / cell_);
      const int c1 = static_cast<int>((std::max(edge.a.x, edge.b.x) + clearanceM - origin_.x) / cell_);
      const int r0 = static_cast<int>((std::min(edge.a.y, edge.b.y) - clearanceM - origin_.y) / cell_);
      const int r1 = static_cast<int>((std::max(edge.a.y, edge.b.y) + clearanceM - origin_.y) / cell_);
      for (int r = std::max(0, r0); r <= std::min(rows_ - 1, r1); ++r)
        for (int c = std::max(0, c0); c <= std::min(columns_ - 1, c1); ++c)
          cells_[static_cast<std::size_t>(r) * static_cast<std::size_t>(columns_) + static_cast<std::size_t>(c)].push_back(static_cast<int>(e));
    }
    seen_.assign(edges_.size(), 0);
    cellSeen_.assign(cells_.size(), 0);
  }

  // Candidates: the corners the obstacle turns convex towards free space (an outer ring's convex
  // corners, a hole's reflex ones), and around each with a clearance the corners of the
  // circumscribing polygon between its two edges' normals away from the zone (one step of the
  // polygon more on either side).
  const double radius = clearanceM / std::cos(M_PI / arcPoints) * (1.0 + 1e-9), step = 2.0 * M_PI / arcPoints;
  auto addRing = [&](const Ring& ring, bool outer) {
    const double orientation = signedArea2(ring) > 0 ? 1.0 : -1.0;
    // The normal of a → b pointing away from the zone: to the right of a CCW outer ring.
    const bool rightNormal = outer == (orientation > 0);
    auto normal = [&](Point a, Point b) {
      const double dx = b.x - a.x, dy = b.y - a.y;
      return rightNormal ? std::atan2(-dx, dy) : std::atan2(dx, -dy);
    };
    const std::size_t m = ring.size();
    for (std::size_t i = 0; i < m; ++i) {
      const Point prev = ring[(i + m - 1) % m], corner = ring[i], next = ring[(i + 1) % m];
      const double turn = cross(prev, corner, next) * orientation;
      if (outer ? turn <= 0.0 : turn >= 0.0) continue;  // reflex, or straight: no path bends here
      if (clearanceM == 0.0) {
        if (clear(corner)) {
          nodes_.push_back(corner);
          beside_.push_back({prev, next});
        }
        continue;
      }
      const double from = normal(prev, corner), span = angleBetween(normal(corner, next), from);
      for (int k = 0; k < arcPoints; ++k) {
        const double angle = (k + 0.5) * step;
        // Where the grid angle lies along the wedge from `from` over `span`, in the wedge's turn.
        const double along = angleBetween(angle, from) * (span < 0 ? -1.0 : 1.0);
        if (along < -step || along > std::abs(span) + step) continue;
        const Point p{corner.x + radius * std::cos(angle), corner.y + radius * std::sin(angle)};
        if (clear(p)) {
          nodes_.push_back(p);
          const Point before{corner.x + radius * std::cos(angle - step), corner.y + radius * std::sin(angle - step)};
          const Point after{corner.x + radius * std::cos(angle + step), corner.y + radius * std::sin(angle + step)};
          beside_.push_back({before, after});
        }
      }
    }
  };
  for (const Zone& z : zones_) {
    addRing(z.outer, true);
    for (const Ring& hole : z.holes) addRing(hole, false);
  }
  prune_ = prune;
  visible_.assign(nodes_.size(), {});
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    for (std::size_t j = i + 1; j < nodes_.size(); ++j)
      if (towards(i, nodes_[j]) && towards(j, nodes_[i]) && endpointsFreeLegClear(nodes_[i], nodes_[j])) {
        visible_[i].push_back(static_cast<int>(j));
        visible_[j].push_back(static_cast<int>(i));
      }
}

void ClearPaths::edgesNear(Point a, Point b, std::vector<int>& out) const {
  out.clear();
  if (edges_.empty()) return;
  if (++stamp_ == 0) {  // the stamps wrapped: start again
    std::fill(seen_.begin(), seen_.end(), 0u);
    std::fill(cellSeen_.begin(), cellSeen_.end(), 0u);
    stamp_ = 1;
  }
  // The cells along the leg at half-cell steps and their neighbours: a cell is no smaller than
  // the clearance, so every cell within the clearance of the leg is among them.
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int steps = static_cast<int>(std::ceil(2.0 * len / cell_)) + 1;
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    const int cx = static_cast<int>(std::floor((a.x + t * (b.x - a.x) - origin_.x) / cell_));
    const int cy = static_cast<int>(std::floor((a.y + t * (b.y - a.y) - origin_.y) / cell_));
    for (int r = std::max(0, cy - 1); r <= std::min(rows_ - 1, cy + 1); ++r)
      for (int c = std::max(0, cx - 1); c <= std::min(columns_ - 1, cx + 1); ++c) {
        const std::size_t cell = static_cast<std::size_t>(r) * static_cast<std::size_t>(columns_) + static_cast<std::size_t>(c);
        if (cellSeen_[cell] == stamp_) continue;
        cellSeen_[cell] = stamp_;
        for (int e : cells_[cell])
          if (seen_[static_cast<std::size_t>(e)] != stamp_) {
            seen_[static_cast<std::size_t>(e)] = stamp_;
            out.push_back(e);
          }
      }
  }
}

bool ClearPaths::towards(std::size_t i, Point q) const {
  if (!prune_) return true;
  // Tangent at p: the polygon p goes round lies on one side of the line p–q (its two neighbours
  // around p on the same side, or on the line), so that a path through p turns round it.
  const Point p = nodes_[i];
  const auto& [before, after] = beside_[i];
  const double scale = length(p, q) * std::max(length(p, before), length(p, after));
  const double s1 = cross(p, q, before), s2 = cross(p, q, after);
  return s1 * s2 >= -1e-12 * scale * scale;
}

double ClearPaths::distanceToZones(Point p) const {
  double nearest = std::numeric_limits<double>::infinity();
  for (const Zone& z : zones_) nearest = std::min(nearest, distanceToZone(p, z));
  return nearest;
}

bool ClearPaths::clear(Point p) const {
  // Near an edge: its distance decides; away from every edge: whether it is inside a zone.
  std::vector<int> near;
  edgesNear(p, p, near);
  for (int e : near) {
    const Edge& edge = edges_[static_cast<std::size_t>(e)];
    if (clearance_ > 0.0 && pointSegment(p, edge.a, edge.b) < clearance_) return false;
  }
  for (const Zone& z : zones_)
    if (insideZone(p, z)) return false;
  return true;
}

bool ClearPaths::endpointsFreeLegClear(Point a, Point b) const {
  // Both ends clear: the leg leaves the clearance only by coming within it of an edge (to enter
  // a zone it must meet its boundary), which the grid lists.
  std::vector<int> near;
  edgesNear(a, b, near);
  if (clearance_ > 0.0) {
    for (int e : near) {
      const Edge& edge = edges_[static_cast<std::size_t>(e)];
      if (segmentDistance(a, b, edge.a, edge.b) < clearance_) return false;
    }
    return true;
  }
  // No clearance: a leg that meets a zone's boundary may still stay outside (along an edge,
  // through a corner): the exact test for those zones.
  std::vector<char> tested(zones_.size(), 0);
  for (int e : near) {
    const Edge& edge = edges_[static_cast<std::size_t>(e)];
    if (tested[static_cast<std::size_t>(edge.zone)] || !segmentsTouch(a, b, edge.a, edge.b)) continue;
    tested[static_cast<std::size_t>(edge.zone)] = 1;
    if (legEntersZone(a, b, zones_[static_cast<std::size_t>(edge.zone)])) return false;
  }
  return true;
}

bool ClearPaths::legClear(Point a, Point b) const { return clear(a) && clear(b) && endpointsFreeLegClear(a, b); }

ClearPath ClearPaths::shortest(Point a, Point b) const {
  if (!clear(a) || !clear(b)) return {};
  if (endpointsFreeLegClear(a, b)) return {{a, b}, length(a, b)};
  // Dijkstra over the candidates, the start (index V) and the end (index V + 1).
  const int V = static_cast<int>(nodes_.size()), start = V, end = V + 1;
  auto at = [&](int i) { return i == start ? a : i == end ? b : nodes_[static_cast<std::size_t>(i)]; };
  std::vector<char> fromStart(static_cast<std::size_t>(V)), toEnd(static_cast<std::size_t>(V));
  for (int i = 0; i < V; ++i) {
    const auto node = static_cast<std::size_t>(i);
    fromStart[node] = towards(node, a) && endpointsFreeLegClear(a, nodes_[node]);
    toEnd[node] = towards(node, b) && endpointsFreeLegClear(nodes_[node], b);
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
