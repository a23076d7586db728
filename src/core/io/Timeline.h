#pragma once
// The mission timeline an operator reads (`plan --timeline FILE`): per UAV and stop, when it
// arrives, hovers (WPT, then collection) and leaves, and what battery and storage it has left;
// then its return. Every UAV takes off at t = 0.

#include <string>

#include "system/Plan.h"

namespace autowpt::io {

/// CSV: uav,stop,iotd,arrival_s,wpt_s,collect_s,departure_s,battery_left_j,battery_left_pct,
/// storage_left_mb; one row per stop, then one `return` row per UAV (its arrival at the depot).
/// With an unlimited battery the battery columns are empty.
std::string writeTimelineCsv(const ProblemData& problem, const PlanReport& report);

}  // namespace autowpt::io
