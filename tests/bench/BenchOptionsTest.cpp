// The benchmarks' shared command-line reader: a figure must never be measured under settings
// other than the ones typed, so every mistake is refused with one line and exit code 2.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "BenchOptions.h"
#include "ImproverFlags.h"
#include "SizeBatchList.h"

using namespace autowpt;

namespace {

/// Parses `words` (after a program name) and returns the exit code; stderr in `error`.
int parse(const bench::BenchOptions& options, std::vector<std::string> words, std::string* error = nullptr) {
  words.insert(words.begin(), "/path/to/bench_x");
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  const int code = options.parse(static_cast<int>(argv.size()), argv.data());
  testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  if (error) *error = err;
  return code;
}

}  // namespace

TEST(BenchOptions, ValuesSwitchesAndFilesReachTheirTargets) {
  int runs = 5;
  double budget = 0.0;
  std::size_t n = 0;
  std::string model;
  bool ledger = false;
  std::vector<std::string> files;
  bench::BenchOptions options;
  options.option("--runs", runs).option("--budget", budget).option("--n", n).option("--model", model).flag("--ledger", ledger).files(files);
  EXPECT_EQ(parse(options, {"a.vrp", "--runs", "7", "--ledger", "--budget", "2.5", "--n", "500", "--model", "m.pt", "b.vrp"}), -1);
  EXPECT_EQ(runs, 7);
  EXPECT_DOUBLE_EQ(budget, 2.5);
  EXPECT_EQ(n, 500u);
  EXPECT_EQ(model, "m.pt");
  EXPECT_TRUE(ledger);
  EXPECT_EQ(files, (std::vector<std::string>{"a.vrp", "b.vrp"}));
}

TEST(BenchOptions, EveryMistakeIsOneLineNamingTheOptionAndExitCode2) {
  int runs = 5;
  std::size_t n = 3;
  bench::BenchOptions options;
  options.option("--runs", runs).option("--n", n);
  std::string error;
  EXPECT_EQ(parse(options, {"--runz", "7"}, &error), 2);  // a mistyped option is not ignored
  EXPECT_EQ(error, "bench_x: unknown option --runz (--help lists them)\n");
  EXPECT_EQ(parse(options, {"--runs", "10x"}, &error), 2);  // nor a value that parses only in part
  EXPECT_EQ(error, "bench_x: --runs: '10x' is not a whole number\n");
  EXPECT_EQ(parse(options, {"--n", "-4"}, &error), 2);
  EXPECT_NE(error.find("--n: '-4' is negative"), std::string::npos);
  EXPECT_EQ(parse(options, {"--runs"}, &error), 2);  // a trailing option without its value
  EXPECT_EQ(error, "bench_x: --runs needs a value\n");
  EXPECT_EQ(parse(options, {"stray.txt"}, &error), 2);  // words only where the bench takes files
  EXPECT_EQ(runs, 5);
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(parse(options, {"--help"}), 0);
  EXPECT_EQ(options.usage("bench_x").rfind("usage: bench_x [--runs VALUE] [--n VALUE]", 0), 0u);
}

TEST(BenchOptions, ListsImproverSettingsAndSizeBatchPairsAreReadWhole) {
  EXPECT_EQ(bench::parseList(std::string("1,2,5.5"), &bench::parseReal), (std::vector<double>{1, 2, 5.5}));
  EXPECT_THROW(bench::parseList(std::string("1,,2"), &bench::parseReal), std::invalid_argument);
  EXPECT_THROW(bench::parseReal("inf"), std::invalid_argument);
  EXPECT_EQ(bench::parseSizeBatchList("100:64,300:32"), (std::vector<std::pair<int, int>>{{100, 64}, {300, 32}}));
  EXPECT_THROW(bench::parseSizeBatchList("100:64,300"), std::invalid_argument);
  EXPECT_THROW(bench::parseSizeBatchList("100:0"), std::invalid_argument);

  search::ImproveOptions settings;
  bench::BenchOptions options;
  bench::addImproverOptions(options, settings);
  EXPECT_EQ(parse(options, {"--ruin", "strings", "--neighbours", "30", "--spread", "0.5"}), -1);
  EXPECT_EQ(settings.ruin, search::RuinKind::Strings);
  EXPECT_EQ(settings.neighbours, 30);
  EXPECT_DOUBLE_EQ(settings.spreadThreshold, 0.5);
  std::string error;
  EXPECT_EQ(parse(options, {"--ruin", "strngs"}, &error), 2);  // once read as "related", silently
  EXPECT_EQ(error, "bench_x: --ruin: 'strngs' is not related, strings or mixed\n");
  EXPECT_EQ(settings.ruin, search::RuinKind::Strings);
}
