#pragma once
// The autowpt plan JSON format (docs/file-formats.md).

#include <string>

#include "system/Plan.h"
#include "system/Scenario.h"

#include "system/InputError.h"

namespace autowpt::io {

std::string writePlanJson(const Scenario& scenario, const PlanReport& report);

/// A plan file that reads but does not fit the scenario: another scenario's name, an IoTD id
/// the scenario does not have, a stop whose id is not its IoTD's. The plan is wrong for this
/// scenario (verify: exit 1), not malformed (exit 2).
class PlanMismatch : public InputError {
 public:
  using InputError::InputError;
};

/// Reads a plan file's routes and every figure it states, resolving IoTD ids against
/// `scenario`. Throws InputError for malformed files and PlanMismatch for a plan of another
/// scenario; whether the plan is feasible and its figures right is verifyPlan's business.
PlanReport readPlanJson(const std::string& text, const std::string& source, const Scenario& scenario);

}  // namespace autowpt::io
