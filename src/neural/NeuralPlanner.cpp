#include "neural/NeuralPlanner.h"

#include <torch/torch.h>

#include <chrono>

#include "io/FileText.h"
#include "neural/Decoding.h"
#include "neural/Memory.h"
#include "neural/ModelFile.h"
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

}  // namespace autowpt::neural
