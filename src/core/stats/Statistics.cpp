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
  if (d.count > 1) {
    if (d.std > 0.0) {
      const double t = d.mean / (d.std / std::sqrt(static_cast<double>(d.count)));
      const boost::math::students_t distribution(static_cast<double>(d.count - 1));
      p.pValue = 2.0 * boost::math::cdf(boost::math::complement(distribution, std::abs(t)));
    } else {
      p.pValue = d.mean == 0.0 ? 1.0 : 0.0;
    }
  }
  return p;
}

Welch welchComparison(const std::vector<double>& a, const std::vector<double>& b) {
  Welch w;
  const Summary sa = summarize(a), sb = summarize(b);
  w.meanDifference = sa.mean - sb.mean;
  if (sa.count < 2 || sb.count < 2) return w;
  const double va = sa.std * sa.std / static_cast<double>(sa.count), vb = sb.std * sb.std / static_cast<double>(sb.count);
  if (va + vb <= 0.0) return w;
  w.degreesOfFreedom = (va + vb) * (va + vb) /
                       (va * va / static_cast<double>(sa.count - 1) + vb * vb / static_cast<double>(sb.count - 1));
  const double t = w.meanDifference / std::sqrt(va + vb);
  const boost::math::students_t distribution(w.degreesOfFreedom);
  w.pValue = 2.0 * boost::math::cdf(boost::math::complement(distribution, std::abs(t)));
  return w;
}

std::vector<double> holmAdjusted(const std::vector<double>& pValues) {
  const std::size_t m = pValues.size();
  std::vector<std::size_t> order(m);
  for (std::size_t i = 0; i < m; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return pValues[a] < pValues[b]; });
  std::vector<double> adjusted(m);
  double running = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - k) * pValues[order[k]]));
    adjusted[order[k]] = running;
  }
  return adjusted;
}

std::string supportedOrder(std::vector<RankedName> cells, const std::function<bool(const std::string&, const std::string&)>& differ) {
  std::stable_sort(cells.begin(), cells.end(), [](const RankedName& a, const RankedName& b) { return a.mean < b.mean; });
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) out += differ(cells[i - 1].name, cells[i].name) ? " < " : " ≈ ";
    out += cells[i].name;
  }
  return out;
}

std::string orderVerdict(const std::vector<std::string>& claimed, const std::function<bool(const std::string&, const std::string&)>& better) {
  for (std::size_t i = 0; i < claimed.size(); ++i)
    for (std::size_t j = i + 1; j < claimed.size(); ++j)
      if (better(claimed[j], claimed[i])) return "contradicted";
  for (std::size_t i = 0; i + 1 < claimed.size(); ++i)
    if (!better(claimed[i], claimed[i + 1])) return "not resolved";
  return "reproduced";
}

}  // namespace autowpt::stats
