#include "neural/NeuralPlanner.h"

#include <torch/torch.h>

#include <chrono>

#include "io/FileText.h"
#include "neural/Decoding.h"
#include "neural/Memory.h"
#include "neural/ModelFile.h"
#include "neural/training/Trainer.h"

#include <fmt/format.h>
#include <iostream>
#include "system/InputError.h"

namespace autowpt::neural {

namespace {
torch::Device deviceFor(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (name == "cuda") {
    if (!torch::cuda::is_available()) throw InputError("--device", "", name, "is not available (no CUDA device or a CPU-only LibTorch)");
    return torch::kCUDA;
  }
  throw InputError("--device", "", name, "must be cpu or cuda");
}
}  // namespace

Plan planWithAtom(const ProblemData& problem, const AtomPlanOptions& options) {
  keepFreedMemoryWarm();
  const DecodeOptions decode = parseDecode(options.decode);
  const torch::Device device = deviceFor(options.device);
  if (options.threads > 0) torch::set_num_threads(options.threads);
  AtomModel model = loadModel(options.modelPath, device);
  DecodeOptions seeded = decode;
  seeded.seed = options.seed;
  const auto start = std::chrono::steady_clock::now();
  Plan plan = decodeBest(model, problem, seeded, device);
  plan.computeMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  plan.solver = "atom";
  plan.model = options.modelPath;
  return plan;
}

void writeInitialModel(const std::string& configPath, std::uint64_t seed, const std::string& output) {
  const ModelConfig config = configPath.empty() ? ModelConfig{} : readModelConfig(io::readTextFile(configPath), configPath);
  torch::manual_seed(seed);
  AtomModel model(config);
  saveModel(model, output);
}

void averageModelFiles(const std::vector<std::string>& inputs, const std::string& output) {
  if (inputs.size() < 2) throw InputError("model average", "", std::to_string(inputs.size()), "needs at least two model files");
  torch::NoGradGuard noGrad;
  AtomModel mean = loadModel(inputs.front(), torch::kCPU);
  auto sum = mean->named_parameters();
  for (std::size_t k = 1; k < inputs.size(); ++k) {
    AtomModel model = loadModel(inputs[k], torch::kCPU);
    if (!(model->config() == mean->config()))
      throw InputError(inputs[k], "autowpt.config", "", fmt::format("differs from the model config of {}", inputs.front()));
    const auto weights = model->named_parameters();
    for (auto& p : sum) p.value().add_(*weights.find(p.key()));
  }
  for (auto& p : sum) p.value().div_(static_cast<double>(inputs.size()));
  saveModel(mean, output);
}

void trainModel(const TrainOptions& options) {
  const torch::Device device = deviceFor(options.device);
  if (options.threads > 0) torch::set_num_threads(options.threads);
  TrainingConfig config;
  if (!options.resume || !options.configPath.empty())
    config = readTrainingConfig(io::readTextFile(options.configPath), options.configPath);
  Trainer trainer(config, options.outDir, device, options.resume);
  if (options.resume) std::cout << fmt::format("resuming after epoch {} of {}\n", trainer.epochsDone(), trainer.config().epochs);
  trainer.run(std::cout);
  std::cout << fmt::format("done: {}/best.pt (best validation), {}/model.pt (last), {}/log.csv\n", options.outDir,
                           options.outDir, options.outDir);
}

void evaluateModelFile(const EvalOptions& options) {
  keepFreedMemoryWarm();
  const torch::Device device = deviceFor(options.device);
  if (options.threads > 0) torch::set_num_threads(options.threads);
  if (options.n < 0 || options.instances < 1) throw InputError("--instances", "", std::to_string(options.instances), "must be at least 1");
  AtomModel model = loadModel(options.modelPath, device);
  const EvaluationSummary s = evaluateModel(model, options.preset, options.n, options.instances, options.seed,
                                            parseDecode(options.decode), device);
  std::cout << fmt::format("{} instances of {} N={} ({}): min {:.1f} J, mean {:.1f} J, std {:.1f} J, {:.2f} UAVs, {:.1f} ms per instance\n",
                           s.instances, options.preset, options.n, options.decode, s.minEnergyJ, s.meanEnergyJ, s.stdEnergyJ,
                           s.meanUavs, s.meanMs);
}

}  // namespace autowpt::neural
