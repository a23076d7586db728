#pragma once
#include "system/Plan.h"

namespace autowpt::heuristics {

/// Nearest feasible neighbour (docs/planners.md): from the current node fly to the closest unserved IoTD
/// that the decoding mask of docs/system-model.md allows (fits the remaining storage and leaves enough
/// battery to return); when none is allowed, return to the depot and start the next UAV.
/// Deterministic: ties go to the lower IoTD index.
Plan solveNearestNeighbour(const ProblemData& problem);

}  // namespace autowpt::heuristics
