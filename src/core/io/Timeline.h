#pragma once
// The mission timeline an operator reads (`plan --timeline FILE`, and the battery chart of
// `--map`): per UAV and stop, when it arrives, hovers (WPT, then collection) and leaves, and
// what battery and storage it has left; then its return. Every UAV takes off at t = 0.

#include <string>
#include <vector>

#include "system/Plan.h"

namespace autowpt::io {

struct TimelineStop {
  std::size_t iotd = 0;
  double arrivalS = 0.0;
  double departureS = 0.0;       ///< arrival + T^E + T^C
  double energyUsedJ = 0.0;      ///< since takeoff, after the stop
  double batteryLeftJ = 0.0;     ///< after the stop; +inf with an unlimited battery
  double storageLeftBits = 0.0;  ///< after the stop
};

struct RouteTimeline {
  int uav = 0;
  std::vector<TimelineStop> stops;
  double returnS = 0.0;          ///< back at the depot (the route's makespan)
  double energyUsedJ = 0.0;      ///< the route's energy
  double batteryLeftJ = 0.0;     ///< at the return
  double storageLeftBits = 0.0;
};

/// The timeline of every route of `report`, in its order.
std::vector<RouteTimeline> routeTimelines(const ProblemData& problem, const PlanReport& report);

/// CSV: uav,stop,iotd,arrival_s,wpt_s,collect_s,departure_s,battery_left_j,battery_left_pct,
/// storage_left_mb; one row per stop, then one `return` row per UAV (its arrival at the depot).
/// With an unlimited battery the battery columns are empty.
std::string writeTimelineCsv(const ProblemData& problem, const PlanReport& report);

}  // namespace autowpt::io
