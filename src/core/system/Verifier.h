#pragma once
// The independent plan verifier (docs/system-model.md): every IoTD served exactly once, every route within
// storage and battery, and every figure the plan states recomputed from the scenario alone.
// It shares no code with the planners beyond the closed-form EnergyModel. Round no-fly zones it
// flies the waypoints a plan states and checks every segment against the zones' corners with the
// exact predicates of geometry/Zones.h; a bare Plan (a solver's, no waypoints) takes its detours
// from the path finder first, and those are checked the same way.

#include <string>
#include <vector>

#include "system/Plan.h"

namespace autowpt {

struct Verification {
  std::vector<std::string> violations;  ///< one readable sentence each; empty iff all is right
  bool ok() const { return violations.empty(); }
};

/// Relative slack on E_route ≤ E_max and ΣD ≤ C_max: floating-point round-off only.
inline constexpr double kCapacitySlack = 1e-9;
/// Stated figures must match recomputed ones to this relative tolerance (or 1e-6 absolute).
inline constexpr double kFigureTolerance = 1e-7;

/// Checks feasibility and, when `checkFigures`, every stated figure of `claimed`.
Verification verifyPlan(const Scenario& scenario, const PlanReport& claimed, bool checkFigures = true);

/// Feasibility of a plan as a solver produced it (no stated figures to compare).
Verification verifyPlan(const Scenario& scenario, const Plan& plan);

}  // namespace autowpt
