// What autowpt does to the paths a user points it at: a regular file is replaced atomically
// (permissions kept, no temporary left), a symlink is written through, a FIFO or a device is
// written and stays what it was; every output is checked before planning and written all or
// nothing; inputs are bounded even when they cannot be seeked; a training folder that holds a
// run is not overwritten by accident.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "cli/RunCli.h"

namespace autowpt::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kSmall = AUTOWPT_TEST_DATA "/good/small.json";

std::size_t entriesIn(const std::string& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(OutputSafety, ARegularFileIsReplacedKeepingItsPermissionsAndNoTemporary) {
  const ScratchDir dir;
  const std::string out = dir.file("plan.json");
  std::ofstream(out) << "old content";
  fs::permissions(out, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  const CliResult r = runCli({"plan", kSmall, "--solver", "nearest", "-o", out});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NO_THROW(json::parse(slurp(out)));
  EXPECT_EQ(fs::status(out).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_EQ(entriesIn(dir.file("")), 1u);  // no plan.json.tmp or other leftovers
}

TEST(OutputSafety, ASymlinkIsWrittenThroughNotReplaced) {
  const ScratchDir dir;
  fs::create_directories(dir.file("elsewhere"));
  const std::string target = dir.file("elsewhere/real.json"), link = dir.file("link.json");
  std::ofstream(target) << "old";
  fs::create_symlink("elsewhere/real.json", link);  // relative, as users make them
  const CliResult r = runCli({"plan", kSmall, "--solver", "nearest", "-o", link});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_NO_THROW(json::parse(slurp(target)));
  // The temporary went beside the target, and is gone.
  EXPECT_EQ(entriesIn(dir.file("elsewhere")), 1u);
  // A dangling link gets its target created.
  const std::string dangling = dir.file("dangling.json");
  fs::create_symlink("elsewhere/new.json", dangling);
  ASSERT_EQ(runCli({"generate", "--n", "5", "-o", dangling}).exitCode, 0);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dangling)));
  EXPECT_TRUE(fs::is_regular_file(dir.file("elsewhere/new.json")));
}

TEST(OutputSafety, AFifoIsWrittenAndStaysAFifo) {
  const ScratchDir dir;
  const std::string fifo = dir.file("plan.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = slurp(fifo); });  // blocks until autowpt opens the write end
  const CliResult r = runCli({"plan", kSmall, "--solver", "nearest", "-o", fifo});
  reader.join();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
  const json plan = json::parse(received);
  EXPECT_EQ(plan["solver"], "nearest");
  EXPECT_EQ(entriesIn(dir.file("")), 1u);
}

TEST(OutputSafety, ADeviceIsWrittenAndStaysADevice) {
  const CliResult ok = runCli({"plan", kSmall, "--solver", "nearest", "-o", "/dev/null"});
  ASSERT_EQ(ok.exitCode, 0) << ok.err;
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_NE(ok.out.find("nearest: "), std::string::npos);  // the summary line, the plan went to /dev/null
}

TEST(OutputSafety, OutputsAreCheckedBeforePlanningAndWrittenAllOrNothing) {
  const ScratchDir dir;
  const std::string plan = dir.file("plan.json");
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"--map", "/nonexistent/m.png"}, "--map: cannot be written: directory /nonexistent does not exist (value /nonexistent/m.png)"},
      {{"--map", dir.file("map.jpg")}, "must end in .svg or .png"},
      {{"--map", dir.file("")}, "must end in .svg or .png"},
      {{"--geojson", "/nonexistent/r.geojson"}, "directory /nonexistent does not exist"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"plan", kSmall, "--solver", "nearest", "-o", plan};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << c.args.back() << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(plan)) << "-o was written although another output was bad";
    EXPECT_EQ(r.out, "");  // nothing printed as if it had worked
  }
  // A map to stdout's neighbour: with no -o the plan goes to stdout, and a bad map stops it too.
  const CliResult r = runCli({"plan", kSmall, "--solver", "nearest", "--map", dir.file("m.gif")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(r.out, "");
  // -o into a directory, or into a folder that does not exist.
  EXPECT_EQ(runCli({"plan", kSmall, "--solver", "nearest", "-o", dir.file("")}).exitCode, 2);
  EXPECT_EQ(runCli({"generate", "--n", "5", "-o", "/nonexistent/s.json"}).exitCode, 2);
  // All three good: all three written.
  const CliResult good = runCli({"plan", kSmall, "--solver", "nearest", "-o", plan, "--map", dir.file("m.png")});
  ASSERT_EQ(good.exitCode, 0) << good.err;
  EXPECT_TRUE(fs::is_regular_file(plan));
  EXPECT_EQ(slurp(dir.file("m.png")).substr(1, 3), "PNG");
}

TEST(BoundedInput, ANonSeekableEndlessInputIsRefusedAtTheLimit) {
  // /dev/zero has no size to seek to; bytes are counted as they are read.
  const CliResult r = runCli({"energy", "/dev/zero"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("/dev/zero: is larger than 268435456 bytes"), std::string::npos) << r.err;
  // The same through a pipe (process substitution is not portable: a FIFO fed by a writer).
  const ScratchDir dir;
  const std::string fifo = dir.file("in.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string small = slurp(kSmall);
  std::thread writer([&] { std::ofstream(fifo) << small; });
  const CliResult piped = runCli({"energy", fifo});
  writer.join();
  EXPECT_EQ(piped.exitCode, 0) << piped.err;  // a small file through a FIFO still reads
}

#ifdef AUTOWPT_HAVE_TORCH
TEST(TrainingFolder, ARunIsNotOverwrittenAndAResumeKeepsItsConfig) {
  const ScratchDir dir;
  const std::string config = AUTOWPT_SOURCE_DIR "/configs/smoke.json", out = dir.file("run");
  const CliResult first = runCli({"train", "--config", config, "--out", out, "--threads", "1"});
  ASSERT_EQ(first.exitCode, 0) << first.err;
  EXPECT_NE(first.out.find("config: {"), std::string::npos) << first.out;  // the effective config
  const std::string model = slurp(out + "/model.pt");

  // A fresh run into it: refused, the run untouched.
  const CliResult again = runCli({"train", "--config", config, "--out", out, "--threads", "1"});
  EXPECT_EQ(again.exitCode, 2);
  EXPECT_NE(again.err.find("holds a training run: pass --resume to continue it, or --force"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(out + "/model.pt"), model);

  // --resume with another config: refused, naming the difference.
  std::string other = slurp(config);
  other.replace(other.find("\"actor_lr\": 1e-3"), std::string("\"actor_lr\": 1e-3").size(), "\"actor_lr\": 5e-4");
  std::ofstream(dir.file("other.json")) << other;
  const CliResult mixed = runCli({"train", "--config", dir.file("other.json"), "--out", out, "--resume", "--threads", "1"});
  EXPECT_EQ(mixed.exitCode, 2);
  EXPECT_NE(mixed.err.find("differs from the config of the run"), std::string::npos) << mixed.err;
  EXPECT_NE(mixed.err.find("actor_lr"), std::string::npos) << mixed.err;
  // The same config with --resume is fine (nothing left to do), and --epochs extends the run.
  EXPECT_EQ(runCli({"train", "--config", config, "--out", out, "--resume", "--threads", "1"}).exitCode, 0);
  const CliResult extended = runCli({"train", "--out", out, "--resume", "--epochs", "3", "--threads", "1"});
  ASSERT_EQ(extended.exitCode, 0) << extended.err;
  EXPECT_NE(extended.out.find("resuming after epoch 2 of 3"), std::string::npos) << extended.out;
  EXPECT_NE(slurp(out + "/log.csv").find("\n3,"), std::string::npos);
  EXPECT_EQ(runCli({"train", "--out", out, "--resume", "--epochs", "1", "--threads", "1"}).exitCode, 2);

  // --force starts over: a two-epoch log again.
  const CliResult forced = runCli({"train", "--config", config, "--out", out, "--force", "--threads", "1"});
  ASSERT_EQ(forced.exitCode, 0) << forced.err;
  EXPECT_EQ(slurp(out + "/log.csv").find("\n3,"), std::string::npos);
  EXPECT_NE(slurp(out + "/log.csv").find("\n2,"), std::string::npos);
  EXPECT_EQ(runCli({"train", "--config", config, "--out", out, "--force", "--resume"}).exitCode, 2);
}
#endif

}  // namespace
}  // namespace autowpt::testing
