// `plan` as a user runs it without options: the auto portfolio within its time limit, no
// LibTorch unless a neural solver is named, --time-limit for every solver, and Ctrl-C or
// SIGTERM during the search answered with the best verified plan so far.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/RunCli.h"

using namespace autowpt::testing;
using json = nlohmann::json;

namespace {

std::string generated(const ScratchDir& dir, int n, int seed) {
  const std::string file = dir.file("s" + std::to_string(n) + "-" + std::to_string(seed) + ".json");
  EXPECT_EQ(runCli({"generate", "--n", std::to_string(n), "--seed", std::to_string(seed), "-o", file}).exitCode, 0);
  return file;
}

}  // namespace

TEST(DefaultPipeline, PlanWithoutOptionsIsAutoWithinItsLimitAndVerified) {
  const ScratchDir dir;
  const std::string scenario = generated(dir, 100, 21), planFile = dir.file("p.json");
  const CliResult r = runCli({"plan", scenario, "-o", planFile});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("of a 0.25 s limit"), std::string::npos) << r.out;
  EXPECT_EQ(runCli({"verify", scenario, planFile}).exitCode, 0);
  const json plan = json::parse(slurp(planFile));
  EXPECT_EQ(plan["solver"].get<std::string>().rfind("auto:", 0), 0u) << plan["solver"];
  EXPECT_EQ(plan["time_limit_s"], 0.25);
  EXPECT_FALSE(plan.contains("interrupted"));
  // The same seed and iteration count: the same plan (no clock in it).
  const CliResult a = runCli({"plan", scenario, "--improve-iterations", "200", "--seed", "4"});
  const CliResult b = runCli({"plan", scenario, "--improve-iterations", "200", "--seed", "4"});
  ASSERT_EQ(a.exitCode, 0) << a.err;
  EXPECT_EQ(json::parse(a.out)["routes"], json::parse(b.out)["routes"]);
  EXPECT_FALSE(json::parse(a.out).contains("time_limit_s"));
}

TEST(DefaultPipeline, TheDefaultNeverLoadsTheNeuralPlugin) {
  // The binary alone in a folder: no plugin and no model beside it. The default plans; a neural
  // solver would have to load the plugin (or the model) and cannot.
  const ScratchDir dir;
  std::filesystem::create_directories(dir.file("alone"));
  std::filesystem::copy_file(AUTOWPT_BINARY, dir.file("alone/autowpt"));
  const std::string scenario = generated(dir, 60, 5);
  const std::string alone = shellQuote(dir.file("alone/autowpt")) + " plan " + shellQuote(scenario) + " -o " +
                            shellQuote(dir.file("p.json")) + " > /dev/null 2> " + shellQuote(dir.file("err"));
  ASSERT_EQ(std::system(alone.c_str()), 0) << slurp(dir.file("err"));
  EXPECT_EQ(runCli({"verify", scenario, dir.file("p.json")}).exitCode, 0);
  // And the dynamic loader never opened it (LD_DEBUG lists every library a process loads).
  const std::string traced = "LD_DEBUG=libs " + shellQuote(AUTOWPT_BINARY) + " plan " + shellQuote(scenario) + " -o /dev/null > /dev/null 2> " +
                             shellQuote(dir.file("libs"));
  ASSERT_EQ(std::system(traced.c_str()), 0);
  const std::string libs = slurp(dir.file("libs"));
  EXPECT_NE(libs.find("calling init"), std::string::npos) << "LD_DEBUG printed nothing";
  EXPECT_EQ(libs.find("libautowpt_neural_plugin"), std::string::npos);
  EXPECT_EQ(libs.find("libtorch"), std::string::npos);
#ifdef AUTOWPT_HAVE_TORCH
  const std::string neural = shellQuote(dir.file("alone/autowpt")) + " plan " + shellQuote(scenario) + " --solver atom -o /dev/null 2> /dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(neural.c_str())), 2);  // the control: a neural solver does need them
#endif
}

TEST(DefaultPipeline, TimeLimitAppliesToEverySolverAndBadValuesAreRefused) {
  const ScratchDir dir;
  const std::string scenario = generated(dir, 200, 8);
  for (const char* solver : {"auto", "nearest", "savings"}) {
    const CliResult r = runCli({"plan", scenario, "--solver", solver, "--time-limit", "0.3", "--threads", "1"});
    ASSERT_EQ(r.exitCode, 0) << solver << ": " << r.err;
    const json plan = json::parse(r.out);
    EXPECT_EQ(plan["time_limit_s"], 0.3) << solver;
    // A generous factor, not a timing: the limit bounds the search, and a construction that
    // alone takes longer (savings under a sanitizer) runs to its end, so the bound is the
    // limit plus that construction's own time, measured here, each ×10.
    double construction = 0.0;
    if (std::string(solver) != "auto") {
      const CliResult alone = runCli({"plan", scenario, "--solver", solver, "--threads", "1"});
      ASSERT_EQ(alone.exitCode, 0) << alone.err;
      construction = json::parse(alone.out)["compute_ms"].get<double>();
    }
    EXPECT_LT(plan["compute_ms"].get<double>(), 10.0 * (300.0 + construction)) << solver;
  }
  for (const char* bad : {"0", "-1", "nan", "inf", "1e9", "x"}) {
    const CliResult r = runCli({"plan", scenario, "--time-limit", bad});
    EXPECT_EQ(r.exitCode, 2) << bad;
    EXPECT_NE(r.err.find("--time-limit"), std::string::npos) << bad << ": " << r.err;
  }
  const CliResult improve = runCli({"plan", scenario, "--improve", "2"});
  EXPECT_EQ(improve.exitCode, 2);
  EXPECT_NE(improve.err.find("--time-limit"), std::string::npos) << improve.err;
}

TEST(DefaultPipeline, SigtermDuringTheSearchWritesTheBestVerifiedPlanSoFar) {
  const ScratchDir dir;
  const std::string scenario = generated(dir, 800, 2), planFile = dir.file("p.json");
  // A minute of search, stopped after about a second and a half.
  const std::string command = "( " + shellQuote(AUTOWPT_BINARY) + " plan " + shellQuote(scenario) + " --time-limit 60 --threads 1 -o " +
                              shellQuote(planFile) + " > " + shellQuote(dir.file("out")) + " 2>&1 & pid=$!; sleep 1.5; kill -TERM $pid; wait $pid )";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << slurp(dir.file("out"));
  EXPECT_NE(slurp(dir.file("out")).find("interrupted: this is the best plan found so far, verified"), std::string::npos)
      << slurp(dir.file("out"));
  ASSERT_EQ(runCli({"verify", scenario, planFile}).exitCode, 0);
  const json plan = json::parse(slurp(planFile));
  EXPECT_EQ(plan["interrupted"], true);
  EXPECT_LT(plan["compute_ms"].get<double>(), 50'000.0);  // it stopped, long before its minute
}
