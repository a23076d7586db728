#pragma once
// The fixed evaluation set of bench/eval-set: paper-preset scenarios with documented
// seeds and a reference plan each (savings + 30 s of local search; bench/eval-set/build.sh).
// Every quality figure in the README comes from it. Shared by the quality benchmarks.

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/FileText.h"
#include "io/PlanJson.h"
#include "io/ScenarioLoader.h"
#include "system/Verifier.h"

namespace autowpt::bench {

struct EvalInstance {
  std::string key;  ///< paper-n500-s950001
  int n = 0;
  Scenario scenario;
  double referenceEnergyJ = 0.0;
  int referenceUavs = 0;
};

/// Every instance of `dir` with sizes in `sizes` (all if empty), at most `limit` per size (0:
/// all), sorted by N then seed. Each reference plan is verified on load.
inline std::vector<EvalInstance> loadEvalSet(const std::string& dir, const std::set<int>& sizes = {}, int limit = 0) {
  std::vector<EvalInstance> set;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/references"))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  const auto sizeOf = [](const std::string& key) { return std::stoi(key.substr(key.find("-n") + 2)); };
  const auto seedOf = [](const std::string& key) { return std::stol(key.substr(key.find("-s") + 2)); };
  std::sort(files.begin(), files.end(), [&](const auto& a, const auto& b) {
    const std::string ka = a.stem().string(), kb = b.stem().string();
    return sizeOf(ka) != sizeOf(kb) ? sizeOf(ka) < sizeOf(kb) : seedOf(ka) < seedOf(kb);
  });
  std::map<int, int> taken;
  for (const auto& file : files) {
    const std::string key = file.stem().string();
    const int n = sizeOf(key);
    if (!sizes.empty() && !sizes.count(n)) continue;
    if (limit > 0 && taken[n] >= limit) continue;
    ++taken[n];
    EvalInstance instance{key, n, io::loadScenario(dir + "/scenarios/" + key + ".json"), 0.0, 0};
    const PlanReport reference = io::readPlanJson(io::readTextFile(file.string()), file.string(), instance.scenario);
    const Verification verification = verifyPlan(instance.scenario, reference);
    if (!verification.ok()) throw std::runtime_error(file.string() + ": reference rejected: " + verification.violations.front());
    instance.referenceEnergyJ = reference.totalEnergyJ;
    instance.referenceUavs = reference.uavCount;
    set.push_back(std::move(instance));
  }
  return set;
}

}  // namespace autowpt::bench
