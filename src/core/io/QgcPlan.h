#pragma once
// Missions a drone can fly: one QGroundControl `.plan` file per UAV (QGC's JSON plan format,
// file version 1, mission version 2, as QGC 4.x writes it). Each mission takes off at the
// depot to the scenario's altitude H, sets the plan's flight speed, flies one waypoint per IoTD
// in route order at H holding there for that stop's T^E + T^C, and returns to launch.

#include <optional>
#include <string>
#include <vector>

#include "system/Plan.h"

namespace autowpt::io {

/// One file of a QGC export: its name inside the export folder and its content.
struct QgcPlanFile {
  std::string name;     ///< uav-K.plan, K the 1-based UAV number
  std::string content;
};

/// The position of every IoTD and of the depot in WGS84, for the mission files and GeoJSON
/// routes: a geodetic scenario's own coordinates, or a planar scenario placed with its depot at
/// `origin`. Throws
/// InputError (source "--origin") when a planar scenario has no origin, a geodetic one is
/// given one, or a position lies too far from the depot for a local east-north frame.
struct MissionGeometry {
  GeoPoint depot;
  std::vector<GeoPoint> iotds;  ///< indexed like Scenario::iotds
  Point depotLocal;             ///< the depot in the scenario frame
  /// Each no-fly zone's rings (outer first, then its holes) in WGS84, like Scenario::noFlyZones.
  std::vector<std::vector<std::vector<GeoPoint>>> zones;
  /// A point of the scenario frame (a detour's waypoint) in WGS84.
  GeoPoint place(Point scenarioPoint) const;
};
MissionGeometry missionGeometry(const Scenario& scenario, const std::optional<GeoPoint>& origin);

/// The QGC mission of every route of `report`, in UAV order: take-off, each detour's waypoints
/// and each stop (held for its hover time), return to launch; every no-fly zone an exclusion
/// polygon of the geoFence (a zone whose courtyard holds the depot: that courtyard an inclusion).
std::vector<QgcPlanFile> writeQgcPlans(const Scenario& scenario, const PlanReport& report, const MissionGeometry& geometry);

/// "LAT,LON" in degrees (latitude −90 … 90, longitude −180 … 180); throws InputError naming
/// `option` otherwise.
GeoPoint parseLatLon(const std::string& text, const std::string& option);

/// MAVLink command ids the missions use (MAV_CMD).
inline constexpr int kMavCmdNavWaypoint = 16;
inline constexpr int kMavCmdNavReturnToLaunch = 20;
inline constexpr int kMavCmdNavTakeoff = 22;
inline constexpr int kMavCmdDoChangeSpeed = 178;

}  // namespace autowpt::io
