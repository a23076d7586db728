#pragma once
// The `--sizes N:batch,N:batch` list that the training benchmarks (bench_training_speed,
// bench_imitation_speed) take, parsed in one place.

#include <string>
#include <utility>
#include <vector>

namespace autowpt::bench {

/// "50:128,100:64" → {{50, 128}, {100, 64}}.
inline std::vector<std::pair<int, int>> parseSizeBatchList(std::string list) {
  std::vector<std::pair<int, int>> cases;
  while (!list.empty()) {
    const auto colon = list.find(':');
    cases.emplace_back(std::stoi(list), std::stoi(list.substr(colon + 1)));
    const auto comma = list.find(',');
    list = comma == std::string::npos ? "" : list.substr(comma + 1);
  }
  return cases;
}

}  // namespace autowpt::bench
