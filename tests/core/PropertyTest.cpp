// Property test: 1 000 random small scenarios that pass validation, each
// through every classical solver with and without local search, the plan written to a plan
// file and read back; every plan must pass the independent verifier, figures included. A
// scenario the validator refuses must be refused with an InputError, never anything else.

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <iostream>
#include <map>

#include "PropertyScenarios.h"
#include "io/PlanJson.h"
#include "io/ScenarioJson.h"
#include "planning/Pipeline.h"
#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt::testing {
namespace {

constexpr std::size_t kValidScenarios = 1000;

TEST(Property, EveryClassicalSolverPlansEveryValidScenarioAndEveryPlanVerifies) {
  std::map<std::string, int> valid, refused;
  std::size_t index = 0;
  for (std::size_t planned = 0; planned < kValidScenarios; ++index) {
    ASSERT_LT(index, 20 * kValidScenarios) << "too few drawn scenarios pass validation";
    const Scenario s = propertyScenario(index);
    const std::string kind = propertyKindName(static_cast<PropertyKind>(index % kPropertyKinds));
    try {
      validateScenario(s, s.name);
    } catch (const InputError&) {
      ++refused[kind];
      continue;
    }
    ++valid[kind];
    ++planned;
    // The scenario file round-trips, extreme values included.
    EXPECT_EQ(io::readScenarioJson(io::writeScenarioJson(s), s.name), s) << s.name;
    const ProblemData problem(s);
    for (const char* solver : {"nearest", "savings"})
      for (const bool improve : {false, true}) {
        planning::PlanRequest request;
        request.solver = solver;
        request.options.seed = index;
        if (improve) request.improveIterations = 30;
        if (std::getenv("PROPERTY_TRACE")) std::cerr << s.name << " " << solver << improve << "\n";
        const std::string what = s.name + " " + solver + (improve ? " --improve-iterations 30" : "");
        Plan plan;
        ASSERT_NO_THROW(plan = planning::planProblem(problem, request)) << what;
        const PlanReport report = evaluatePlan(problem, plan);
        const Verification fromFile = verifyPlan(s, io::readPlanJson(io::writePlanJson(s, report), "plan.json", s));
        ASSERT_TRUE(fromFile.ok()) << what << ": " << fromFile.violations.front();
        EXPECT_GE(report.uavCount, s.iotds.empty() ? 0 : 1) << what;
      }
  }
  // Every kind was planned, and the record says how many were refused.
  for (int k = 0; k < kPropertyKinds; ++k) EXPECT_GT(valid[propertyKindName(static_cast<PropertyKind>(k))], 50) << k;
  std::string record;
  for (const auto& [kind, count] : valid) record += kind + " " + std::to_string(count) + " (" + std::to_string(refused[kind]) + " refused)  ";
  RecordProperty("kinds", record);
  std::cout << "planned " << kValidScenarios << " of " << index << " drawn: " << record << "\n";
}

}  // namespace
}  // namespace autowpt::testing
