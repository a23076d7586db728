#pragma once
#include <string>

#include "system/Scenario.h"

namespace autowpt::io {

/// Reads a scenario in any supported format: autowpt JSON, GeoJSON or CVRPLIB (`.vrp`, or a
/// file whose content starts with a TSPLIB header). Validated; throws InputError.
Scenario loadScenario(const std::string& path);

/// Same, from text already in memory; `source` names it in errors and decides by extension.
Scenario parseScenario(const std::string& text, const std::string& source);

}  // namespace autowpt::io
