#pragma once
// Mission maps with Cairo: the area, the data center, the IoTDs (marker size by data) and one
// coloured polyline per UAV, with a title and a legend (UAV count, per-UAV and total energy).

#include <string>

#include "system/Plan.h"
#include "system/Scenario.h"

namespace autowpt::render {

/// Throws InputError (option --map) unless `path` ends in `.svg` or `.png`.
void checkMapPath(const std::string& path);

/// The map's bytes in the format `path`'s extension names, `.svg` or `.png` (nothing is
/// written). Throws InputError for any other extension, std::runtime_error if Cairo fails.
std::string renderMapBytes(const Scenario& scenario, const PlanReport& report, const std::string& path);

/// renderMapBytes written to `path` (io::writeTextFile).
void renderMap(const Scenario& scenario, const PlanReport& report, const std::string& path);

}  // namespace autowpt::render
