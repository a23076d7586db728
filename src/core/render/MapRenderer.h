#pragma once
// Mission maps with Cairo: the area, the data center, the IoTDs (marker size by data) and one
// coloured polyline per UAV, with a title and a legend (UAV count, per-UAV and total energy).

#include <string>

#include "system/Plan.h"
#include "system/Scenario.h"

namespace autowpt::render {

/// Writes the map to `path`; the format follows the extension, `.svg` or `.png`.
/// Throws InputError for any other extension, std::runtime_error if Cairo fails.
void renderMap(const Scenario& scenario, const PlanReport& report, const std::string& path);

}  // namespace autowpt::render
