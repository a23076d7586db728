#pragma once
// The `--sizes N:batch,N:batch` list that the training benchmarks (bench_training_speed,
// bench_imitation_speed) take, parsed in one place.

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "BenchOptions.h"

namespace autowpt::bench {

/// "50:128" → {50, 128}; both whole numbers ≥ 1, else std::invalid_argument.
inline std::pair<int, int> parseSizeBatch(const std::string& item) {
  const auto colon = item.find(':');
  if (colon == std::string::npos) throw std::invalid_argument("'" + item + "' is not N:batch");
  const int n = parseInt(item.substr(0, colon)), batch = parseInt(item.substr(colon + 1));
  if (n < 1 || batch < 1) throw std::invalid_argument("'" + item + "' needs N and batch of at least 1");
  return {n, batch};
}

/// "50:128,100:64" → {{50, 128}, {100, 64}}.
inline std::vector<std::pair<int, int>> parseSizeBatchList(const std::string& list) {
  return parseList(list, &parseSizeBatch);
}

}  // namespace autowpt::bench
