// Training throughput: instances per second of the TENMA training loop (sampling rollout,
// greedy baseline rollout, critic, Adam) for N = 50 at batch 128 and N = 100 at batch 64.
//
//   bench_training_speed [--threads T] [--batches K] [--world-size W] [--sizes 50:128,100:64] [--device cpu|cuda]
//
// --sizes: the cases as N:batch; --device: where the one rank trains (cuda: the GPU).
//
// docs/model.md model (d = 128, L = 3, 8 heads, FF 512). Prints the median over K batches after one
// warm-up batch. Compare with the PyTorch Attention Model figures in docs/benchmarks.md.
// --world-size W: W processes (this one forks the others) train data-parallel over Gloo on the
// loopback, each on its shard of the same global batch; the figure is the global batch's
// instances per second, with the all-reduce's share of a step (rank 0's time in the gradient
// and figure all-reduces, waiting for the slower rank included).

#include <fmt/format.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>

#include "SizeBatchList.h"
#include "neural/Device.h"
#include "neural/training/Distributed.h"
#include "neural/training/Trainer.h"

using namespace autowpt::neural;

namespace {

using Clock = std::chrono::steady_clock;

/// Forwards to the group and adds up the time spent in all-reduces.
class TimedCommunicator : public Communicator {
 public:
  explicit TimedCommunicator(Communicator& inner) : inner_(inner) {}
  int rank() const override { return inner_.rank(); }
  int worldSize() const override { return inner_.worldSize(); }
  void allReduceSum(std::vector<torch::Tensor>& tensors) override {
    const auto start = Clock::now();
    inner_.allReduceSum(tensors);
    seconds += std::chrono::duration<double>(Clock::now() - start).count();
  }
  std::string shareFromRankZero(const std::string& bytes, const std::string& key) override { return inner_.shareFromRankZero(bytes, key); }
  void barrier() override { inner_.barrier(); }
  double seconds = 0.0;

 private:
  Communicator& inner_;
};


}  // namespace

int main(int argc, char** argv) {
  int threads = 1, batches = 5, world = 1;
  std::vector<std::pair<int, int>> cases = {{50, 128}, {100, 64}};
  torch::Device device = torch::kCPU;
  autowpt::bench::BenchOptions commandLine;
  commandLine.action("--device", [&](const std::string& v) { device = deviceByName(v); })
      .action("--sizes", [&](const std::string& v) { cases = autowpt::bench::parseSizeBatchList(v); })
      .option("--threads", threads)
      .option("--batches", batches)
      .option("--world-size", world);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  // The other ranks are forks of this process, made before LibTorch starts any thread.
  DistributedOptions group;
  group.worldSize = world;
  group.masterAddress = "127.0.0.1";
  group.masterPort = freeLoopbackPort();
  std::vector<pid_t> children;
  for (int r = 1; r < world; ++r) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      group.rank = r;
      children.clear();
      break;
    }
    children.push_back(pid);
  }
  const bool leader = group.rank == 0;
  torch::set_num_threads(threads);
  const std::unique_ptr<Communicator> ranks = connectRanks(group, device);
  TimedCommunicator timed(*ranks);
  if (leader)
    fmt::print("{:>5} {:>6} {:>6} {:>8} {:>14} {:>16} {:>16}   ({})\n", "N", "batch", "ranks", "threads", "s per batch", "instances/s",
               "all-reduce share", device.str());
  for (auto [n, batch] : cases) {
    TrainingConfig config;
    config.trainer = "tenma";
    config.minN = config.maxN = n;
    config.batchSize = batch;
    config.poolSize = batch;  // one batch per "epoch"
    config.epochs = batches + 1;
    config.validationSize = 1;
    config.validationN = 5;  // keeps validation out of the timing
    const auto dir = std::filesystem::temp_directory_path() / fmt::format("autowpt-bench-train-{}-{}", n, ::getpid());
    if (leader) std::filesystem::remove_all(dir);
    Trainer trainer(config, dir.string(), device, false, &timed);
    std::ostringstream quiet;
    std::vector<double> seconds, shares;
    for (int k = 0; k <= batches; ++k) {
      timed.seconds = 0.0;
      const auto start = Clock::now();
      trainer.run(quiet, 1);
      const double took = std::chrono::duration<double>(Clock::now() - start).count();
      if (k > 0) seconds.push_back(took), shares.push_back(timed.seconds / took);
    }
    std::sort(seconds.begin(), seconds.end());
    std::sort(shares.begin(), shares.end());
    const double median = seconds[seconds.size() / 2];
    if (leader)
      fmt::print("{:>5} {:>6} {:>6} {:>8} {:>14.3f} {:>16.1f} {:>15.1f}%\n", n, batch, world, threads, median, batch / median,
                 100.0 * shares[shares.size() / 2]);
    ranks->barrier();
    if (leader) std::filesystem::remove_all(dir);
  }
  int status = 0;
  for (pid_t pid : children) {
    int s = 0;
    ::waitpid(pid, &s, 0);
    if (!WIFEXITED(s) || WEXITSTATUS(s) != 0) status = 1;
  }
  return status;
}
