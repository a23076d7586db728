#pragma once
// Summary statistics for experiment tables: a sample's min, mean, standard deviation
// and the 95 % confidence interval of its mean (Student's t), and the paired comparison of two
// planners on the same instances.

#include <cstddef>
#include <functional>
#include <string>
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
  /// Two-sided p-value of the paired t-test on the differences (1 when they are all 0 or there
  /// is one instance; 0 when they are all the same non-zero value).
  double pValue = 1.0;
  /// Whether the interval excludes 0: the difference is real at the 5 % level.
  bool significant() const { return count > 1 && (meanDifference - ci95 > 0.0 || meanDifference + ci95 < 0.0); }
};
/// Throws std::invalid_argument when the sizes differ.
Paired pairedComparison(const std::vector<double>& a, const std::vector<double>& b);

/// a against b as independent samples of unequal variance (Welch's t-test): the experiments'
/// test over the training seeds, a[k] the mean energy of cell a's model trained with seed k.
struct Welch {
  double meanDifference = 0.0;  ///< mean(a) − mean(b)
  double degreesOfFreedom = 0.0;  ///< Welch–Satterthwaite
  /// Two-sided p-value; 1 when either sample has fewer than 2 values or both have no spread
  /// (then nothing can be told apart).
  double pValue = 1.0;
};
Welch welchComparison(const std::vector<double>& a, const std::vector<double>& b);

/// Holm's step-down adjustment of a family of p-values (same order as given): the k-th smallest
/// becomes max over j ≤ k of min(1, (m − j + 1)·p_(j)), which holds the family-wise error rate.
std::vector<double> holmAdjusted(const std::vector<double>& pValues);

/// An order of named cells that the data supports: the names by mean (lowest first), each
/// neighbour pair joined by " < " when `differ(a, b)` says the two differ (e.g. a Holm-adjusted
/// p below 0.05) and by " ≈ " when not, so a tie is never written as an order.
struct RankedName {
  std::string name;
  double mean = 0.0;
};
std::string supportedOrder(std::vector<RankedName> cells, const std::function<bool(const std::string&, const std::string&)>& differ);

/// The verdict on a claimed strict order (names, best first) by the pairwise tests: contradicted
/// when some claimed pair is significantly the other way round, reproduced when every neighbour
/// pair of the claim is significantly the claimed way, not resolved otherwise (a tie in between).
/// `better(a, b)`: a significantly below b.
std::string orderVerdict(const std::vector<std::string>& claimed, const std::function<bool(const std::string&, const std::string&)>& better);

}  // namespace autowpt::stats
