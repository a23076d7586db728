#include "neural/training/Evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "generate/Generator.h"
#include "search/Improver.h"
#include "system/Verifier.h"

namespace autowpt::neural {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

EvaluationSummary evaluateModel(Policy& model, const std::vector<Scenario>& scenarios, const DecodeOptions& decode,
                                torch::Device device, std::optional<double> timeLimitSeconds) {
  EvaluationSummary s;
  s.instances = static_cast<int>(scenarios.size());
  if (scenarios.empty()) return s;
  std::vector<double> energies;
  double uavs = 0.0, ms = 0.0;
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    const ProblemData problem(scenarios[k]);
    const auto start = Clock::now();
    DecodeOptions options = decode;
    options.seed = decode.seed + k;
    Plan plan = decodeBest(model, problem, options, device);
    if (timeLimitSeconds) {
      // What the decode left of the limit goes to local search, as `plan --time-limit` spends it.
      const double left = *timeLimitSeconds - std::chrono::duration<double>(Clock::now() - start).count();
      if (left > 0.0) {
        search::ImproveOptions improve;
        improve.timeLimitSeconds = left;
        improve.seed = options.seed;
        plan = search::improvePlan(problem, plan, improve);
      }
    }
    ms += std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    const Verification v = verifyPlan(scenarios[k], plan);
    if (!v.ok()) throw std::logic_error("the model produced a plan the verifier rejects: " + v.violations.front());
    const PlanReport report = evaluatePlan(problem, plan);
    energies.push_back(report.totalEnergyJ);
    uavs += report.uavCount;
  }
  double sum = 0.0, squares = 0.0;
  for (double e : energies) sum += e;
  s.meanEnergyJ = sum / s.instances;
  for (double e : energies) squares += (e - s.meanEnergyJ) * (e - s.meanEnergyJ);
  s.stdEnergyJ = std::sqrt(squares / s.instances);
  s.minEnergyJ = *std::min_element(energies.begin(), energies.end());
  s.meanUavs = uavs / s.instances;
  s.meanMs = ms / s.instances;
  return s;
}

EvaluationSummary evaluateModel(Policy& model, const std::string& preset, int n, int instances, std::uint64_t seed,
                                const DecodeOptions& decode, torch::Device device, std::optional<double> timeLimitSeconds) {
  const auto settings = presetAt(preset, {}, n);
  std::vector<Scenario> scenarios;
  for (int k = 0; k < instances; ++k) scenarios.push_back(generate::generateScenario(settings, seed + static_cast<std::uint64_t>(k)));
  DecodeOptions seeded = decode;
  seeded.seed = seed;
  return evaluateModel(model, scenarios, seeded, device, timeLimitSeconds);
}

}  // namespace autowpt::neural
