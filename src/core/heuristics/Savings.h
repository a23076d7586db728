#pragma once
#include "system/Plan.h"

namespace autowpt::heuristics {

/// Clarke–Wright parallel savings (SPEC §6). Start with one UAV per IoTD; merge the two routes
/// whose ends i, j have the largest saving s_ij = d(0,i) + d(0,j) − d(i,j), as long as the
/// merged route fits both the storage and the battery (flight energy plus every hover energy
/// e_i). Deterministic: ties go to the lower pair of indices. Above 3000 IoTDs only pairs among
/// each IoTD's 100 nearest are considered, to keep memory linear.
Plan solveSavings(const ProblemData& problem, double lambda = 1.0, double mu = 0.0, double nu = 0.0);

}  // namespace autowpt::heuristics
