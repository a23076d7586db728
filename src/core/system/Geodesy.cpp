#include "system/Geodesy.h"

#include <array>
#include <cmath>
#include <numbers>

namespace autowpt::geodesy {

namespace {
constexpr double kSemiMajorM = 6378137.0;            // WGS84 a
constexpr double kFlattening = 1.0 / 298.257223563;  // WGS84 f
constexpr double kEccentricitySq = kFlattening * (2.0 - kFlattening);

double radians(double deg) { return deg * std::numbers::pi / 180.0; }

std::array<double, 3> toEcef(GeoPoint p) {
  const double lat = radians(p.latDeg), lon = radians(p.lonDeg);
  const double primeVertical = kSemiMajorM / std::sqrt(1.0 - kEccentricitySq * std::sin(lat) * std::sin(lat));
  return {primeVertical * std::cos(lat) * std::cos(lon), primeVertical * std::cos(lat) * std::sin(lon),
          primeVertical * (1.0 - kEccentricitySq) * std::sin(lat)};
}
}  // namespace

Point toLocal(GeoPoint p, GeoPoint origin) {
  const auto a = toEcef(p), o = toEcef(origin);
  const double dx = a[0] - o[0], dy = a[1] - o[1], dz = a[2] - o[2];
  const double lat = radians(origin.latDeg), lon = radians(origin.lonDeg);
  const double east = -std::sin(lon) * dx + std::cos(lon) * dy;
  const double north = -std::sin(lat) * std::cos(lon) * dx - std::sin(lat) * std::sin(lon) * dy +
                       std::cos(lat) * dz;
  return {east, north};
}

GeoPoint fromLocal(Point p, GeoPoint origin) {
  // Metres per degree at the origin (meridian and parallel radii) seed and step the Newton
  // iteration; the Jacobian of toLocal is that diagonal to within 1e-3 over field sizes.
  const double lat = radians(origin.latDeg);
  const double s = std::sin(lat);
  const double w = std::sqrt(1.0 - kEccentricitySq * s * s);
  const double meridianM = kSemiMajorM * (1.0 - kEccentricitySq) / (w * w * w);
  const double parallelM = kSemiMajorM / w * std::cos(lat);
  const double metresPerDegLat = meridianM * std::numbers::pi / 180.0;
  const double metresPerDegLon = parallelM * std::numbers::pi / 180.0;
  GeoPoint guess{origin.latDeg + p.y / metresPerDegLat, origin.lonDeg + p.x / metresPerDegLon};
  for (int iteration = 0; iteration < 8; ++iteration) {
    const Point at = toLocal(guess, origin);
    guess.latDeg += (p.y - at.y) / metresPerDegLat;
    guess.lonDeg += (p.x - at.x) / metresPerDegLon;
  }
  return guess;
}

}  // namespace autowpt::geodesy
