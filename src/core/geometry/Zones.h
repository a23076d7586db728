#pragma once
// No-fly zones (issue 48), the exact part: a zone is a polygon with holes in the local frame, and
// these are the predicates the flight geometry rests on: whether a zone is a well-formed region,
// whether a point lies in it, how far a point is from it, and whether a leg (a segment) enters
// it. A boundary belongs to no zone: a leg may run along an edge or through a corner that two
// touching zones share, and a stop may sit on the boundary. Torch-free, exact up to the rounding
// of the orientation test (a tolerance relative to the coordinates' size).

#include <string>
#include <utility>
#include <vector>

#include "system/Scenario.h"

namespace autowpt::geometry {

/// A zone is the scenario's NoFlyZone (system/Scenario.h): a name, an outer ring, holes.
using Zone = NoFlyZone;

/// The twice-signed area of the triangle o, a, b: > 0 when o → a → b turns left.
double cross(Point o, Point a, Point b);
/// Twice the ring's signed area: > 0 when its corners run anticlockwise.
double signedArea2(const Ring& ring);
/// The distance from `p` to the segment a–b, and its square.
double distanceToSegment(Point p, Point a, Point b);
double squaredDistanceToSegment(Point p, Point a, Point b);
inline double squaredDistance(Point a, Point b) { return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y); }

/// Whether segments a–b and c–d share any point (touching and overlapping included).
bool segmentsTouch(Point a, Point b, Point c, Point d);

/// Whether `p` lies on the ring's boundary (within the tolerance).
bool onRing(Point p, const Ring& ring);
/// Whether `p` lies strictly inside the ring (not on its boundary).
bool insideRing(Point p, const Ring& ring);

/// Why `zone` is not a region a mission can be refused by: "" when it is one; else one phrase
/// (fewer than 3 corners, a coordinate that is not finite, no area, a ring that crosses or touches
/// itself, a hole not strictly inside the outer ring, holes that overlap).
std::string zoneDefect(const Zone& zone);

/// Whether `p` lies strictly inside the zone (inside its outer ring, outside and off its holes).
bool insideZone(Point p, const Zone& zone);

/// The zone's bounding box (lower-left, upper-right) grown by `margin` on every side: a point
/// or leg outside it is farther than `margin` from the zone.
std::pair<Point, Point> grownBox(const Zone& zone, double margin);

/// The distance from `p` to the zone: 0 inside or on its boundary, else to its nearest edge.
double distanceToZone(Point p, const Zone& zone);

/// Whether the leg a–b passes through the zone's interior: not when it only runs along its
/// boundary or touches it at corners.
bool legEntersZone(Point a, Point b, const Zone& zone);

}  // namespace autowpt::geometry
