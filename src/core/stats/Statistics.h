#pragma once
// Summary statistics for experiment tables (issue 15): a sample's min, mean, standard deviation
// and the 95 % confidence interval of its mean (Student's t), and the paired comparison of two
// planners on the same instances.

#include <cstddef>
#include <vector>

namespace autowpt::stats {

struct Summary {
  std::size_t count = 0;
  double min = 0.0, mean = 0.0;
  double std = 0.0;         ///< sample standard deviation (n − 1); 0 for one value
  double ci95 = 0.0;        ///< half-width of the 95 % interval of the mean, t_{0.975, n−1}·s/√n; 0 for one value
};
Summary summarize(const std::vector<double>& values);

/// a against b on the same instances (a[i] and b[i] one instance; lower is better).
struct Paired {
  std::size_t count = 0;
  double meanDifference = 0.0;  ///< mean of a[i] − b[i]
  double ci95 = 0.0;            ///< half-width of its 95 % interval (Student's t on the differences)
  double winRate = 0.0;         ///< share of instances where a[i] < b[i], ties counting one half
  /// Whether the interval excludes 0: the difference is real at the 5 % level.
  bool significant() const { return count > 1 && (meanDifference - ci95 > 0.0 || meanDifference + ci95 < 0.0); }
};
/// Throws std::invalid_argument when the sizes differ.
Paired pairedComparison(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace autowpt::stats
