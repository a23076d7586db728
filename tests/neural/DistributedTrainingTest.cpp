// Data-parallel training on the loopback: ranks in threads of this process for the
// weights, ranks as `autowpt train` processes for kill -9, resume and a rank that never comes.

#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <thread>

#include "cli/RunCli.h"
#include "io/FileText.h"
#include "neural/ModelFile.h"
#include "neural/training/Distributed.h"
#include "neural/training/Trainer.h"

extern char** environ;

namespace autowpt::neural {
namespace {

using testing::ScratchDir;
using Clock = std::chrono::steady_clock;


TrainingConfig smoke() { return readTrainingConfig(io::readTextFile(AUTOWPT_SOURCE_DIR "/configs/smoke.json"), "smoke.json"); }

std::vector<torch::Tensor> weightsOf(Policy& model) {
  std::vector<torch::Tensor> out;
  for (const auto& p : model->parameters()) out.push_back(p.detach().clone());
  return out;
}

/// The gradients the last optimiser step used (left in place after it: clipped, and summed
/// over the ranks), zeros where a weight had none.
std::vector<torch::Tensor> gradientsOf(Policy& model) {
  std::vector<torch::Tensor> out;
  for (const auto& p : model->parameters()) out.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
  return out;
}

double largestMagnitude(const std::vector<torch::Tensor>& a) {
  double m = 0.0;
  for (const auto& t : a) m = std::max(m, t.abs().max().item<double>());
  return m;
}

/// Largest |a − b| over all weights.
double largestDifference(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).abs().max().item<double>());
  return worst;
}

TEST(DistributedTraining, TwoRanksHoldIdenticalWeightsEqualToOneProcessOnTheSameGlobalBatch) {
  for (const std::string trainer : {"tenma", "reinforce"}) {
    TrainingConfig config = smoke();
    config.trainer = trainer;
    config.poolSize = config.batchSize = 8;  // one step: one global batch of 8 instances
    config.epochs = 1;
    const ScratchDir dir;

    // One process.
    Trainer alone(config, dir.file("alone"), torch::kCPU, false);
    std::ostringstream quiet;
    alone.run(quiet);

    // Two ranks: they meet in two threads, then train side by side.
    DistributedOptions group;
    group.worldSize = 2;
    group.masterAddress = "127.0.0.1";
    group.masterPort = freeLoopbackPort();
    group.timeoutSeconds = 60;
    std::unique_ptr<Communicator> ranks[2];
    std::thread meet[2];
    for (int r = 0; r < 2; ++r)
      meet[r] = std::thread([&, r] {
        DistributedOptions mine = group;
        mine.rank = r;
        ranks[r] = connectRanks(mine, torch::kCPU);
      });
    for (auto& t : meet) t.join();
    // Built one after the other: initialisation draws from torch's global generator.
    std::unique_ptr<Trainer> trainers[2];
    for (int r = 0; r < 2; ++r) trainers[r] = std::make_unique<Trainer>(config, dir.file("pair"), torch::kCPU, false, ranks[r].get());
    std::thread train[2];
    std::ostringstream progress[2];
    for (int r = 0; r < 2; ++r) train[r] = std::thread([&, r] { trainers[r]->run(progress[r]); });
    for (auto& t : train) t.join();

    const auto weights0 = weightsOf(trainers[0]->model()), weights1 = weightsOf(trainers[1]->model()), single = weightsOf(alone.model());
    EXPECT_EQ(largestDifference(weights0, weights1), 0.0) << trainer << ": the ranks' weights must be bit for bit the same";
    // The same global gradient, to float round-off (the ranks sum two half-batch means) …
    const auto gradient = gradientsOf(trainers[0]->model()), singleGradient = gradientsOf(alone.model());
    EXPECT_GT(largestMagnitude(singleGradient), 0.0);
    EXPECT_LT(largestDifference(gradient, singleGradient), 1e-5 * largestMagnitude(singleGradient)) << trainer;
    // … and so the same step. Adam's first step is ±lr wherever |g| ≫ ε, so round-off in a
    // gradient near ε moves a weight by a small part of lr: the bound is a tenth of lr.
    EXPECT_LT(largestDifference(weights0, single), 0.1 * config.actorLr) << trainer << ": two ranks must take the step one process takes";
    // The step moved the weights: the comparison is not between untouched initial weights.
    Trainer untouched(config, dir.file("untouched"), torch::kCPU, false);
    EXPECT_GT(largestDifference(weightsOf(untouched.model()), single), 1e-5) << trainer;
    // Only rank 0 writes the run's files, and its log is the one process's.
    EXPECT_TRUE(std::filesystem::exists(dir.file("pair") + "/checkpoint.pt"));
    EXPECT_EQ(progress[1].str(), "") << "rank 1 prints nothing";
  }
}

/// `autowpt train …` started in the background, its output to `log`.
pid_t startTrain(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> argv{AUTOWPT_BINARY, "train"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> pointers;
  for (auto& a : argv) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, pointers.data(), environ) != 0) throw std::runtime_error("spawn failed");
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

/// The exit code of `pid`, waiting at most `seconds` (then it is killed and −1 returned).
int waitFor(pid_t pid, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (Clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int logRows(const std::string& dir) {
  if (!std::filesystem::exists(dir + "/log.csv")) return -1;
  const std::string text = io::readTextFile(dir + "/log.csv");
  return static_cast<int>(std::count(text.begin(), text.end(), '\n')) - 1;
}

std::vector<std::string> rankArgs(const std::string& config, const std::string& out, int rank, int port) {
  return {"--config", config, "--out", out, "--threads", "1", "--world-size", "2", "--rank", std::to_string(rank),
          "--master", "127.0.0.1:" + std::to_string(port), "--dist-timeout", "60"};
}

struct RankPids {
  pid_t zero, one;
};

/// Starts a two-process `train` of dir/config.json into `out` on a fresh port: rank 1 first,
/// then rank 0, each logging to dir/NAME-RANK.log, with `extra` arguments after the others.
RankPids startTwoRanks(const ScratchDir& dir, const std::string& name, const std::string& out, const std::vector<std::string>& extra = {}) {
  const int port = freeLoopbackPort();
  auto args = [&](int rank) {
    std::vector<std::string> a = rankArgs(dir.file("config.json"), out, rank, port);
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const pid_t one = startTrain(args(1), dir.file(name + "-1.log"));
  const pid_t zero = startTrain(args(0), dir.file(name + "-0.log"));
  return {zero, one};
}

/// Both ranks exit 0 (rank 0 within `seconds`, rank 1 within a minute after it).
void expectBothFinish(const ScratchDir& dir, const std::string& name, RankPids pids, int seconds) {
  ASSERT_EQ(waitFor(pids.zero, seconds), 0) << io::readTextFile(dir.file(name + "-0.log"));
  ASSERT_EQ(waitFor(pids.one, 60), 0) << io::readTextFile(dir.file(name + "-1.log"));
}

TEST(DistributedTraining, AKilledRankStopsTheOtherAndResumingBothGivesTheUninterruptedRun) {
  const ScratchDir dir;
  TrainingConfig config = smoke();
  config.minN = 10, config.maxN = 20, config.poolSize = 256, config.batchSize = 8, config.epochs = 2;  // epochs of a second or so
  io::writeTextFile(dir.file("config.json"), writeTrainingConfig(config));

  // Uninterrupted.
  ASSERT_NO_FATAL_FAILURE(expectBothFinish(dir, "whole", startTwoRanks(dir, "whole", dir.file("whole")), 300));
  // Rank 1 killed in epoch 2: rank 0 must stop on its own, with exit code 3 and a message.
  {
    const auto [zero, one] = startTwoRanks(dir, "cut", dir.file("cut"));
    const auto deadline = Clock::now() + std::chrono::seconds(300);
    while (logRows(dir.file("cut")) < 1 && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ::kill(one, SIGKILL);
    EXPECT_EQ(waitFor(one, 60), 128 + SIGKILL);
    const auto killed = Clock::now();
    EXPECT_EQ(waitFor(zero, 120), 3) << io::readTextFile(dir.file("cut-0.log"));
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - killed).count(), 60.0) << "rank 0 must not wait out its timeout";
    EXPECT_NE(io::readTextFile(dir.file("cut-0.log")).find("restart every rank with --resume"), std::string::npos)
        << io::readTextFile(dir.file("cut-0.log"));
    ASSERT_EQ(logRows(dir.file("cut")), 1) << "the kill must land inside epoch 2 for this test to mean anything";
  }
  // Both restarted with --resume.
  {
    ASSERT_NO_FATAL_FAILURE(expectBothFinish(dir, "resume", startTwoRanks(dir, "resume", dir.file("cut"), {"--resume"}), 300));
    EXPECT_NE(io::readTextFile(dir.file("resume-0.log")).find("resuming after epoch 1 of 2"), std::string::npos);
  }
  Policy whole = loadModel(dir.file("whole") + "/model.pt", torch::kCPU), resumed = loadModel(dir.file("cut") + "/model.pt", torch::kCPU);
  EXPECT_EQ(largestDifference(weightsOf(whole), weightsOf(resumed)), 0.0);
  EXPECT_EQ(io::readTextFile(dir.file("whole") + "/log.csv").substr(0, 100), io::readTextFile(dir.file("cut") + "/log.csv").substr(0, 100));
}

TEST(DistributedTraining, TwoProcessesTakeTheStepOneProcessTakes) {
  // As above, with `autowpt train` processes: rank 0's model.pt after one global step against
  // one process's (each rank's weights are checked against the others' after every epoch).
  const ScratchDir dir;
  TrainingConfig config = smoke();
  config.poolSize = config.batchSize = 8, config.epochs = 1;
  io::writeTextFile(dir.file("config.json"), writeTrainingConfig(config));
  ASSERT_NO_FATAL_FAILURE(expectBothFinish(dir, "pair", startTwoRanks(dir, "pair", dir.file("pair")), 120));
  const pid_t alone = startTrain({"--config", dir.file("config.json"), "--out", dir.file("alone"), "--threads", "1"}, dir.file("alone.log"));
  ASSERT_EQ(waitFor(alone, 120), 0) << io::readTextFile(dir.file("alone.log"));
  Policy pair = loadModel(dir.file("pair") + "/model.pt", torch::kCPU), single = loadModel(dir.file("alone") + "/model.pt", torch::kCPU);
  torch::manual_seed(config.seed);  // the trainer's initial weights
  Policy initial = makePolicy(config.model);
  EXPECT_LT(largestDifference(weightsOf(pair), weightsOf(single)), 0.1 * config.actorLr);
  EXPECT_GT(largestDifference(weightsOf(initial), weightsOf(single)), 1e-5);  // the step moved the weights
}

TEST(DistributedTraining, ARankThatNeverArrivesFailsTheOthersWithExitCodeThreeBeforeTheTimeout) {
  const ScratchDir dir;
  std::vector<std::string> args = rankArgs(AUTOWPT_SOURCE_DIR "/configs/smoke.json", dir.file("run"), 0, freeLoopbackPort());
  args.back() = "3";  // --dist-timeout 3
  const auto start = Clock::now();
  const pid_t zero = startTrain(args, dir.file("rank0.log"));
  EXPECT_EQ(waitFor(zero, 60), 3) << io::readTextFile(dir.file("rank0.log"));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 30.0);
  const std::string log = io::readTextFile(dir.file("rank0.log"));
  EXPECT_NE(log.find("did not all meet at 127.0.0.1"), std::string::npos) << log;
}

TEST(DistributedTraining, BadGroupOptionsAreOneLineWithExitCodeTwo) {
  using testing::runCli;
  const std::string config = AUTOWPT_SOURCE_DIR "/configs/smoke.json";
  const ScratchDir dir;
  struct Case {
    std::vector<std::string> extra;
    std::string says;
  };
  for (const Case& c : std::vector<Case>{{{"--world-size", "2", "--rank", "2", "--master", "127.0.0.1:1234"}, "--rank"},
                                         {{"--world-size", "2", "--rank", "1"}, "--master"},
                                         {{"--world-size", "2", "--rank", "1", "--master", "127.0.0.1"}, "ADDR:PORT"},
                                         {{"--world-size", "2", "--rank", "1", "--master", "127.0.0.1:99999"}, "port"},
                                         {{"--backend", "nccl"}, "nccl"},
                                         {{"--backend", "mpi"}, "--backend"}}) {
    std::vector<std::string> args{"train", "--config", config, "--out", dir.file("run")};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << c.says << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

TEST(DistributedTraining, ShardsCoverTheBatchOnceInOrder) {
  for (int count : {1, 7, 8, 100})
    for (int world : {1, 2, 3, 8}) {
      int next = 0;
      for (int rank = 0; rank < world; ++rank) {
        const auto [first, last] = shardOf(count, rank, world);
        EXPECT_EQ(first, next);
        EXPECT_LE(last - first, count / world + 1);
        EXPECT_GE(last - first, count / world);
        next = last;
      }
      EXPECT_EQ(next, count);
    }
}

}  // namespace
}  // namespace autowpt::neural
