#pragma once
// The scenario: the IoT field, the data center and the UAV and radio parameters (docs/system-model.md, docs/file-formats.md).
// Fields keep the units of the scenario file where those are not SI (MB, mAh, dBm, dB); the
// accessors named after SI units convert.

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "system/Units.h"

namespace autowpt {

/// A ground position in a local east-north frame, metres.
struct Point {
  double x = 0.0;
  double y = 0.0;
  bool operator==(const Point&) const = default;
};

/// A WGS84 position, degrees.
struct GeoPoint {
  double latDeg = 0.0;
  double lonDeg = 0.0;
  bool operator==(const GeoPoint&) const = default;
};

/// One IoT device: where it is and how much data it uploads.
struct Iotd {
  std::string id;
  Point position;                 ///< metres in the scenario frame
  double dataMb = 0.0;            ///< data to upload, MB (10^6 bytes)
  std::optional<GeoPoint> geo;    ///< the geodetic position it was read from, if any
  double dataBits() const { return units::mbToBits(dataMb); }
  bool operator==(const Iotd&) const = default;
};

/// The UAV type every UAV of the fleet shares.
struct UavSpec {
  double speedMps = 10.0;          ///< v, flight speed
  double altitudeM = 20.0;         ///< H, constant flight and hover altitude
  double flightPowerW = 75.0;      ///< P^F
  double hoverPowerW = 50.0;       ///< P^H
  double wptPowerW = 0.5;          ///< P^T, RF power transmitted while charging an IoTD
  double collectPowerW = 0.5;      ///< P^C, receiver power while collecting data
  /// Battery charge; +infinity means no battery limit (CVRPLIB input, `null` in files).
  double batteryMah = 2200.0;
  double batteryVoltageV = 7.4;
  double storageMb = 150.0;        ///< C_max in MB

  double batteryJoules() const { return units::batteryJoules(batteryMah, batteryVoltageV); }
  double storageBits() const { return units::mbToBits(storageMb); }
  bool hasBatteryLimit() const { return std::isfinite(batteryMah); }
  bool operator==(const UavSpec&) const = default;
};

/// Radio and energy-harvesting parameters of the WPT and uplink channel.
struct RadioSpec {
  double bandwidthHz = 2e6;        ///< B
  double noiseDbm = -110.0;        ///< σ² in dBm
  double refGainDb = -30.0;        ///< β0, channel power gain at 1 m, dB
  double ehEfficiency = 0.5;       ///< η, linear energy-harvesting efficiency
  bool operator==(const RadioSpec&) const = default;
};

/// A rectangular area [0, width] × [0, height] in the scenario frame.
struct Area {
  double widthM = 0.0;
  double heightM = 0.0;
  bool operator==(const Area&) const = default;
};

/// A closed ring of corners, the closing edge implied (the last corner is not the first again).
using Ring = std::vector<Point>;

/// A region no UAV may fly over (an airfield's control zone, a building): a polygon with holes
/// in the scenario frame (docs/file-formats.md, "No-fly zones"). A UAV keeps the scenario's
/// clearance from it; its boundary itself belongs to no zone.
struct NoFlyZone {
  std::string name;
  Ring outer;               ///< its boundary, in either orientation
  std::vector<Ring> holes;  ///< free space inside it (a courtyard), each inside `outer`
  /// The geodetic rings it was read from (outer first, then the holes), if any.
  std::vector<std::vector<GeoPoint>> geo = {};
  bool operator==(const NoFlyZone&) const = default;
};

/// The clearance a UAV keeps from every no-fly zone when a scenario states none, metres.
inline constexpr double kDefaultClearanceM = 5.0;
/// The largest clearance accepted, metres.
inline constexpr double kMaxClearanceM = 1e5;
/// The most corners all no-fly zones may have together (their rings' corners, holes included).
inline constexpr std::size_t kMaxZoneCorners = 10000;

/// How route lengths are measured between two points.
enum class DistanceRule {
  Euclidean,        ///< straight ground distance
  RoundedEuclidean  ///< CVRPLIB EUC_2D: nearest integer of the Euclidean distance
};

struct Scenario {
  std::string name;
  std::optional<Area> area;        ///< absent for geodetic and CVRPLIB input
  Point depot;                     ///< data center (the origin for geodetic input)
  std::optional<GeoPoint> depotGeo;///< set when positions are geodetic
  UavSpec uav;
  RadioSpec radio;
  std::vector<Iotd> iotds;
  DistanceRule distanceRule = DistanceRule::Euclidean;
  /// Where no UAV may fly; legs between stops go round them (geometry/ClearPaths.h).
  std::vector<NoFlyZone> noFlyZones;
  /// The distance a UAV keeps from every zone, metres (read only when there are zones).
  double clearanceM = kDefaultClearanceM;

  bool isGeodetic() const { return depotGeo.has_value(); }
  bool hasNoFlyZones() const { return !noFlyZones.empty(); }
  /// Straight ground distance under the scenario's distance rule, metres (with no-fly zones a
  /// leg's length is ProblemData's, the path round them).
  double distance(Point a, Point b) const;
  /// S of docs/model.md: the longer side of the area, or of the bounding box of depot and IoTDs
  /// (with its lower-left corner taken as the origin) where no area is given.
  double scaleM() const;
  /// Lower-left corner of the bounding frame used for drawing and normalisation.
  Point frameOrigin() const;
  bool operator==(const Scenario&) const = default;
};

/// Checks every field and every IoTD's servability; throws InputError naming `source` and the
/// offending field. A scenario that passes has a plan (one UAV per IoTD, docs/system-model.md).
void validateScenario(const Scenario& scenario, const std::string& source);

/// The documented range of one physical parameter (README, "Physical ranges"): min … max, or
/// (min … max] where openMin. validateScenario refuses anything outside.
struct PhysicalRange {
  const char* field;
  double min, max;
  const char* unit;
  bool openMin;
  double (*value)(const Scenario&);
  void (*set)(Scenario&, double);
  bool allowsUnlimited = false;  ///< +∞ (null in the file) means "no limit" and is accepted
};
const std::vector<PhysicalRange>& physicalRanges();

/// Largest datum one IoTD may hold (MB).
inline constexpr double kMaxDataMb = 1e6;

/// Most bytes an IoTD id or a scenario name may hold.
inline constexpr std::size_t kMaxIdLength = 256;
inline constexpr std::size_t kMaxNameLength = 1024;
/// Largest coordinate magnitude accepted, metres (keeps every distance finite and meaningful).
inline constexpr double kMaxCoordinateM = 1e7;

}  // namespace autowpt
