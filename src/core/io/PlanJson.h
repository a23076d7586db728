#pragma once
// The autowpt plan JSON format (SPEC §7).

#include <string>

#include "system/Plan.h"
#include "system/Scenario.h"

namespace autowpt::io {

std::string writePlanJson(const Scenario& scenario, const PlanReport& report);

/// Reads a plan file's routes and every figure it states, resolving IoTD ids against
/// `scenario`. Throws InputError for malformed files, unknown ids or another scenario's plan;
/// whether the plan is feasible and its figures right is verifyPlan's business.
PlanReport readPlanJson(const std::string& text, const std::string& source, const Scenario& scenario);

}  // namespace autowpt::io
