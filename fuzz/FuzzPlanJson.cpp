// Harness of the plan reader and the verifier (`autowpt verify`): any text as the plan of a
// fixed scenario (tests/data/good/small.json, read once). What reads must verify or be
// rejected with violations; nothing may crash, hang or throw anything but InputError.

#include <cstdint>

#include "FuzzTarget.h"
#include "io/FileText.h"
#include "io/PlanJson.h"
#include "io/ScenarioLoader.h"
#include "system/Verifier.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const autowpt::Scenario scenario = autowpt::io::loadScenario(AUTOWPT_FUZZ_SCENARIO);
  return autowpt::fuzz::refuseOnlyWithInputError(data, size, [](const std::string& text) {
    const autowpt::PlanReport claimed = autowpt::io::readPlanJson(text, "fuzz-plan.json", scenario);
    const autowpt::Verification verification = autowpt::verifyPlan(scenario, claimed);
    if (!verification.ok() && verification.violations.front().empty()) std::abort();  // a rejection says why
  });
}
