// ATOM planning speed and memory (issue: ATOM, item 8).
//
//   bench_atom_speed [--runs R] [--threads T] [--model FILE] [--designers atom,pn,gnn,gpn]
//                    [--sizes 100,500,1000,2000] [--device cpu|cuda]
//   bench_atom_speed --scale N [--runs R] [--threads T] [--model FILE] [--device cpu|cuda]
//
// --scale N: only greedy at N IoTDs (the target: N = 10 000 within 10 s and 1 GB), the encoding
// and the whole decode timed apart, and the peak memory of this process.
// Random weights, d = 128, L = 3, 8 heads, FF 512. Greedy batch 1 for N = 100, 500, 1000, 2000;
// sampling 128 for N = 500; batched greedy throughput for N = 100 at batch 64; then greedy
// N = 100 and 500 for each designer (its default attention, random weights); peak memory.
// Medians of R runs after one warm-up.

#include <sys/resource.h>
#include <fmt/format.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>

#include "BenchOptions.h"
#include "generate/Generator.h"
#include "neural/Device.h"
#include "neural/decoding/Decoding.h"
#include "neural/ModelFile.h"
#include "neural/Memory.h"

using namespace autowpt;
using namespace autowpt::neural;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <typename F>
double timeMs(F&& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

Scenario paper(std::size_t n, std::uint64_t seed) {
  auto settings = generate::paperPreset();
  settings.n = n;
  return generate::generateScenario(settings, seed);
}

/// --scale N: one instance of N, its encode and its whole greedy plan, with the peak memory.
void scaleRun(Policy& model, std::size_t scale, int runs, torch::Device device) {
  const Scenario s = paper(scale, 1);
  const ProblemData p(s);
  std::vector<const ProblemData*> one{&p};
  std::vector<double> encodeMs, planMs;
  std::size_t uavs = 0;
  for (int r = 0; r < std::max(1, runs); ++r) {
    encodeMs.push_back(timeMs([&] { model->encode(makeBatch(one, model->config(), device)); }));
    Plan plan;
    planMs.push_back(timeMs([&] { plan = decodeBest(model, p, parseDecode("greedy"), device); }));
    uavs = plan.routes.size();
  }
  fmt::print("greedy N={}: encode {:.0f} ms, whole plan {:.0f} ms (medians of {}), {} UAVs, peak resident memory {:.0f} MB\n",
             scale, median(encodeMs), median(planMs), encodeMs.size(), uavs, peakRssMb());
}

/// Greedy at each size, batch 1 (the first run warms up).
void greedyRows(Policy& model, const std::vector<std::size_t>& sizes, int runs, torch::Device device) {
  for (std::size_t n : sizes) {
    const Scenario s = paper(n, 1);
    const ProblemData p(s);
    std::vector<double> ms;
    std::size_t steps = 0;
    for (int r = 0; r <= runs; ++r) {
      Plan plan;
      const double t = timeMs([&] { plan = decodeBest(model, p, parseDecode("greedy"), device); });
      if (r > 0) ms.push_back(t);
      steps = n + plan.routes.size();
    }
    fmt::print("{:<34} {:>12.1f} {:>10}\n", fmt::format("greedy N={} batch 1", n), median(ms), steps);
  }
}

/// sample:128 at N = 500.
void sampleRow(Policy& model, int runs, torch::Device device) {
  const Scenario s = paper(500, 1);
  const ProblemData p(s);
  std::vector<double> ms;
  for (int r = 0; r <= std::max(1, runs / 2); ++r) {
    const double t = timeMs([&] { decodeBest(model, p, parseDecode("sample:128"), device); });
    if (r > 0) ms.push_back(t);
  }
  fmt::print("{:<34} {:>12.1f}\n", "sample:128 N=500", median(ms));
}

/// Greedy over a batch of 64 instances of N = 100 by the batched step loop.
void batchRow(Policy& model, int runs, torch::Device device) {
  std::vector<Scenario> scenarios;
  for (std::uint64_t k = 0; k < 64; ++k) scenarios.push_back(paper(100, 100 + k));
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  for (const auto& q : problems) pointers.push_back(&q);
  std::vector<double> ms;
  for (int r = 0; r <= runs; ++r) {
    const double t = timeMs([&] {
      const InstanceBatch batch = makeBatch(pointers, model->config(), device);
      rollout(model, batch, model->encode(batch), nullptr);
    });
    if (r > 0) ms.push_back(t);
  }
  fmt::print("{:<34} {:>12.1f}   ({:.0f} instances/s)\n", "greedy N=100 batch 64", median(ms), 64000.0 / median(ms));
}

/// One row per designer and size: the same decode through the one policy interface.
void designerRows(const std::string& designers, int runs, torch::Device device) {
  for (std::size_t start = 0; start < designers.size();) {
    const std::size_t comma = std::min(designers.find(',', start), designers.size());
    ModelConfig config;
    config.designer = designerByName(designers.substr(start, comma - start), "--designers", "");
    if (config.pointerDecoder()) config.attention = Attention::Additive;
    start = comma + 1;
    torch::manual_seed(1);
    Policy policy = makePolicy(config);
    policy->to(device);
    policy->eval();
    for (std::size_t n : {std::size_t{100}, std::size_t{500}}) {
      const Scenario s = paper(n, 1);
      const ProblemData p(s);
      std::vector<double> ms;
      for (int r = 0; r <= runs; ++r) {
        const double t = timeMs([&] { decodeBest(policy, p, parseDecode("greedy"), device); });
        if (r > 0) ms.push_back(t);
      }
      fmt::print("{:<34} {:>12.1f}\n", fmt::format("greedy N={} {} ({})", n, designerName(config.designer), attentionName(config.attention)),
                 median(ms));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string modelPath;
  int runs = 5, threads = 1;
  std::vector<std::size_t> sizes = {100, 500, 1000, 2000};
  std::string designers = "atom,pn,gnn,gpn";
  std::size_t scale = 0;
  torch::Device device = torch::kCPU;
  bench::BenchOptions commandLine;
  commandLine.option("--runs", runs)
      .option("--threads", threads)
      .option("--model", modelPath)
      .option("--designers", designers)
      .option("--scale", scale)
      .action("--device", [&](const std::string& v) { device = deviceByName(v); })
      .action("--sizes", [&](const std::string& v) { sizes = bench::parseList(v, &bench::parseCount); });
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  torch::set_num_threads(threads);
  keepFreedMemoryWarm();
  torch::manual_seed(1);
  // Random weights of the default config, or a model file (its config: e.g. the local term).
  Policy model = modelPath.empty() ? makePolicy(ModelConfig{}) : loadModel(modelPath, device);
  model->to(device);
  model->eval();
  torch::NoGradGuard noGrad;

  if (scale > 0) {
    scaleRun(model, scale, runs, device);
    return 0;
  }
  fmt::print("{:<34} {:>12} {:>10}   ({})\n", "case", "median (ms)", "steps", device.str());
  greedyRows(model, sizes, runs, device);
  sampleRow(model, runs, device);
  batchRow(model, runs, device);
  designerRows(designers, runs, device);
  fmt::print("peak resident memory: {:.0f} MB\n", peakRssMb());
  return 0;
}
