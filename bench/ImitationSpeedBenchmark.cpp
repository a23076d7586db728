// Imitation throughput (the imitation campaign's): seconds per batch of one imitation step, and what
// each part of it costs, so that the campaign's label passes are spent where they teach.
//
//   bench_imitation_speed [--threads T] [--batches K] [--sizes 100:64,500:64] [--profile FILE]
//
// For each N:batch it builds `batch` teacher plans of paper-preset instances (a short local
// search: the plans' quality does not change the cost of a step), then times, median over K
// repeats after one warm-up, the step of the campaign's settings piece by piece:
//   canonical     the canonical tour's replay and backward (label_orders 1)
//   best of 4     the likeliest of 4 equivalent tours (their replay without gradients), then as above
//   + likeliest   the same with each tour starting where the first step rates highest (label_start)
// each with the square's symmetries, as the trainer draws them, and the campaign's model (docs/model.md
// with implied returns and the log local term, k = 50).
// --profile: one more `+ likeliest` step of the last size under LibTorch's profiler, written to
// FILE as a Chrome trace (chrome://tracing, or sum its events' durations by name).

#include <fmt/format.h>
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <deque>

#include "generate/Generator.h"
#include "SizeBatchList.h"
#include "neural/Memory.h"
#include "neural/policies/Policy.h"
#include "neural/training/Imitation.h"

using namespace autowpt;
using namespace autowpt::neural;

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 1, batches = 5;
  std::string profile;
  std::vector<std::pair<int, int>> cases = {{100, 64}, {500, 64}};
  bench::BenchOptions commandLine;
  commandLine.action("--sizes", [&](const std::string& v) { cases = bench::parseSizeBatchList(v); })
      .option("--threads", threads)
      .option("--batches", batches)
      .option("--profile", profile);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  torch::set_num_threads(threads);
  keepFreedMemoryWarm();  // as the trainer does
  torch::manual_seed(1);
  ModelConfig model;  // the campaign's (lab/campaign/mixed/stage.json)
  model.returns = ReturnRule::Implied;
  model.localTerm = LocalTerm::Log;
  model.localK = 50;
  model.localWeight = 4.0;
  Policy actor = makePolicy(model);
  actor->train();
  torch::optim::Adam adam(actor->parameters(), torch::optim::AdamOptions(1e-4));
  fmt::print("{:>5} {:>6} {:>8} {:>14} {:>14} {:>14} {:>16}\n", "N", "batch", "threads", "canonical s", "best of 4 s", "+ likeliest s",
             "labels/s (last)");
  for (auto [n, batch] : cases) {
    std::deque<Scenario> scenarios;  // each ProblemData keeps a pointer to its scenario
    std::vector<ProblemData> problems;
    std::vector<Label> labels;
    for (int b = 0; b < batch; ++b) {
      auto settings = generate::paperPreset();
      settings.n = n;
      const std::uint64_t seed = 5000 + static_cast<std::uint64_t>(b);
      problems.emplace_back(scenarios.emplace_back(generate::generateScenario(settings, seed)));
      labels.push_back(labelOf(problems.back(), teacherPlan(problems.back(), 5, seed), seed));
    }
    std::vector<const ProblemData*> pointers;
    std::vector<const Label*> labelPointers;
    for (const auto& p : problems) pointers.push_back(&p);
    for (const auto& l : labels) labelPointers.push_back(&l);
    std::vector<SquareTransform> views;
    for (int b = 0; b < batch; ++b) views.push_back(SquareTransform::fromIndex(b % 8));
    auto step = [&](int orders, bool likeliest) {
      const auto start = Clock::now();
      const TourLikelihood l = tourLikelihood(actor, pointers, labelPointers, orders, likeliest, false, views, torch::kCPU);
      const torch::Tensor loss = -l.teacher.sum() / std::max(1.0, l.teacherSteps);
      adam.zero_grad();
      loss.backward();
      adam.step();
      return std::chrono::duration<double>(Clock::now() - start).count();
    };
    std::vector<double> canonical, best4, likeliest;
    for (int k = 0; k <= batches; ++k) {
      const double a = step(1, false), b = step(4, false), c = step(4, true);
      if (k > 0) canonical.push_back(a), best4.push_back(b), likeliest.push_back(c);
    }
    const double last = median(likeliest);
    fmt::print("{:>5} {:>6} {:>8} {:>14.3f} {:>14.3f} {:>14.3f} {:>16.1f}\n", n, batch, threads, median(canonical), median(best4), last,
               batch / last);
    if (!profile.empty() && n == cases.back().first) {
      torch::autograd::profiler::RecordProfile guard(profile);
      step(4, true);
    }
  }
  return 0;
}
