// Harnesses of the three scenario readers (one binary each, chosen by AUTOWPT_FUZZ_FORMAT):
// scenario JSON, GeoJSON and CVRPLIB. A scenario that reads is validated; then the physics
// (ProblemData: the closed-form hover times of every IoTD) and, for small ones, a nearest-
// neighbour plan through the verifier must work on it (with its report's detours round no-fly
// zones), whatever numbers the file held.

#include <cstdint>

#include "FuzzTarget.h"
#include "heuristics/NearestNeighbour.h"
#include "io/Cvrplib.h"
#include "io/GeoJson.h"
#include "io/ScenarioJson.h"
#include "system/Verifier.h"

namespace {

autowpt::Scenario readScenario(const std::string& text) {
#if AUTOWPT_FUZZ_FORMAT == 1
  return autowpt::io::readScenarioJson(text, "fuzz.json");
#elif AUTOWPT_FUZZ_FORMAT == 2
  return autowpt::io::readScenarioGeoJson(text, "fuzz.geojson");
#else
  return autowpt::io::readScenarioCvrplib(text, "fuzz.vrp");
#endif
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return autowpt::fuzz::refuseOnlyWithInputError(data, size, [](const std::string& text) {
    const autowpt::Scenario scenario = readScenario(text);  // validated by the reader
    const autowpt::ProblemData problem(scenario);
    for (std::size_t i = 0; i < problem.size(); ++i)
      if (!(problem.hoverEnergy(i) >= 0.0) || !std::isfinite(problem.hoverEnergy(i))) std::abort();
    if (problem.size() <= 64) {
      const autowpt::Plan plan = autowpt::heuristics::solveNearestNeighbour(problem);
      if (!autowpt::verifyPlan(scenario, plan).ok()) std::abort();
      // Its report, detours round no-fly zones included, states what the verifier recomputes.
      if (!autowpt::verifyPlan(scenario, autowpt::evaluatePlan(problem, plan)).ok()) std::abort();
    }
  });
}
