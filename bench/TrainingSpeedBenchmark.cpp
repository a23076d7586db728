// Training throughput: instances per second of the TENMA training loop (sampling rollout,
// greedy baseline rollout, critic, Adam) for N = 50 at batch 128 and N = 100 at batch 64.
//
//   bench_training_speed [--threads T] [--batches K]
//
// SPEC §3 model (d = 128, L = 3, 8 heads, FF 512). Prints the median over K batches after one
// warm-up batch. Compare with the PyTorch Attention Model figures in ../shared/bench/README.md.

#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "neural/training/Trainer.h"

using namespace autowpt::neural;

int main(int argc, char** argv) {
  int threads = 1, batches = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--threads")) threads = std::stoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--batches")) batches = std::stoi(argv[i + 1]);
  }
  torch::set_num_threads(threads);
  fmt::print("{:>5} {:>6} {:>8} {:>14} {:>16}\n", "N", "batch", "threads", "s per batch", "instances/s");
  for (auto [n, batch] : {std::pair{50, 128}, std::pair{100, 64}}) {
    TrainingConfig config;
    config.trainer = "tenma";
    config.minN = config.maxN = n;
    config.batchSize = batch;
    config.poolSize = batch;  // one batch per "epoch"
    config.epochs = batches + 1;
    config.validationSize = 1;
    config.validationN = 5;  // keeps validation out of the timing
    const auto dir = std::filesystem::temp_directory_path() / fmt::format("autowpt-bench-train-{}", n);
    std::filesystem::remove_all(dir);
    Trainer trainer(config, dir.string(), torch::kCPU, false);
    std::ostringstream quiet;
    std::vector<double> seconds;
    for (int k = 0; k <= batches; ++k) {
      const auto start = std::chrono::steady_clock::now();
      trainer.run(quiet, 1);
      if (k > 0) seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(seconds.begin(), seconds.end());
    const double median = seconds[seconds.size() / 2];
    fmt::print("{:>5} {:>6} {:>8} {:>14.3f} {:>16.1f}\n", n, batch, threads, median, batch / median);
    std::filesystem::remove_all(dir);
  }
  return 0;
}
