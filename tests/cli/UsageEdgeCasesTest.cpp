// Usage edge cases, each as a user runs it: the command
// line, real files, and the exit code and one line they got back.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "cli/RunCli.h"
#include "io/FileText.h"
#include "io/PlanJson.h"
#include "io/ScenarioJson.h"
#include "io/ScenarioLoader.h"
#include "system/Verifier.h"

namespace autowpt::testing {
namespace {

namespace fs = std::filesystem;

struct ShellResult {
  int exitCode = -1;
  std::string err;
};

/// Runs `command` under bash (pipefail) with stderr captured: for redirections runCli cannot
/// make (a full device, a closed stdout, a pipe that closes early).
ShellResult runShell(const std::string& command) {
  const ScratchDir scratch;
  const std::string line = "bash -o pipefail -c " + shellQuote(command) + " 2> " + shellQuote(scratch.file("err"));
  const int status = std::system(line.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(scratch.file("err"))};
}

const std::string kBinary = shellQuote(AUTOWPT_BINARY);

class UsageEdgeCasesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = dir_.file("s.json");
    ASSERT_EQ(runCli({"generate", "--n", "40", "--seed", "3", "-o", scenario_}).exitCode, 0);
  }
  ScratchDir dir_;
  std::string scenario_;
};

TEST_F(UsageEdgeCasesTest, AnOutputThatNamesTheInputOrAnotherOutputIsRefusedBeforePlanning) {
  const std::string before = slurp(scenario_);
  const std::string plan = dir_.file("p.json"), map = dir_.file("m.svg");
  fs::create_symlink(scenario_, dir_.file("link.json"));
  const std::vector<std::vector<std::string>> cases = {
      {"-o", scenario_},
      {"-o", dir_.file("link.json")},                   // the scenario through a link
      {"-o", dir_.file("./s.json")},                    // the same path spelled otherwise
      {"-o", plan, "--timeline", plan},
      {"-o", dir_.file("x.svg"), "--map", dir_.file("x.svg")},
      {"-o", "-", "--timeline", "-"},
      {"--timeline", "-"},                              // no -o: the plan goes to stdout as well
      {"-o", plan, "--map", map, "--geojson", map},
  };
  for (const auto& extra : cases) {
    std::vector<std::string> args = {"plan", scenario_, "--solver", "nearest"};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << extra[1] << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.err.find("same file") != std::string::npos || r.err.find("standard output") != std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
  EXPECT_EQ(slurp(scenario_), before);
  EXPECT_FALSE(fs::exists(plan));
  // /dev/null takes any number of outputs (the map too, whatever its extension), and distinct files are fine.
  EXPECT_EQ(runCli({"plan", scenario_, "--solver", "nearest", "-o", "/dev/null", "--timeline", "/dev/null"}).exitCode, 0);
  const CliResult discardedMap = runCli({"plan", scenario_, "--solver", "nearest", "-o", "/dev/null", "--map", "/dev/null"});
  EXPECT_EQ(discardedMap.exitCode, 0) << discardedMap.err;
  EXPECT_EQ(runCli({"plan", scenario_, "--solver", "nearest", "-o", plan, "--timeline", dir_.file("t.csv")}).exitCode, 0);
}

TEST_F(UsageEdgeCasesTest, GenerateTakesEachKeyOnceAndOneLimitOfN) {
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {"--n", "3", "--set", "n=5"},                          // which one?
           {"--set", "uav.speed_mps=5", "--set", "uav.speed_mps=6"},
           {"--set", "n=1000001"},                                // --n's limit holds for --set n= too
           {"--preset", "cvrp-x", "--set", "uav.storage_mb=5"}}) {  // settled by the class
    std::vector<std::string> args = {"generate", "-o", dir_.file("g.json")};
    args.insert(args.end(), bad.begin(), bad.end());
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << bad[1] << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_.file("g.json"))) << bad[1];
  }
}

TEST_F(UsageEdgeCasesTest, SeedsAreWholeNumbersInRangeOrExitCode2) {
  for (const char* seed : {"-1", "18446744073709551616", "100000000000000000000000", "1e23", "", "-18446744073709551615", "0x10", " 5"}) {
    for (const std::string command : {"generate", "plan"}) {
      std::vector<std::string> args = {command};
      if (command == "plan") args.insert(args.end(), {scenario_, "--solver", "nearest"});
      args.insert(args.end(), {"--seed", seed, "-o", dir_.file("out.json")});
      const CliResult r = runCli(args);
      EXPECT_EQ(r.exitCode, 2) << command << " --seed '" << seed << "': " << r.err;
      EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("whole number from 0 to 18446744073709551615"), std::string::npos) << r.err;
    }
  }
  const CliResult largest = runCli({"generate", "--n", "3", "--seed", "18446744073709551615", "-o", dir_.file("a.json")});
  EXPECT_EQ(largest.exitCode, 0) << largest.err;
}

TEST_F(UsageEdgeCasesTest, LostOutputIsAnErrorNotASuccess) {
  for (const std::string& command : std::vector<std::string>{"energy " + shellQuote(scenario_), "plan " + shellQuote(scenario_) + " --solver nearest",
                                                            "generate --n 5", "--version"}) {
    const ShellResult full = runShell(kBinary + " " + command + " > /dev/full");
    EXPECT_EQ(full.exitCode, 2) << command << ": " << full.err;
    EXPECT_NE(full.err.find("writing"), std::string::npos) << full.err;
    const ShellResult closed = runShell(kBinary + " " + command + " >&-");
    EXPECT_EQ(closed.exitCode, 2) << command << ": " << closed.err;
  }
}

TEST_F(UsageEdgeCasesTest, AClosedPipeLeavesNoTemporaryFile) {
  const std::string big = dir_.file("big.json");
  ASSERT_EQ(runCli({"generate", "--n", "3000", "-o", big}).exitCode, 0);
  // The timeline (hundreds of kB) goes to a pipe that closes after 10 bytes; the plan file's
  // temporary is already on disk by then.
  const ShellResult r = runShell(kBinary + " plan " + shellQuote(big) + " --solver nearest --timeline - -o " +
                                 shellQuote(dir_.file("p.json")) + " | head -c10 > /dev/null");
  EXPECT_EQ(r.exitCode, 2) << r.err;  // EPIPE, reported: not killed by SIGPIPE (141)
  for (const auto& entry : fs::directory_iterator(dir_.file("")))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  EXPECT_FALSE(fs::exists(dir_.file("p.json")));  // all outputs or none
}

TEST_F(UsageEdgeCasesTest, JsonFollowedByANulByteIsRefused) {
  std::string text = slurp(scenario_);
  text += std::string("\0{\"more\": 1}", 12);
  io::writeTextFile(dir_.file("nul.json"), text);
  const CliResult r = runCli({"energy", dir_.file("nul.json")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("NUL byte"), std::string::npos) << r.err;
}

TEST_F(UsageEdgeCasesTest, CvrplibConstraintsAutowptCannotHonourAreRefusedByName) {
  const std::string body =
      "TYPE : CVRP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\nCAPACITY : 10\n{}NODE_COORD_SECTION\n1 0 0\n2 5 5\n3 9 1\n"
      "DEMAND_SECTION\n1 0\n2 4\n3 5\nDEPOT_SECTION\n1\n-1\nEOF\n";
  for (const std::string field : {"DISTANCE : 10", "SERVICE_TIME : 2", "VEHICLES : 1"}) {
    const std::string file = dir_.file("c.vrp");
    std::string text = body;
    text.replace(text.find("{}"), 2, field + "\n");
    io::writeTextFile(file, text);
    const CliResult r = runCli({"plan", file, "--solver", "savings"});
    EXPECT_EQ(r.exitCode, 2) << field << ": " << r.err;
    EXPECT_NE(r.err.find(file + ": " + field.substr(0, field.find(' ')) + ": is not supported"), std::string::npos) << r.err;
  }
  std::string plain = body;
  plain.replace(plain.find("{}"), 2, "");
  io::writeTextFile(dir_.file("ok.vrp"), plain);
  EXPECT_EQ(runCli({"plan", dir_.file("ok.vrp"), "--solver", "savings", "-o", dir_.file("ok.json")}).exitCode, 0);
}

TEST_F(UsageEdgeCasesTest, VerifyTellsAWrongPlanFromAMalformedOne) {
  const std::string plan = dir_.file("p.json");
  ASSERT_EQ(runCli({"plan", scenario_, "--solver", "nearest", "-o", plan}).exitCode, 0);
  const std::string good = slurp(plan);
  auto variant = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    io::writeTextFile(dir_.file("v.json"), text);
    return runCli({"verify", scenario_, dir_.file("v.json")});
  };
  // Plans that read but are not this scenario's: rejected, exit 1, with the reason.
  const std::string marker = "\"iotds\": [\"";
  const std::size_t at = good.find(marker) + marker.size();
  const std::string firstId = good.substr(at, good.find('"', at) - at);
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"\"iotds\": [\"" + firstId + "\"", "\"iotds\": [\"nobody\""},                 // an IoTD it does not have
           {"\"id\": \"" + firstId + "\"", "\"id\": \"other\""},                        // a stop that is not its IoTD
           {"\"scenario\": \"", "\"scenario\": \"another-"}}) {                          // another scenario's plan
    const CliResult r = variant(from, to);
    EXPECT_EQ(r.exitCode, 1) << from << ": " << r.err;
    EXPECT_NE(r.err.find("rejected"), std::string::npos) << r.err;
  }
  // A negative compute time is malformed: exit 2.
  std::string minus = good;
  const std::size_t ms = minus.find("\"compute_ms\": ") + 14;
  minus.replace(ms, minus.find_first_of(",\n}", ms) - ms, "-5");
  io::writeTextFile(dir_.file("m.json"), minus);
  const CliResult r = runCli({"verify", scenario_, dir_.file("m.json")});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("compute_ms"), std::string::npos) << r.err;
}

TEST_F(UsageEdgeCasesTest, MessagesSayWhatIsWrong) {
  // --improve's optional value that is not a number, and a negative one.
  // (Alone, CLI11 hands the scenario to the positional and plans; followed by -o it says why not.)
  CliResult r = runCli({"plan", "--solver", "nearest", "--improve", scenario_, "-o", dir_.file("p.json")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find(scenario_ + " is not a number of seconds"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("not in range"), std::string::npos) << r.err;
  r = runCli({"plan", scenario_, "--solver", "nearest", "--improve", "-inf"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("-inf must be a number of seconds from 0 to 86400"), std::string::npos) << r.err;
  r = runCli({"plan", scenario_, "--solver", "nearest", "--improve-iterations", "-3"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.err.find("not expected"), std::string::npos) << r.err;
  // --origin in decimal degrees only.
  r = runCli({"plan", scenario_, "--solver", "nearest", "--qgc", dir_.file("q"), "--origin", "0x1C,112"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("not a decimal number"), std::string::npos) << r.err;
  // A progress setting that means nothing.
  const ShellResult bogus = runShell("AUTOWPT_PROGRESS=bogus " + kBinary + " energy " + shellQuote(scenario_) + " > /dev/null");
  EXPECT_EQ(bogus.exitCode, 2);
  EXPECT_NE(bogus.err.find("AUTOWPT_PROGRESS"), std::string::npos) << bogus.err;
  // --version.
  r = runCli({"--version"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_EQ(r.out.rfind("autowpt ", 0), 0u) << r.out;
  // More threads than cores: said, and capped.
  r = runCli({"plan", scenario_, "--solver", "nearest", "--threads", "256", "-o", dir_.file("t.json")});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.err.find("--threads 256: this machine has"), std::string::npos) << r.err;
}

TEST_F(UsageEdgeCasesTest, DashIsStandardInputForEveryInput) {
  const ShellResult energy = runShell(kBinary + " energy - < " + shellQuote(scenario_) + " > " + shellQuote(dir_.file("e.csv")));
  EXPECT_EQ(energy.exitCode, 0) << energy.err;
  EXPECT_EQ(slurp(dir_.file("e.csv")), runCli({"energy", scenario_}).out);
  const ShellResult plan = runShell(kBinary + " plan - --solver nearest -o " + shellQuote(dir_.file("p.json")) + " < " + shellQuote(scenario_));
  EXPECT_EQ(plan.exitCode, 0) << plan.err;
  const ShellResult verify = runShell(kBinary + " verify " + shellQuote(scenario_) + " - < " + shellQuote(dir_.file("p.json")));
  EXPECT_EQ(verify.exitCode, 0) << verify.err;
}

TEST_F(UsageEdgeCasesTest, AReadOnlyFileIsNotReplacedThroughAWritableFolder) {
  // The folder is world-writable, the file is mode 444: rename(2) alone would replace it.
  const std::string folder = dir_.file("shared");
  fs::create_directory(folder);
  ::chmod(folder.c_str(), 0777);
  const std::string file = folder + "/read-only.json";
  io::writeTextFile(file, "keep me\n");
  ::chmod(file.c_str(), 0444);
  // root may write any file; run as nobody there, as the user who found it did.
  std::string as;
  if (::geteuid() == 0) {
    if (std::system("command -v setpriv > /dev/null") != 0) GTEST_SKIP() << "setpriv is not installed";
    ::chmod(dir_.file("").c_str(), 0755);
    ::chmod(scenario_.c_str(), 0644);
    as = "setpriv --reuid=nobody --regid=nogroup --clear-groups ";
  }
  for (const std::string& command : std::vector<std::string>{"generate --n 5 -o " + shellQuote(file),
                                                            "plan " + shellQuote(scenario_) + " --solver nearest -o " + shellQuote(file)}) {
    const ShellResult r = runShell(as + kBinary + " " + command);
    EXPECT_EQ(r.exitCode, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("cannot be written"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(file), "keep me\n");
  }
}

TEST_F(UsageEdgeCasesTest, FilesAtTheLargestGeneratedSizeRoundTrip) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "a million IoTDs under AddressSanitizer takes minutes; the release build runs it";
#else
  // generate's largest --n, planned and read back by verify and energy: what autowpt writes it
  // reads (the plan is about 140 MB, the scenario about 70 MB).
  const std::string scenario = dir_.file("million.json"), plan = dir_.file("million-plan.json");
  CliResult r = runCli({"generate", "--n", "1000000", "-o", scenario});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  r = runCli({"plan", scenario, "--solver", "nearest", "-o", plan});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_GT(fs::file_size(plan), 100u << 20);
  r = runCli({"verify", scenario, plan});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  const ShellResult energy = runShell(kBinary + " energy " + shellQuote(scenario) + " | tail -n 1 > /dev/null");
  EXPECT_EQ(energy.exitCode, 0) << energy.err;
  // One more is refused up front, with the bound named.
  r = runCli({"generate", "--n", "1000001", "-o", dir_.file("more.json")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("1000000"), std::string::npos) << r.err;
#endif
}

TEST(FileReadLimits, RegularFilesMayExceedTheStreamBoundButStreamsMayNot) {
  // A 300 MB sparse regular file is read (its size is known); the same bytes from a pipe are not.
  const ScratchDir dir;
  const std::string file = dir.file("big.txt");
  {
    std::ofstream out(file);
    out.seekp((300u << 20) - 1);
    out.put('x');
  }
  EXPECT_EQ(io::readTextFile(file).size(), 300u << 20);
  const ShellResult piped = runShell("head -c 300000000 /dev/zero | " + kBinary + " energy -");
  EXPECT_EQ(piped.exitCode, 2);
  EXPECT_NE(piped.err.find("is larger than 268435456 bytes"), std::string::npos) << piped.err;
}

#ifdef AUTOWPT_HAVE_TORCH
TEST_F(UsageEdgeCasesTest, NeuralInputsAreCheckedWithOneLine) {
  // A clip that overflows the scores is refused when the model is made.
  io::writeTextFile(dir_.file("c.json"), R"({"tanh_clip": 1e99})");
  CliResult r = runCli({"model", "init", "--config", dir_.file("c.json"), "-o", dir_.file("m.pt")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("tanh_clip"), std::string::npos) << r.err;
  // A folder or a device as the model: said as such.
  r = runCli({"plan", scenario_, "--solver", "atom", "--model", dir_.file("")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
  r = runCli({"plan", scenario_, "--solver", "atom", "--model", "/dev/null"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  // eval of no IoTDs is refused rather than printing -nan.
  r = runCli({"eval", "--n", "0", "--compare"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  // A training config's overrides are reported as the config's, not as --set.
  io::writeTextFile(dir_.file("t.json"), R"({"trainer": "tenma", "overrides": ["uav.wings=3"]})");
  r = runCli({"train", "--config", dir_.file("t.json"), "--out", dir_.file("run")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find(dir_.file("t.json") + ": overrides[0]: uav.wings"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--set"), std::string::npos) << r.err;
}
#endif

}  // namespace
}  // namespace autowpt::testing
