#include "geometry/ClearPaths.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <queue>
#include <stdexcept>

namespace autowpt::geometry {

namespace {

double length(Point a, Point b) { return std::sqrt(squaredDistance(a, b)); }

/// Whether segments a–b and c–d come closer than r > 0: boxes farther apart than r never do.
bool segmentsWithin(Point a, Point b, Point c, Point d, double r) {
  if (std::max(a.x, b.x) + r < std::min(c.x, d.x) || std::max(c.x, d.x) + r < std::min(a.x, b.x) ||
      std::max(a.y, b.y) + r < std::min(c.y, d.y) || std::max(c.y, d.y) + r < std::min(a.y, b.y))
    return false;
  const double r2 = r * r;
  if (squaredDistanceToSegment(a, c, d) < r2 || squaredDistanceToSegment(b, c, d) < r2 || squaredDistanceToSegment(c, a, b) < r2 ||
      squaredDistanceToSegment(d, a, b) < r2)
    return true;
  // Every end at least r from the other segment: closer only where they cross, which needs
  // c and d on opposite sides of a–b (or on it) and a and b on opposite sides of c–d.
  const double c1 = cross(a, b, c), c2 = cross(a, b, d), c3 = cross(c, d, a), c4 = cross(c, d, b);
  if ((c1 > 0 && c2 > 0) || (c1 < 0 && c2 < 0) || (c3 > 0 && c4 > 0) || (c3 < 0 && c4 < 0)) return false;
  return segmentsTouch(a, b, c, d);
}

}  // namespace

/// key[v] = best[v] + |vb| where a leg v → b is tangent at v (ClearPaths::towards), else +inf:
/// the same operations as length() and towards(), several candidates at a time where the CPU
/// has AVX2 (the file is built without errno for sqrt, so the loop vectorises).
__attribute__((target_clones("avx2", "default"))) void ClearPaths::throughKeys(const Tangent* tangents, const double* best, std::size_t count,
                                                                                double bx, double by, bool prune, double* key) {
  for (std::size_t v = 0; v < count; ++v) {
    const Tangent& t = tangents[v];
    const double dx = t.x - bx, dy = t.y - by;
    const double metres = std::sqrt(dx * dx + dy * dy);
    const double qx = bx - t.x, qy = by - t.y;
    const double s1 = qx * t.beforeY - qy * t.beforeX, s2 = qx * t.afterY - qy * t.afterX;
    const bool tangent = !prune || s1 * s2 >= -1e-12 * (qx * qx + qy * qy) * t.reachSquared;
    key[v] = tangent ? best[v] + metres : std::numeric_limits<double>::infinity();
  }
}

namespace {

/// The angle in (−π, π] of a − b.
double angleBetween(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

}  // namespace

ClearPaths::ClearPaths(std::vector<Zone> zones, double clearanceM, int arcPoints, bool prune)
    : zones_(std::move(zones)), clearance_(clearanceM) {
  if (!(clearanceM >= 0.0) || !std::isfinite(clearanceM)) throw std::invalid_argument("ClearPaths: the clearance must be finite and ≥ 0");
  if (arcPoints < 4) throw std::invalid_argument("ClearPaths: at least 4 arc points");
  for (const Zone& z : zones_)
    if (!zoneDefect(z).empty()) throw std::invalid_argument("ClearPaths: zone " + z.name + ": " + zoneDefect(z));

  // Each zone's edges, together, and its box grown by the clearance: a leg reads the edges of the
  // zones whose box it crosses.
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    Box box{{INFINITY, INFINITY}, {-INFINITY, -INFINITY}, static_cast<int>(edges_.size()), 0};
    auto add = [&](const Ring& ring) {
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Point a = ring[i], b = ring[(i + 1) % ring.size()];
        edges_.push_back({a, b, static_cast<int>(z)});
        box.lo = {std::min(box.lo.x, a.x), std::min(box.lo.y, a.y)};
        box.hi = {std::max(box.hi.x, a.x), std::max(box.hi.y, a.y)};
      }
    };
    add(zones_[z].outer);
    for (const Ring& hole : zones_[z].holes) add(hole);
    box.lo = {box.lo.x - clearanceM, box.lo.y - clearanceM};
    box.hi = {box.hi.x + clearanceM, box.hi.y + clearanceM};
    box.end = static_cast<int>(edges_.size());
    // Runs of kBlock consecutive edges, each with its own grown box: a leg that passes a zone's
    // box tests only the runs it comes near.
    box.firstBlock = static_cast<int>(blocks_.size());
    for (int e = box.first; e < box.end; e += kBlock) {
      Box block{{INFINITY, INFINITY}, {-INFINITY, -INFINITY}, e, std::min(e + kBlock, box.end)};
      for (int k = block.first; k < block.end; ++k)
        for (const Point& p : {edges_[static_cast<std::size_t>(k)].a, edges_[static_cast<std::size_t>(k)].b})
          block.lo = {std::min(block.lo.x, p.x), std::min(block.lo.y, p.y)}, block.hi = {std::max(block.hi.x, p.x), std::max(block.hi.y, p.y)};
      block.lo = {block.lo.x - clearanceM, block.lo.y - clearanceM};
      block.hi = {block.hi.x + clearanceM, block.hi.y + clearanceM};
      blocks_.push_back(block);
    }
    box.endBlock = static_cast<int>(blocks_.size());
    boxes_.push_back(box);
  }
  buildBoxGrid();

  // Candidates: the corners the obstacle turns convex towards free space (an outer ring's convex
  // corners, a hole's reflex ones), and around each with a clearance the corners of the
  // circumscribing polygon between its two edges' normals away from the zone (one step of the
  // polygon more on either side).
  const double radius = clearanceM / std::cos(M_PI / arcPoints) * (1.0 + 1e-9), step = 2.0 * M_PI / arcPoints;
  auto addNode = [&](Point p, Point before, Point after) {
    nodes_.push_back(p);
    tangents_.push_back({p.x, p.y, before.x - p.x, before.y - p.y, after.x - p.x, after.y - p.y,
                         std::max(squaredDistance(p, before), squaredDistance(p, after))});
  };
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
        if (clear(corner)) addNode(corner, prev, next);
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
          const Point before{corner.x + radius * std::cos(angle - step), corner.y + radius * std::sin(angle - step)};
          const Point after{corner.x + radius * std::cos(angle + step), corner.y + radius * std::sin(angle + step)};
          addNode(p, before, after);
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
        const double d = length(nodes_[i], nodes_[j]);
        visible_[i].push_back({static_cast<int>(j), d});
        visible_[j].push_back({static_cast<int>(i), d});
      }
  buildCandidateGrid();
}

void ClearPaths::buildCandidateGrid() {
  // About four candidates a cell; a search from a to b reads the cells near the leg.
  CandidateGrid& g = candidateGrid_;
  if (nodes_.empty()) return;
  g.lo = {INFINITY, INFINITY}, g.hi = {-INFINITY, -INFINITY};
  for (const Point& p : nodes_) g.lo = {std::min(g.lo.x, p.x), std::min(g.lo.y, p.y)}, g.hi = {std::max(g.hi.x, p.x), std::max(g.hi.y, p.y)};
  g.side = std::clamp(static_cast<int>(std::ceil(std::sqrt(static_cast<double>(nodes_.size()) / 4.0))), 1, 256);
  g.cellW = std::max((g.hi.x - g.lo.x) / g.side, 1e-9);
  g.cellH = std::max((g.hi.y - g.lo.y) / g.side, 1e-9);
  const auto cells = static_cast<std::size_t>(g.side) * static_cast<std::size_t>(g.side);
  g.start.assign(cells + 1, 0);
  auto cellOf = [&](const Point& p) { return static_cast<std::size_t>(g.row(p.y)) * static_cast<std::size_t>(g.side) + static_cast<std::size_t>(g.column(p.x)); };
  for (const Point& p : nodes_) ++g.start[cellOf(p) + 1];
  for (std::size_t c = 0; c < cells; ++c) g.start[c + 1] += g.start[c];
  g.members.assign(nodes_.size(), 0);
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t v = 0; v < nodes_.size(); ++v) g.members[static_cast<std::size_t>(fill[cellOf(nodes_[v])]++)] = static_cast<int>(v);
}

template <typename Visit>
void ClearPaths::forCandidatesWithin(Point a, Point b, double bound, Visit&& visit) const {
  // The cells of the ellipse's bounding box that the ellipse may meet (a point of the cell
  // could be that close to both ends), then their candidates inside it; all without a bound.
  const CandidateGrid& g = candidateGrid_;
  if (nodes_.empty()) return;
  const bool all = !std::isfinite(bound);
  // The ellipse's own box: half-widths √(s² − (Δy/2)²) and √(s² − (Δx/2)²), s half the bound
  // (a long leg's ellipse is narrow: a square of side `bound` held several times its cells).
  const double half = all ? 0.0 : bound / 2.0, dx = (b.x - a.x) / 2.0, dy = (b.y - a.y) / 2.0;
  const double halfX = all ? 0.0 : std::sqrt(std::max(0.0, half * half - dy * dy)) * (1 + 1e-12);
  const double halfY = all ? 0.0 : std::sqrt(std::max(0.0, half * half - dx * dx)) * (1 + 1e-12);
  const Point centre{(a.x + b.x) / 2.0, (a.y + b.y) / 2.0};
  if (!all && (centre.x + halfX < g.lo.x || centre.x - halfX > g.hi.x || centre.y + halfY < g.lo.y || centre.y - halfY > g.hi.y)) return;
  const int c0 = all ? 0 : g.column(centre.x - halfX), c1 = all ? g.side - 1 : g.column(centre.x + halfX);
  const int r0 = all ? 0 : g.row(centre.y - halfY), r1 = all ? g.side - 1 : g.row(centre.y + halfY);
  auto toCell = [](Point p, double x0, double y0, double x1, double y1) {
    const double dx = std::max({x0 - p.x, 0.0, p.x - x1}), dy = std::max({y0 - p.y, 0.0, p.y - y1});
    return std::sqrt(dx * dx + dy * dy);
  };
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) {
      const double x0 = g.lo.x + c * g.cellW, y0 = g.lo.y + r * g.cellH;
      if (!all && toCell(a, x0, y0, x0 + g.cellW, y0 + g.cellH) + toCell(b, x0, y0, x0 + g.cellW, y0 + g.cellH) > bound * (1 + 1e-12)) continue;
      const auto cell = static_cast<std::size_t>(r) * static_cast<std::size_t>(g.side) + static_cast<std::size_t>(c);
      for (int k = g.start[cell]; k < g.start[cell + 1]; ++k) {
        const int v = g.members[static_cast<std::size_t>(k)];
        const Point p = nodes_[static_cast<std::size_t>(v)];
        if (all || length(a, p) + length(p, b) <= bound) visit(v);
      }
    }
}

void ClearPaths::buildBoxGrid() {
  // About four zones a cell: a leg then reads the zones of the cells it passes, not all of them.
  if (boxes_.empty()) return;
  Point lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
  for (const Box& box : boxes_) lo = {std::min(lo.x, box.lo.x), std::min(lo.y, box.lo.y)}, hi = {std::max(hi.x, box.hi.x), std::max(hi.y, box.hi.y)};
  grid_.lo = lo;
  grid_.side = std::clamp(static_cast<int>(std::ceil(std::sqrt(static_cast<double>(boxes_.size()) / 4.0))), 1, 64);
  grid_.cellW = std::max((hi.x - lo.x) / grid_.side, 1e-9);
  grid_.cellH = std::max((hi.y - lo.y) / grid_.side, 1e-9);
  grid_.cells.assign(static_cast<std::size_t>(grid_.side * grid_.side), {});
  for (std::size_t z = 0; z < boxes_.size(); ++z) {
    const int x0 = grid_.column(boxes_[z].lo.x), x1 = grid_.column(boxes_[z].hi.x);
    const int y0 = grid_.row(boxes_[z].lo.y), y1 = grid_.row(boxes_[z].hi.y);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) grid_.cells[static_cast<std::size_t>(y * grid_.side + x)].push_back(static_cast<int>(z));
  }
}

template <typename Visit>
bool ClearPaths::forZonesAlong(Point a, Point b, Visit&& visit) const {
  // Row by row of the grid, the cells the segment's stretch in that row spans (clamped to the
  // grid: zones lie inside it); each zone once (a stamp per call).
  if (boxes_.empty()) return true;
  thread_local std::vector<unsigned> seen;
  thread_local unsigned stamp = 0;
  if (seen.size() < boxes_.size()) seen.assign(boxes_.size(), 0);
  if (++stamp == 0) std::fill(seen.begin(), seen.end(), 0), stamp = 1;
  const int r0 = grid_.row(std::min(a.y, b.y)), r1 = grid_.row(std::max(a.y, b.y));
  const double dy = b.y - a.y;
  for (int r = r0; r <= r1; ++r) {
    double xLo = std::min(a.x, b.x), xHi = std::max(a.x, b.x);
    if (dy != 0.0 && r0 != r1) {
      // The segment's x where it enters and leaves this row's band.
      const double yBottom = grid_.lo.y + r * grid_.cellH, yTop = yBottom + grid_.cellH;
      const double t0 = std::clamp((yBottom - a.y) / dy, 0.0, 1.0), t1 = std::clamp((yTop - a.y) / dy, 0.0, 1.0);
      const double xa = a.x + t0 * (b.x - a.x), xb = a.x + t1 * (b.x - a.x);
      xLo = std::min(xa, xb), xHi = std::max(xa, xb);
    }
    for (int c = grid_.column(xLo), end = grid_.column(xHi); c <= end; ++c)
      for (int z : grid_.cells[static_cast<std::size_t>(r * grid_.side + c)]) {
        if (seen[static_cast<std::size_t>(z)] == stamp) continue;
        seen[static_cast<std::size_t>(z)] = stamp;
        if (!visit(static_cast<std::size_t>(z))) return false;
      }
  }
  return true;
}

bool ClearPaths::crossesBox(Point a, Point b, const Box& box) const {
  // Liang–Barsky: whether a–b meets the box (a tiny margin for rounding).
  double t0 = 0.0, t1 = 1.0;
  const double dx = b.x - a.x, dy = b.y - a.y, margin = 1e-9 * (1.0 + std::abs(box.hi.x) + std::abs(box.hi.y));
  auto clip = [&](double p, double q) {
    if (p == 0.0) return q >= -margin;
    const double r = q / p;
    if (p < 0.0) t0 = std::max(t0, r);
    else t1 = std::min(t1, r);
    return t0 <= t1;
  };
  return clip(-dx, a.x - box.lo.x + margin) && clip(dx, box.hi.x - a.x + margin) && clip(-dy, a.y - box.lo.y + margin) &&
         clip(dy, box.hi.y - a.y + margin);
}

bool ClearPaths::towards(std::size_t i, Point q) const {
  if (!prune_) return true;
  // Tangent at p: the polygon p goes round lies on one side of the line p–q (its two neighbours
  // around p on the same side, or on the line), so that a path through p turns round it. The
  // tolerance is relative: |pq|² times the farther neighbour's squared distance.
  const Tangent& t = tangents_[i];
  const double qx = q.x - t.x, qy = q.y - t.y;
  const double s1 = qx * t.beforeY - qy * t.beforeX, s2 = qx * t.afterY - qy * t.afterX;
  return s1 * s2 >= -1e-12 * (qx * qx + qy * qy) * t.reachSquared;
}

double ClearPaths::distanceToZones(Point p) const {
  double nearest = std::numeric_limits<double>::infinity();
  for (const Zone& z : zones_) nearest = std::min(nearest, distanceToZone(p, z));
  return nearest;
}

bool ClearPaths::clear(Point p) const {
  // Only a zone whose box, grown by the clearance, holds p can be within the clearance of it.
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    const Box& box = boxes_[z];
    if (p.x < box.lo.x || p.x > box.hi.x || p.y < box.lo.y || p.y > box.hi.y) continue;
    if (clearance_ == 0.0 ? insideZone(p, zones_[z]) : distanceToZone(p, zones_[z]) < clearance_) return false;
  }
  return true;
}

bool ClearPaths::endpointsFreeLegClear(Point a, Point b) const {
  // Both ends clear: the leg leaves the clearance only by coming within it of an edge (to enter
  // a zone it must meet its boundary), of a zone whose grown box the leg crosses.
  return forZonesAlong(a, b, [&](std::size_t z) {
    const Box& box = boxes_[z];
    if (!crossesBox(a, b, box)) return true;
    for (int k = box.firstBlock; k < box.endBlock; ++k) {
      const Box& block = blocks_[static_cast<std::size_t>(k)];
      if (!crossesBox(a, b, block)) continue;
      for (int e = block.first; e < block.end; ++e) {
        const Edge& edge = edges_[static_cast<std::size_t>(e)];
        if (clearance_ > 0.0) {
          if (segmentsWithin(a, b, edge.a, edge.b, clearance_)) return false;
        } else if (segmentsTouch(a, b, edge.a, edge.b)) {
          // No clearance: a leg that meets a zone's boundary may still stay outside (along an
          // edge, through a corner): the exact test for that zone.
          return !legEntersZone(a, b, zones_[z]);
        }
      }
    }
    return true;
  });
}

bool ClearPaths::legClear(Point a, Point b) const { return clear(a) && clear(b) && endpointsFreeLegClear(a, b); }

ClearPath ClearPaths::shortest(Point a, Point b) const {
  if (!clear(a) || !clear(b)) return {};
  return between(a, b);
}

double ClearPaths::detourLength(Point a, Point b, LegMemo* fromA, LegMemo* toB) const {
  const ClearPath path = pathAround(a, b, fromA, toB);
  return path.waypoints.empty() ? std::numeric_limits<double>::infinity() : path.lengthM;
}

ClearPath ClearPaths::between(Point a, Point b) const {
  if (endpointsFreeLegClear(a, b)) return {{a, b}, length(a, b)};
  return pathAround(a, b, nullptr, nullptr);
}

ClearPath ClearPaths::pathAround(Point a, Point b, LegMemo* fromA, LegMemo* toB) const {
  // A path of length ≤ bound leaves a only for a candidate v with |av| + |vb| ≤ bound: the
  // search starts from those, and from all once the bound holds every candidate (then it is
  // exhaustive: no path means an end walled in). Most detours are a few % over the straight leg.
  const double straight = length(a, b);
  const Point middle{(a.x + b.x) / 2.0, (a.y + b.y) / 2.0};
  double farthest = 0.0;  // |middle v| ≤ this for every candidate
  for (const Point& corner : {candidateGrid_.lo, candidateGrid_.hi, Point{candidateGrid_.lo.x, candidateGrid_.hi.y}, Point{candidateGrid_.hi.x, candidateGrid_.lo.y}})
    farthest = std::max(farthest, length(middle, corner));
  const double everything = straight + 2.0 * farthest;  // |av| + |vb| ≤ |ab| + 2 |middle v|
  double excess = std::max(0.05 * straight + 4.0 * clearance_, 1e-3 * everything);
  for (;; excess *= 4.0) {
    const bool last = straight + excess >= everything;
    ClearPath path = searchWithin(a, b, last ? std::numeric_limits<double>::infinity() : straight + excess, fromA, toB);
    if (!path.waypoints.empty() || last) return path;
  }
}

bool ClearPaths::joins(LegMemo* memo, std::size_t v, Point p) const {
  const std::uint8_t known = memo ? memo[v].load(std::memory_order_relaxed) : kUnknown;
  if (known != kUnknown) return known == kJoined;
  const bool joined = towards(v, p) && endpointsFreeLegClear(p, nodes_[v]);
  if (memo) memo[v].store(joined ? kJoined : kApart, std::memory_order_relaxed);
  return joined;
}

ClearPath ClearPaths::searchWithin(Point a, Point b, double bound, LegMemo* fromA, LegMemo* toB) const {
  // A* from a to b over the candidates, the heuristic the straight distance to b (consistent:
  // the found path is a shortest). The legs a → v and v → b cost a leg test each, so they are
  // tested when their entry is taken from the queue, not when it is put in: most never are.
  // The memos keep what the tests found, for the next search from the same stop.
  const std::size_t V = nodes_.size();
  thread_local std::vector<double> best;
  thread_local std::vector<int> before;
  thread_local std::vector<unsigned> touched, closed;
  thread_local unsigned stamp = 0;
  if (best.size() < V) best.assign(V, 0.0), before.assign(V, -1), touched.assign(V, 0), closed.assign(V, 0);
  if (++stamp == 0) std::fill(touched.begin(), touched.end(), 0), std::fill(closed.begin(), closed.end(), 0), stamp = 1;
  auto bestOf = [&](std::size_t v) { return touched[v] == stamp ? best[v] : std::numeric_limits<double>::infinity(); };

  enum Kind : int { kFromStart, kNode, kEnd };
  struct Entry {
    double f, g;
    int node;  // the candidate (kFromStart, kNode) or the one the end is reached from (kEnd)
    Kind kind;
    // A min-queue on f; ties by kind and node, so that the path does not depend on the queue.
    bool operator>(const Entry& o) const { return f != o.f ? f > o.f : kind != o.kind ? kind < o.kind : node > o.node; }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  auto push = [&](double g, int v, Kind kind) {
    const double f = kind == kEnd ? g : g + length(nodes_[static_cast<std::size_t>(v)], b);
    if (f <= bound) queue.push({f, g, v, kind});
  };
  forCandidatesWithin(a, b, bound, [&](int v) {
    const auto node = static_cast<std::size_t>(v);
    const std::uint8_t known = fromA ? fromA[node].load(std::memory_order_relaxed) : kUnknown;
    if (known == kApart) return;
    if (known == kUnknown && !towards(node, a)) {
      if (fromA) fromA[node].store(kApart, std::memory_order_relaxed);  // not tangent: never joined
      return;
    }
    push(length(a, nodes_[node]), v, kFromStart);
  });
  while (!queue.empty()) {
    const Entry e = queue.top();
    queue.pop();
    if (e.kind == kEnd) {
      ClearPath path;
      path.lengthM = e.g;
      path.waypoints.push_back(b);
      for (int v = e.node; v != -1; v = before[static_cast<std::size_t>(v)]) path.waypoints.push_back(nodes_[static_cast<std::size_t>(v)]);
      path.waypoints.push_back(a);
      std::reverse(path.waypoints.begin(), path.waypoints.end());
      return path;
    }
    const auto u = static_cast<std::size_t>(e.node);
    if (closed[u] == stamp || e.g > bestOf(u)) continue;
    if (e.kind == kFromStart) {
      // |au| bounds every path to u from below: when this leg is clear it is u's shortest.
      if (e.g == bestOf(u) || !joins(fromA, u, a)) continue;
      best[u] = e.g, touched[u] = stamp, before[u] = -1;
    }
    closed[u] = stamp;
    if (joins(toB, u, b)) push(e.g + length(nodes_[u], b), e.node, kEnd);
    for (const auto& [v, metres] : visible_[u]) {
      const auto w = static_cast<std::size_t>(v);
      const double through = e.g + metres;
      if (closed[w] == stamp || through >= bestOf(w)) continue;
      best[w] = through, touched[w] = stamp, before[w] = e.node;
      push(through, v, kNode);
    }
  }
  return {};
}

std::vector<Point> ClearPaths::detour(Point a, Point b) const {
  // Kept: a plan's legs are found for its verification and again for its report (and for the
  // next plan of the same field), each a search over every candidate.
  const LegKey key{a.x, a.y, b.x, b.y};
  {
    const std::lock_guard lock(detourMutex_);
    if (const auto it = detours_.find(key); it != detours_.end()) return it->second;
  }
  const std::vector<Point> path = shortest(a, b).waypoints;
  std::vector<Point> inner = path.size() <= 2 ? std::vector<Point>{} : std::vector<Point>(path.begin() + 1, path.end() - 1);
  const std::lock_guard lock(detourMutex_);
  if (detours_.size() >= kDetoursKept) detours_.clear();
  detours_.emplace(key, inner);
  return inner;
}

std::vector<int> ClearPaths::linksOf(Point p) const {
  std::vector<int> links;
  for (std::size_t v = 0; v < nodes_.size(); ++v)
    if (towards(v, p) && endpointsFreeLegClear(p, nodes_[v])) links.push_back(static_cast<int>(v));
  return links;
}

void ClearPaths::spread(Point p, const std::vector<int>& links, std::vector<double>& best) const {
  best.assign(nodes_.size(), std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (int v : links) {
    best[static_cast<std::size_t>(v)] = length(p, nodes_[static_cast<std::size_t>(v)]);
    queue.push({best[static_cast<std::size_t>(v)], v});
  }
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > best[static_cast<std::size_t>(u)]) continue;
    for (const auto& [v, metres] : visible_[static_cast<std::size_t>(u)]) {
      const double through = d + metres;
      if (through < best[static_cast<std::size_t>(v)]) {
        best[static_cast<std::size_t>(v)] = through;
        queue.push({through, v});
      }
    }
  }
}

double ClearPaths::through(Point a, const std::vector<double>& best, Point b, const std::vector<int>& linksOfB) const {
  if (endpointsFreeLegClear(a, b)) return length(a, b);
  double d = std::numeric_limits<double>::infinity();
  for (int v : linksOfB) d = std::min(d, best[static_cast<std::size_t>(v)] + length(nodes_[static_cast<std::size_t>(v)], b));
  return d;
}

double ClearPaths::nearestThrough(const std::vector<double>& best, Point b) const {
  // The candidates in order of best[v] + |vb|: the first that a tangent clear leg joins to b
  // gives the least of them (through() over every link of b, without finding them all). Mostly
  // the first or second is: a scan for the least at a time (it vectorises), not a sort.
  thread_local std::vector<double> key;
  const std::size_t V = nodes_.size();
  key.resize(V);
  throughKeys(tangents_.data(), best.data(), V, b.x, b.y, prune_, key.data());
  auto joins = [&](std::size_t v) { return towards(v, b) && endpointsFreeLegClear(nodes_[v], b); };
  constexpr int kScans = 8;
  for (int scan = 0; scan < kScans && V > 0; ++scan) {
    std::size_t least = 0;
    for (std::size_t v = 1; v < V; ++v)
      if (key[v] < key[least]) least = v;
    if (!std::isfinite(key[least])) return std::numeric_limits<double>::infinity();
    if (joins(least)) return key[least];
    key[least] = std::numeric_limits<double>::infinity();
  }
  // Far from every candidate it sees (or walled in): the rest in one heap.
  thread_local std::vector<std::pair<double, std::size_t>> order;
  order.clear();
  for (std::size_t v = 0; v < V; ++v)
    if (std::isfinite(key[v])) order.emplace_back(key[v], v);
  auto later = [](const std::pair<double, std::size_t>& x, const std::pair<double, std::size_t>& y) { return x > y; };
  std::make_heap(order.begin(), order.end(), later);
  while (!order.empty()) {
    std::pop_heap(order.begin(), order.end(), later);
    if (joins(order.back().second)) return order.back().first;
    order.pop_back();
  }
  return std::numeric_limits<double>::infinity();
}

std::vector<double> ClearPaths::distancesFrom(Point from, const std::vector<Point>& to) const {
  // The last answer is kept: validation and then ProblemData ask for the depot's row in turn.
  {
    const std::lock_guard lock(rowMutex_);
    if (lastRowFrom_.x == from.x && lastRowFrom_.y == from.y && lastRowTo_ == to) return lastRow_;
  }
  std::vector<double> out(to.size(), std::numeric_limits<double>::infinity());
  if (!clear(from)) return out;
  std::vector<double> best;
  spread(from, linksOf(from), best);
  for (std::size_t j = 0; j < to.size(); ++j) {
    if (!clear(to[j])) continue;
    out[j] = endpointsFreeLegClear(from, to[j]) ? length(from, to[j]) : nearestThrough(best, to[j]);
  }
  const std::lock_guard lock(rowMutex_);
  lastRowFrom_ = from, lastRowTo_ = to, lastRow_ = out;
  return out;
}

std::vector<double> ClearPaths::distanceTable(const std::vector<Point>& points) const {
  const std::size_t n = points.size();
  std::vector<double> table(n * n, std::numeric_limits<double>::infinity());
  std::vector<char> free(n);
  for (std::size_t i = 0; i < n; ++i) free[i] = clear(points[i]);
  // Per point, the candidates a tangent clear leg joins it to.
  std::vector<std::vector<int>> links(n);
  for (std::size_t i = 0; i < n; ++i)
    if (free[i]) links[i] = linksOf(points[i]);
  std::vector<double> best;
  for (std::size_t i = 0; i < n; ++i) {
    table[i * n + i] = 0.0;
    if (!free[i]) continue;
    spread(points[i], links[i], best);  // every candidate's distance from point i
    for (std::size_t j = i + 1; j < n; ++j)
      if (free[j]) table[i * n + j] = table[j * n + i] = through(points[i], best, points[j], links[j]);
  }
  return table;
}

std::shared_ptr<const ClearPaths> clearPathsOf(const Scenario& scenario) {
  if (!scenario.hasNoFlyZones()) return nullptr;
  // A few recent (zones, clearance) pairs: validation, ProblemData and the verifier of one
  // scenario ask in turn, and a batch of eval scenarios may share one field's zones.
  struct Entry {
    std::vector<Zone> zones;
    double clearanceM;
    std::shared_ptr<const ClearPaths> paths;
  };
  static std::mutex mutex;
  static std::vector<Entry> recent;
  constexpr std::size_t kKept = 4;
  {
    const std::lock_guard lock(mutex);
    for (const Entry& e : recent)
      if (e.clearanceM == scenario.clearanceM && e.zones == scenario.noFlyZones) return e.paths;
  }
  auto paths = std::make_shared<const ClearPaths>(scenario.noFlyZones, scenario.clearanceM);
  const std::lock_guard lock(mutex);
  if (recent.size() == kKept) recent.erase(recent.begin());
  recent.push_back({scenario.noFlyZones, scenario.clearanceM, paths});
  return paths;
}

}  // namespace autowpt::geometry
