#pragma once
// The scenario files of bench/data with their reference figures (reference.json), sorted
// by N then name. Shared by the quality benchmarks.

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/FileText.h"

namespace autowpt::bench {

struct BenchScenario {
  std::string key;   ///< file stem, e.g. paper-n500-s1
  std::string file;
  double hgsEnergyJ = 0.0;      ///< the reference solver's total energy
  double nearestEnergyJ = 0.0;  ///< the reference's nearest-neighbour total energy
};

inline std::vector<BenchScenario> benchScenarios(const std::string& dir) {
  const auto reference = nlohmann::json::parse(io::readTextFile(dir + "/reference.json"));
  std::vector<BenchScenario> list;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json" || entry.path().filename() == "reference.json") continue;
    const std::string key = entry.path().stem().string();
    const auto& figures = reference.at(key);
    list.push_back({key, entry.path().string(), figures.at("hgs_total_energy_j").get<double>(),
                    figures.at("nearest_total_energy_j").get<double>()});
  }
  const auto n = [](const BenchScenario& s) { return std::stoi(s.key.substr(s.key.find("-n") + 2)); };
  std::sort(list.begin(), list.end(), [&](const BenchScenario& a, const BenchScenario& b) {
    return n(a) != n(b) ? n(a) < n(b) : a.key < b.key;
  });
  return list;
}

}  // namespace autowpt::bench
