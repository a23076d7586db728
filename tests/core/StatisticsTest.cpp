// The experiment tables' statistics: the paired t-test's p-value, Holm's adjustment
// and orders that never state a tie as an order, against hand-computed values.

#include <gtest/gtest.h>

#include <map>

#include "stats/Statistics.h"

namespace autowpt::stats {
namespace {

TEST(Statistics, ThePairedTestsPValueMatchesTheTDistribution) {
  // Differences 1…5: t = 3 / (1.5811 / √5) = 4.2426 with 4 degrees of freedom, p = 0.013236
  // (the tail integrated numerically); differences 0.5, −0.2, 0.1, 0.4, 0.3, −0.1: t = 1.4556,
  // 5 degrees of freedom, p = 0.20528.
  EXPECT_NEAR(pairedComparison({1, 2, 3, 4, 5}, {0, 0, 0, 0, 0}).pValue, 0.013236, 1e-5);
  EXPECT_NEAR(pairedComparison({1.5, 0.8, 1.1, 1.4, 1.3, 0.9}, {1, 1, 1, 1, 1, 1}).pValue, 0.20528, 1e-4);
  EXPECT_EQ(pairedComparison({2, 3, 4}, {2, 3, 4}).pValue, 1.0);  // identical plans: no evidence at all
  EXPECT_EQ(pairedComparison({3, 4, 5}, {2, 3, 4}).pValue, 0.0);  // always exactly 1 J better
  EXPECT_EQ(pairedComparison({3}, {2}).pValue, 1.0);
}

TEST(Statistics, WelchsTestMatchesAHandComputation) {
  // a = 1 … 4, b = 2, 4, … 10: t = −2.2514, Welch–Satterthwaite df 5.5208, two-sided p 0.06913
  // (the t density integrated numerically, independently of boost).
  const stats::Welch w = stats::welchComparison({1, 2, 3, 4}, {2, 4, 6, 8, 10});
  EXPECT_DOUBLE_EQ(w.meanDifference, -3.5);
  EXPECT_NEAR(w.degreesOfFreedom, 5.520788, 1e-5);
  EXPECT_NEAR(w.pValue, 0.069134, 2e-5);
  // Three seeds a side can be told apart only when they separate clearly.
  EXPECT_LT(stats::welchComparison({100, 101, 102}, {110, 111, 112}).pValue, 0.01);
  EXPECT_GT(stats::welchComparison({100, 110, 120}, {105, 115, 125}).pValue, 0.5);
  EXPECT_EQ(stats::welchComparison({100}, {110, 111}).pValue, 1.0);  // one seed: nothing to test
  EXPECT_EQ(stats::welchComparison({5, 5}, {5, 5}).pValue, 1.0);
}

TEST(Statistics, HolmAdjustsStepDownAndKeepsTheOrder) {
  // Sorted 0.005, 0.01, 0.03, 0.04 → ×4, ×3, ×2, ×1 = 0.02, 0.03, 0.06, 0.04 → monotone 0.02,
  // 0.03, 0.06, 0.06, returned in the given order.
  const std::vector<double> adjusted = holmAdjusted({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(adjusted.size(), 4u);
  EXPECT_NEAR(adjusted[0], 0.03, 1e-12);
  EXPECT_NEAR(adjusted[1], 0.06, 1e-12);
  EXPECT_NEAR(adjusted[2], 0.06, 1e-12);
  EXPECT_NEAR(adjusted[3], 0.02, 1e-12);
  EXPECT_EQ(holmAdjusted({0.6, 0.9}), (std::vector<double>{1.0, 1.0}));  // capped at 1
  // The attention table's headline wins (p = 0.030 and 0.028) in a family of 11 do not survive.
  std::vector<double> family(11, 0.5);
  family[0] = 0.030;
  family[1] = 0.028;
  const std::vector<double> attention = holmAdjusted(family);
  EXPECT_GT(attention[0], 0.05);
  EXPECT_GT(attention[1], 0.05);
  EXPECT_TRUE(holmAdjusted({}).empty());
}

TEST(Statistics, AnOrderIsStatedOnlyWhereTheCellsDifferAndATieIsNeverAnOrder) {
  const std::vector<RankedName> cells = {{"luong", 70.0}, {"msa", 60.0}, {"area", 60.5}};
  // msa and area do not differ; luong differs from both.
  const auto differ = [](const std::string& a, const std::string& b) { return a == "luong" || b == "luong"; };
  EXPECT_EQ(supportedOrder(cells, differ), "msa ≈ area < luong");
  EXPECT_EQ(supportedOrder(cells, [](const std::string&, const std::string&) { return false; }), "msa ≈ area ≈ luong");
  // Identical plans (equal means): a tie, whatever the names' alphabetical order.
  EXPECT_EQ(supportedOrder({{"msa", 5.0}, {"area", 5.0}}, [](const std::string&, const std::string&) { return false; }), "msa ≈ area");

  // Verdicts on the claim msa < area < luong.
  const std::vector<std::string> claim = {"msa", "area", "luong"};
  auto by = [](std::map<std::pair<std::string, std::string>, bool> significant) {
    return [significant](const std::string& a, const std::string& b) {
      const auto it = significant.find({a, b});
      return it != significant.end() && it->second;
    };
  };
  EXPECT_EQ(orderVerdict(claim, by({{{"msa", "area"}, true}, {{"area", "luong"}, true}})), "reproduced");
  EXPECT_EQ(orderVerdict(claim, by({{{"area", "luong"}, true}})), "not resolved");  // msa ≈ area
  EXPECT_EQ(orderVerdict(claim, by({{{"msa", "area"}, true}, {{"area", "luong"}, true}, {{"luong", "msa"}, true}})), "contradicted");
  EXPECT_EQ(orderVerdict(claim, by({{{"luong", "area"}, true}})), "contradicted");
}

}  // namespace
}  // namespace autowpt::stats
