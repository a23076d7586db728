#include "stats/Statistics.h"

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace autowpt::stats {

namespace {
/// t_{0.975, n − 1}.
double tQuantile(std::size_t n) {
  const boost::math::students_t distribution(static_cast<double>(n - 1));
  return boost::math::quantile(distribution, 0.975);
}
}  // namespace

Summary summarize(const std::vector<double>& values) {
  Summary s;
  s.count = values.size();
  if (values.empty()) return s;
  s.min = *std::min_element(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(s.count);
  if (s.count < 2) return s;
  double squares = 0.0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(squares / static_cast<double>(s.count - 1));
  s.ci95 = tQuantile(s.count) * s.std / std::sqrt(static_cast<double>(s.count));
  return s;
}

Paired pairedComparison(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("pairedComparison: samples of different sizes");
  std::vector<double> differences;
  double wins = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    differences.push_back(a[i] - b[i]);
    wins += a[i] < b[i] ? 1.0 : a[i] == b[i] ? 0.5 : 0.0;
  }
  const Summary d = summarize(differences);
  Paired p;
  p.count = d.count;
  p.meanDifference = d.mean;
  p.ci95 = d.ci95;
  p.winRate = a.empty() ? 0.0 : wins / static_cast<double>(a.size());
  return p;
}

}  // namespace autowpt::stats
