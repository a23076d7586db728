#pragma once
// Small figures the benchmarks print; means and deviations come from stats::summarize.

#include <algorithm>
#include <vector>

namespace autowpt::bench {

/// The median of `values` (the mean of the middle two for an even count); `values` not empty.
inline double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t m = values.size() / 2;
  return values.size() % 2 ? values[m] : 0.5 * (values[m - 1] + values[m]);
}

}  // namespace autowpt::bench
