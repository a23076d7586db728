#include "neural/NeuralPlanner.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "generate/Generator.h"
#include "heuristics/SolverRegistry.h"
#include "planning/Pipeline.h"
#include "os/FileLock.h"
#include "io/FileText.h"
#include "neural/decoding/Decoding.h"
#include "neural/Device.h"
#include "neural/Memory.h"
#include "neural/ModelFile.h"
#include "neural/training/Distributed.h"
#include "neural/training/Imitation.h"
#include "neural/training/Trainer.h"

#include <fmt/format.h>
#include <iostream>
#include "system/InputError.h"

namespace autowpt::neural {


planning::PreparedSolver prepareModelPlanner(const std::string& solver, const planning::SolveOptions& options) {
  keepFreedMemoryWarm();
  const DecodeOptions decode = parseDecode(options.decode);
  const torch::Device device = deviceByName(options.device);
  useComputeThreads(options.threads);
  Policy model = loadModel(options.model, device);
  const std::string designer = designerName(model->config().designer);
  if (designer != solver)
    throw InputError("--model", "", options.model,
                     fmt::format("is a {} model: --solver {} needs a {} model (or pass --solver {})", designer, solver, solver, designer));
  // The model's weights are only read while decoding, so calls on several threads may share it.
  return [model, decode, device, solver, path = options.model](const ProblemData& problem, std::uint64_t seed,
                                                               const std::atomic<bool>* stop) {
    DecodeOptions seeded = decode;
    seeded.seed = seed;
    seeded.stop = stop;
    const auto start = std::chrono::steady_clock::now();
    Policy policy = model;  // a handle to the shared module
    Plan plan = decodeBest(policy, problem, seeded, device);
    plan.computeMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    plan.solver = solver;
    plan.model = path;
    return plan;
  };
}

std::string writeInitialModel(const std::string& configPath, std::uint64_t seed, const std::string& output) {
  const ModelConfig config = configPath.empty() ? ModelConfig{} : readModelConfig(io::readTextFile(configPath), configPath);
  torch::manual_seed(seed);
  Policy model = makePolicy(config);
  saveModel(model, output);
  return designerName(config.designer);
}

void reconfigureModelFile(const std::string& input, const std::vector<std::string>& assignments, const std::string& output) {
  std::vector<std::string> changeable;
  for (const planning::ChangeableModelKey& k : planning::kChangeableModelKeys) changeable.push_back(k.key);
  std::map<std::string, std::string> given;
  for (const std::string& a : assignments) {
    const std::string key = a.substr(0, a.find('='));
    if (std::find(changeable.begin(), changeable.end(), key) == changeable.end())
      throw InputError("model set", key, a,
                       fmt::format("cannot be changed in a trained model (changeable: {})", fmt::join(changeable, ", ")));
    const auto [previous, fresh] = given.emplace(key, a);
    if (!fresh) throw InputError("model set", key, a, fmt::format("is given twice (also \"{}\"): give each key once", previous->second));
  }
  torch::NoGradGuard noGrad;
  Policy source = loadModel(input, torch::kCPU);
  const ModelConfig config = withAssignments(source->config(), assignments, "model set");
  Policy target = makePolicy(config);
  const auto from = source->named_parameters();
  const bool weightGiven = std::any_of(assignments.begin(), assignments.end(),
                                       [](const std::string& a) { return a.rfind("local_weight=", 0) == 0; });
  for (auto& p : target->named_parameters()) {
    const torch::Tensor* old = from.find(p.key());
    if (old && !(p.key() == "decoder.local_weight" && weightGiven)) p.value().copy_(*old);
  }
  saveModel(target, output);
}

void averageModelFiles(const std::vector<std::string>& inputs, const std::string& output) {
  if (inputs.size() < 2) throw InputError("model average", "", std::to_string(inputs.size()), "needs at least two model files");
  torch::NoGradGuard noGrad;
  Policy mean = loadModel(inputs.front(), torch::kCPU);
  auto sum = mean->named_parameters();
  for (std::size_t k = 1; k < inputs.size(); ++k) {
    Policy model = loadModel(inputs[k], torch::kCPU);
    if (!(model->config() == mean->config()))
      throw InputError(inputs[k], "autowpt.config", "", fmt::format("differs from the model config of {}", inputs.front()));
    const auto weights = model->named_parameters();
    for (auto& p : sum) p.value().add_(*weights.find(p.key()));
  }
  for (auto& p : sum) p.value().div_(static_cast<double>(inputs.size()));
  saveModel(mean, output);
}

namespace {

/// The files a training run leaves in its folder (docs/training.md); any of them means "a run is here".
const std::vector<std::string> kRunFiles = {"checkpoint.pt", "log.csv", "model.pt", "best.pt", "config.json",
                                            "validation.png"};

bool holdsRun(const std::string& outDir) {
  for (const std::string& name : kRunFiles) {
    std::error_code ec;
    if (std::filesystem::exists(outDir + "/" + name, ec)) return true;
  }
  return false;
}

/// The first line in which two configs' JSON differ, for the error message.
std::string firstDifference(const TrainingConfig& a, const TrainingConfig& b) {
  std::istringstream left(writeTrainingConfig(a)), right(writeTrainingConfig(b));
  std::string l, r;
  while (std::getline(left, l)) {
    if (!std::getline(right, r)) return l;
    if (l != r) {
      auto trim = [](std::string s) { return s.erase(0, s.find_first_not_of(' ')); };
      return fmt::format("{} (the run has {})", trim(l), trim(r));
    }
  }
  return "";
}

}  // namespace

void trainModel(const TrainOptions& options) {
  const torch::Device device = deviceByName(options.device);
  useComputeThreads(options.threads);
  if (options.resume && options.force) throw InputError("--force", "", "", "cannot be combined with --resume");
  DistributedOptions group;
  if (options.worldSize > 0) group.worldSize = options.worldSize;
  if (options.rank >= 0) group.rank = options.rank;
  group.backend = options.backend;
  group.timeoutSeconds = options.distTimeoutSeconds;
  group = resolveDistributed(group, options.worldSize > 0, options.rank >= 0, options.master);
  const bool leader = group.rank == 0;
  TrainingConfig config;
  if (!options.resume || !options.configPath.empty())
    config = readTrainingConfig(io::readTextFile(options.configPath), options.configPath);
  if (options.epochs > 0) config.epochs = options.epochs;
  if (options.labelsOnly) {
    if (config.trainer != "imitation")
      throw InputError(options.configPath, "trainer", config.trainer, "has no labels: --labels-only needs the imitation trainer");
    std::filesystem::create_directories(options.outDir);
    const RunLabels run = loadRunLabels(config, options.outDir, std::cout, options.labelJobs);
    const std::string from = config.labelSources.empty() ? labelsFile(config, options.outDir) : fmt::format("{} label sources", config.labelSources.size());
    std::cout << fmt::format("{}: {} teacher labels ({} held out)", from, run.labels.size(), run.labels.size() - run.trainable) << std::endl;
    return;
  }
  // The run folder is rank 0's: only it locks, checks and clears it. The lock is held until
  // the process ends: a second process training in the folder would interleave its log.
  std::optional<os::FileLock> lock;
  if (leader) {
    std::error_code ec;
    std::filesystem::create_directories(options.outDir, ec);
    if (ec) throw InputError(options.outDir, "", "", "cannot be created: " + ec.message());
    lock.emplace(options.outDir + "/.autowpt.lock", options.outDir);
  }
  if (leader && !options.resume && holdsRun(options.outDir)) {
    if (!options.force)
      throw InputError(options.outDir, "", "",
                       "holds a training run: pass --resume to continue it, or --force to start a new one there");
    for (const std::string& name : kRunFiles) std::filesystem::remove(options.outDir + "/" + name);
  }
  if (leader && options.resume && !options.configPath.empty()) {
    // A resumed run keeps its own config; a different one given now is a mistake, not a wish.
    TrainingConfig stored = storedTrainingConfig(options.outDir);
    stored.epochs = config.epochs;
    if (writeTrainingConfig(stored) != writeTrainingConfig(config))
      throw InputError(options.configPath, "", "",
                       fmt::format("differs from the config of the run in {}: {}; --resume continues that run as it "
                                   "was configured (only --epochs N may extend it)",
                                   options.outDir, firstDifference(config, stored)));
  }
  const std::unique_ptr<Communicator> ranks = connectRanks(group, device);
  // Rank 0 speaks for the run; the others are silent unless they fail.
  std::ostream silent(nullptr);
  std::ostream& out = leader ? std::cout : silent;
  if (group.worldSize > 1) out << fmt::format("{} ranks met at {}:{}\n", group.worldSize, group.masterAddress, group.masterPort) << std::flush;
  // A new run that is refused or fails before its first checkpoint (a label file another
  // process is building, a bad init_model, …) leaves nothing behind: its config.json and
  // header-only log.csv would make the folder look like a run that --resume cannot continue.
  struct ForgetUnstartedRun {
    std::string folder;
    bool armed;
    ~ForgetUnstartedRun() {
      std::error_code ec;
      if (!armed || std::uncaught_exceptions() == 0 || std::filesystem::exists(folder + "/checkpoint.pt", ec)) return;
      for (const std::string& name : kRunFiles) std::filesystem::remove(folder + "/" + name, ec);
    }
  } forget{options.outDir, leader && !options.resume};
  Trainer trainer(config, options.outDir, device, options.resume, ranks.get());
  if (options.resume && options.epochs > 0) trainer.extendTo(options.epochs);
  if (options.resume) out << fmt::format("resuming after epoch {} of {}\n", trainer.epochsDone(), trainer.config().epochs);
  // The effective config, defaults filled in, so a partial config file says what it meant.
  std::string effective;
  for (const char c : writeTrainingConfig(trainer.config()))
    if (c == '\n')
      effective += ' ';
    else if (c != ' ' || (!effective.empty() && effective.back() != ' '))
      effective += c;
  out << "config: " << effective << std::endl;
  trainer.run(out);
  ranks->barrier();  // no rank leaves before rank 0 has written the last checkpoint
  out << fmt::format("done: {}/best.pt (best validation), {}/model.pt (last), {}/log.csv", options.outDir, options.outDir,
                     options.outDir)
      << std::endl;
}

void evaluateModelFile(const EvalOptions& options) {
  keepFreedMemoryWarm();
  const torch::Device device = deviceByName(options.device);
  useComputeThreads(options.threads);
  if (options.n < 0 || options.instances < 1) throw InputError("--instances", "", std::to_string(options.instances), "must be at least 1");
  Policy model = loadModel(options.modelPath, device);
  planning::checkTimeLimit(options.timeLimitSeconds);
  const EvaluationSummary s = evaluateModel(model, options.preset, options.n, options.instances, options.seed,
                                            parseDecode(options.decode), device, options.timeLimitSeconds);
  const std::string designer = designerName(model->config().designer);
  const std::string what = options.timeLimitSeconds ? fmt::format("{} + local search within {:g} s", options.decode, *options.timeLimitSeconds)
                                                    : options.decode;
  std::cout << fmt::format("{} instance{} of {} N={} ({}): min {:.1f} J, mean {:.1f} J, std {:.1f} J, {:.2f} UAVs, {:.1f} ms per instance\n",
                           s.instances, s.instances == 1 ? "" : "s", options.preset, options.n, what, s.minEnergyJ,
                           s.meanEnergyJ, s.stdEnergyJ, s.meanUavs, s.meanMs);
  if (!options.compare) return;
  // The same instances (seed, seed + 1, …) through the classical planners, for a yardstick.
  generate::GeneratorSettings settings = generate::presetByName(options.preset);
  settings.n = static_cast<std::size_t>(options.n);
  std::vector<std::string> solvers = {"nearest", "savings"};
  if (options.timeLimitSeconds) solvers.push_back("auto");
  for (const std::string& solver : solvers) {
    double energy = 0.0, uavs = 0.0, ms = 0.0;
    for (int k = 0; k < options.instances; ++k) {
      const Scenario scenario = generate::generateScenario(settings, options.seed + static_cast<std::uint64_t>(k));
      const ProblemData problem(scenario);
      const auto start = std::chrono::steady_clock::now();
      Plan plan;
      if (solver == "auto") {
        planning::PlanRequest request;
        request.timeLimitSeconds = options.timeLimitSeconds;
        request.options.seed = options.seed + static_cast<std::uint64_t>(k);
        request.options.threads = options.threads;
        plan = planning::planProblem(problem, request);
      } else {
        plan = heuristics::solveClassical(solver, problem, {});
      }
      ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      const PlanReport report = evaluatePlan(problem, plan);
      energy += report.totalEnergyJ;
      uavs += report.uavCount;
    }
    const double count = options.instances, mean = energy / count;
    std::cout << fmt::format("  {} on the same instances: mean {:.1f} J, {:.2f} UAVs, {:.1f} ms per instance; {} is {:+.2f} % against it\n",
                             solver, mean, uavs / count, ms / count, designer, 100.0 * (s.meanEnergyJ / mean - 1.0));
  }
}

}  // namespace autowpt::neural
