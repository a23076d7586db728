#pragma once
// WGS84 positions to a local east-north frame at an origin (the data center), and back.

#include "system/Scenario.h"

namespace autowpt::geodesy {

/// East/north metres of `p` in the local tangent plane at `origin` (exact ECEF → ENU rotation,
/// the up component dropped: UAV routes are measured on the ground).
Point toLocal(GeoPoint p, GeoPoint origin);

/// Inverse of toLocal to better than a millimetre over tens of kilometres (Newton iteration).
GeoPoint fromLocal(Point p, GeoPoint origin);

}  // namespace autowpt::geodesy
