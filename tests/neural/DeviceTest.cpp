// The neural path on an accelerator: decoding, replay and every trainer on the device
// that AUTOWPT_TEST_DEVICE names (cuda), each compared with the CPU. scripts/cuda-check.sh runs
// them on a GPU machine against a CUDA LibTorch (and with cpu in its CPU half, which checks the
// tests themselves); without that variable (CI, make test) every test here is skipped.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>

#include "generate/Generator.h"
#include "io/FileText.h"
#include "io/ScenarioLoader.h"
#include "neural/Device.h"
#include "neural/ModelFile.h"
#include "neural/decoding/Decoding.h"
#include "neural/training/Trainer.h"
#include "system/Plan.h"
#include "system/Verifier.h"

namespace autowpt::neural {
namespace {

/// The device under test, or nullopt when none is named (the tests then skip).
std::optional<torch::Device> deviceUnderTest() {
  const char* name = std::getenv("AUTOWPT_TEST_DEVICE");
  if (!name || std::string(name).empty()) return std::nullopt;
  return deviceByName(name);  // an unavailable device fails the test, loudly
}

#define DEVICE_OR_SKIP(device)                                                  \
  const std::optional<torch::Device> maybeDevice = deviceUnderTest();           \
  if (!maybeDevice) GTEST_SKIP() << "AUTOWPT_TEST_DEVICE names no device";      \
  const torch::Device device = *maybeDevice

Scenario paper(std::size_t n, std::uint64_t seed, bool tight = false) {
  auto settings = generate::paperPreset();
  settings.n = n;
  if (tight) settings.uav.batteryMah = 1200.0;  // several routes: the battery mask decides
  return generate::generateScenario(settings, seed);
}

/// The same random weights twice: one policy stays on the CPU, the other goes to `device`.
std::pair<Policy, Policy> twins(const ModelConfig& config, torch::Device device) {
  torch::manual_seed(17);
  Policy cpu = makePolicy(config);
  torch::manual_seed(17);
  Policy there = makePolicy(config);
  there->to(device);
  cpu->eval();
  there->eval();
  return {cpu, there};
}

std::vector<ModelConfig> designers() {
  std::vector<ModelConfig> out;
  for (Designer d : {Designer::Atom, Designer::PointerNetwork, Designer::Gnn, Designer::GraphPointerNetwork}) {
    ModelConfig c;
    c.designer = d;
    if (c.pointerDecoder()) c.attention = Attention::Additive;
    c.embeddingDim = 32;
    c.heads = 4;
    c.feedForwardDim = 64;
    c.layers = 2;
    out.push_back(c);
  }
  out.push_back(out.front());
  out.back().localTerm = LocalTerm::Log;  // the shipped model's decoder
  out.back().localK = 8;
  out.back().localWeight = 2.0;
  out.back().returns = ReturnRule::Implied;
  return out;
}

TEST(OnTheDevice, GreedyPlansEqualTheCpusOnTheEvaluationSetsN100Instances) {
  DEVICE_OR_SKIP(device);
  Policy cpu = loadModel(AUTOWPT_SOURCE_DIR "/models/atom-paper/model.pt", torch::kCPU);
  Policy there = loadModel(AUTOWPT_SOURCE_DIR "/models/atom-paper/model.pt", device);
  int compared = 0;
  for (const auto& entry : std::filesystem::directory_iterator(AUTOWPT_SOURCE_DIR "/bench/eval-set/scenarios")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("paper-n100-", 0) != 0) continue;
    const Scenario s = io::loadScenario(entry.path().string());
    const ProblemData p(s);
    const Plan onCpu = decodeBest(cpu, p, parseDecode("greedy"), torch::kCPU);
    const Plan onDevice = decodeBest(there, p, parseDecode("greedy"), device);
    EXPECT_EQ(onDevice.routes, onCpu.routes) << name;  // the same IoTDs in the same order
    EXPECT_TRUE(verifyPlan(s, onDevice).ok()) << name;
    EXPECT_NEAR(evaluatePlan(p, onDevice).totalEnergyJ, evaluatePlan(p, onCpu).totalEnergyJ, 1e-6) << name;
    ++compared;
  }
  EXPECT_GE(compared, 25);
}

TEST(OnTheDevice, EveryDesignerDecodesAsOnTheCpuAndSamplesFeasiblePlans) {
  DEVICE_OR_SKIP(device);
  for (const ModelConfig& config : designers()) {
    auto [cpu, there] = twins(config, device);
    torch::NoGradGuard noGrad;
    for (std::uint64_t k = 0; k < 3; ++k) {
      const Scenario s = paper(20 + 30 * k, 60 + k, k == 1);
      const ProblemData p(s);
      const std::string label = designerName(config.designer) + " instance " + std::to_string(k);
      const InstanceBatch onCpu = makeBatch({&p}, config, torch::kCPU), onDevice = makeBatch({&p}, config, device);
      const Plan a = rollout(cpu, onCpu, cpu->encode(onCpu), nullptr).plans[0];
      const Plan b = rollout(there, onDevice, there->encode(onDevice), nullptr).plans[0];
      EXPECT_EQ(b.routes, a.routes) << label;
      Rng rng(k);
      const Plan sampled = rollout(there, onDevice, there->encode(onDevice), &rng).plans[0];
      EXPECT_TRUE(verifyPlan(s, sampled).ok()) << label;
      EXPECT_TRUE(verifyPlan(s, decodeBest(there, p, parseDecode("aug:4"), device)).ok()) << label;
    }
  }
}

TEST(OnTheDevice, ReplayGivesTheCpusLogProbabilitiesAndFiniteGradients) {
  DEVICE_OR_SKIP(device);
  for (const ModelConfig& config : designers()) {
    auto [cpu, there] = twins(config, device);
    cpu->train();
    there->train();
    const Scenario s1 = paper(25, 3, true), s2 = paper(40, 4);
    const ProblemData p1(s1), p2(s2);
    const InstanceBatch onCpu = makeBatch({&p1, &p2}, config, torch::kCPU), onDevice = makeBatch({&p1, &p2}, config, device);
    Rng rng(5);
    const Rollout recorded = rollout(cpu, onCpu, cpu->encode(onCpu), &rng, /*record=*/true);
    DecodeRecord moved = recorded.record;
    for (torch::Tensor* t : {&moved.current, &moved.storage, &moved.battery, &moved.mask, &moved.action, &moved.active}) *t = t->to(device);
    const Replay a = replay(cpu, onCpu, cpu->encode(onCpu), recorded.record);
    const Replay b = replay(there, onDevice, there->encode(onDevice), moved);
    EXPECT_TRUE(torch::allclose(b.logProbability.to(torch::kCPU), a.logProbability, 1e-3, 1e-4)) << designerName(config.designer);
    b.logProbability.sum().backward();
    for (const auto& named : there->named_parameters()) {
      if (named.value().grad().defined()) {
        EXPECT_TRUE(torch::isfinite(named.value().grad()).all().item<bool>()) << named.key();
      }
    }
  }
}

TEST(OnTheDevice, EveryTrainerRunsOnTheDeviceAndItsModelPlansOnTheCpu) {
  DEVICE_OR_SKIP(device);
  const auto dir = std::filesystem::temp_directory_path() / ("autowpt-device-train-" + std::to_string(::getpid()));
  for (const std::string trainer : {"reinforce", "ac", "a2c", "tenma", "pomo", "imitation"}) {
    std::filesystem::remove_all(dir);
    TrainingConfig config = readTrainingConfig(io::readTextFile(AUTOWPT_SOURCE_DIR "/configs/smoke.json"), "smoke.json");
    config.trainer = trainer;
    if (trainer == "pomo") config.starts = 3;
    if (trainer == "imitation") config.labelPool = config.poolSize, config.teacherIterations = 5;
    Trainer t(config, dir.string(), device, false);
    std::ostringstream progress;
    t.run(progress, 2);
    EXPECT_EQ(t.epochsDone(), 2) << trainer;
    EXPECT_EQ(progress.str().find("non-finite"), std::string::npos) << trainer << ": " << progress.str();
    Policy trained = loadModel((dir / "model.pt").string(), torch::kCPU);
    const Scenario s = paper(30, 9);
    EXPECT_TRUE(verifyPlan(s, decodeBest(trained, ProblemData(s), parseDecode("greedy"), torch::kCPU)).ok()) << trainer;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace autowpt::neural
