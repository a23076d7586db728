#pragma once
// The optimal split (Beasley 1983; Prins 2004): a visiting order of every IoTD cut into routes
// at the places that minimise the total energy, under storage and battery per route. The order
// is kept; only where the UAVs go home changes. A decoder that returns only when nothing fits
// (forced returns) leaves its routes full; the split ends them where the order says.

#include <cstddef>
#include <vector>

#include "system/Plan.h"
#include "system/ProblemData.h"

namespace autowpt::search {

/// `tour` (IoTD indices, each once) cut optimally into routes. A route is feasible when its
/// data fit the storage and, at every stop, what it has used plus the flight home fits the
/// battery (the decoding mask's rule, so any route of the split is one a decoder could fly).
/// Ties go to fewer routes. O(N · L), L the longest feasible route.
std::vector<Route> splitTour(const ProblemData& problem, const std::vector<std::size_t>& tour);

/// The plan's routes, one after another, split again: never more energy than `plan` (its own
/// cuts are among those the split considers), the same solver and compute time.
Plan splitPlan(const ProblemData& problem, const Plan& plan);

}  // namespace autowpt::search
