// Quality of a trained ATOM model on ../shared/bench against the reference figures there.
//
//   bench_atom_quality [--model FILE] [--decodes greedy,aug,aug:16] [--shared DIR] [--threads T]
//
// Default model: the shipped models/atom-paper.pt. One row per file and decoding: total energy,
// UAV count, gap to the reference (our energy / hgs_total_energy_j − 1), the reference nearest
// neighbour's gap beside it, and seconds. Every plan passes the verifier first.

#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <sstream>

#include "BenchScenarios.h"
#include "io/ScenarioLoader.h"
#include "neural/NeuralPlanner.h"
#include "system/Verifier.h"

using namespace autowpt;

int main(int argc, char** argv) {
  std::string shared = AUTOWPT_SHARED_DIR, model = AUTOWPT_SHIPPED_MODEL, decodes = "greedy,aug,aug:16";
  int threads = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--shared")) shared = argv[i + 1];
    if (!std::strcmp(argv[i], "--model")) model = argv[i + 1];
    if (!std::strcmp(argv[i], "--decodes")) decodes = argv[i + 1];
    if (!std::strcmp(argv[i], "--threads")) threads = std::stoi(argv[i + 1]);
  }
  std::vector<std::string> decodeList;
  std::stringstream list(decodes);
  for (std::string d; std::getline(list, d, ',');) decodeList.push_back(d);

  fmt::print("model {}\n", model);
  fmt::print("{:<16} {:>5}  {:<10} {:>13} {:>5} {:>8} {:>12} {:>8}\n", "file", "N", "decode", "energy (J)", "UAVs", "gap",
             "nearest gap", "seconds");
  std::map<std::string, double> worst;  // "decode N=…" → worst gap
  for (const bench::BenchScenario& entry : bench::benchScenarios(shared)) {
    const Scenario scenario = io::loadScenario(entry.file);
    const ProblemData problem(scenario);
    for (const std::string& decode : decodeList) {
      neural::AtomPlanOptions options;
      options.modelPath = model;
      options.decode = decode;
      options.threads = threads;
      const auto start = std::chrono::steady_clock::now();
      const Plan plan = neural::planWithAtom(problem, options);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const Verification verification = verifyPlan(scenario, plan);
      if (!verification.ok()) {
        std::cerr << decode << " on " << entry.key << ": " << verification.violations.front() << "\n";
        return 1;
      }
      const PlanReport report = evaluatePlan(problem, plan);
      const double gap = report.totalEnergyJ / entry.hgsEnergyJ - 1.0;
      const std::string group = fmt::format("{} N={}", decode, scenario.iotds.size());
      worst[group] = worst.count(group) ? std::max(worst[group], gap) : gap;
      fmt::print("{:<16} {:>5}  {:<10} {:>13.1f} {:>5} {:>+7.2f}% {:>+11.2f}% {:>8.3f}\n", entry.key, scenario.iotds.size(),
                 decode, report.totalEnergyJ, report.uavCount, 100.0 * gap, 100.0 * (entry.nearestEnergyJ / entry.hgsEnergyJ - 1.0),
                 seconds);
    }
  }
  fmt::print("\nworst gap per decoding and N:\n");
  for (const auto& [group, gap] : worst) fmt::print("  {:<16} {:+.2f}%\n", group, 100.0 * gap);
  return 0;
}
