// Every designer × attention kind × pooling behind the one policy interface: plans
// are feasible on both decoding paths and identical between them, replay gives the step loop's
// log-probabilities, model files round-trip, and every trainer trains every designer.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "generate/Generator.h"
#include "io/FileText.h"
#include "io/ScenarioLoader.h"
#include "neural/ModelFile.h"
#include "neural/decoding/Decoding.h"
#include "neural/decoding/FastDecoder.h"
#include "neural/training/Baselines.h"
#include "neural/training/Trainer.h"
#include "planning/Solvers.h"
#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt::neural {
namespace {

struct Variant {
  Designer designer;
  Attention attention;
  Pooling pooling;
};

std::string nameOf(const Variant& v) {
  const char* pooling = v.pooling == Pooling::Mean ? "mean" : v.pooling == Pooling::Sum ? "sum" : "max";
  return designerName(v.designer) + "_" + attentionName(v.attention) + "_" + pooling;
}

ModelConfig configOf(const Variant& v) {
  ModelConfig c;
  c.designer = v.designer;
  c.attention = v.attention;
  c.pooling = v.pooling;
  c.embeddingDim = 16;
  if (c.pointerDecoder()) c.lstmHidden = 12;  // written only for the LSTM decoders
  c.layers = 2;
  c.heads = 2;
  c.glimpseHeads = v.attention == Attention::Msa ? 2 : 1;
  c.feedForwardDim = 32;
  return c;
}

std::vector<Variant> everyVariant() {
  std::vector<Variant> out;
  for (Designer d : {Designer::Atom, Designer::PointerNetwork, Designer::Gnn, Designer::GraphPointerNetwork})
    for (Attention a : {Attention::Msa, Attention::Luong, Attention::Area, Attention::Additive}) {
      if (d == Designer::Atom && a == Attention::Additive) continue;  // a decoder glimpse, not an encoder's
      for (Pooling p : {Pooling::Mean, Pooling::Sum, Pooling::Max}) out.push_back({d, a, p});
    }
  return out;
}

Scenario scenario(std::size_t n, std::uint64_t seed) {
  auto settings = generate::paperPreset();
  settings.n = n;
  settings.uav.batteryMah = 1200.0;  // several routes, so the battery mask matters
  return generate::generateScenario(settings, seed);
}

class DesignerTest : public ::testing::TestWithParam<Variant> {};

TEST_P(DesignerTest, PlansFeasiblyAndIdenticallyOnTheBatchedAndTheFastPath) {
  torch::manual_seed(11);
  Policy policy = makePolicy(configOf(GetParam()));
  policy->eval();
  torch::NoGradGuard noGrad;
  for (std::uint64_t seed : {1u, 2u}) {
    const Scenario s = scenario(20, seed);
    const ProblemData p(s);
    const InstanceBatch batch = makeBatch({&p}, policy->config(), torch::kCPU);
    const Encoding e = policy->encode(batch);
    const Plan batched = rollout(policy, batch, e, nullptr).plans.front();
    ASSERT_TRUE(verifyPlan(s, batched).ok()) << verifyPlan(s, batched).violations.front();
    Rng rng(seed);
    const Rollout sampled = rollout(policy, batch, e, &rng);
    EXPECT_TRUE(verifyPlan(s, sampled.plans.front()).ok());
    // The fast path, where the decoder has one (area glimpses do not: Attention.h).
    const bool areaGlimpse = GetParam().attention == Attention::Area && GetParam().designer != Designer::Atom;
    EXPECT_EQ(policy->decoder->hasRowPath(), !areaGlimpse);
    if (!policy->decoder->hasRowPath()) continue;
    const Plan fast = decodeRowFast(policy, batch, *policy->decoder->start(batch, e, 1), 0);
    ASSERT_EQ(fast.routes.size(), batched.routes.size());
    for (std::size_t r = 0; r < fast.routes.size(); ++r) EXPECT_EQ(fast.routes[r].iotds, batched.routes[r].iotds) << "route " << r;
    // Every decode strategy runs through the interface and verifies.
    DecodeOptions options = parseDecode("aug:2+multistart:3+reencode");
    EXPECT_TRUE(verifyPlan(s, decodeBest(policy, p, options, torch::kCPU)).ok());
  }
}

TEST_P(DesignerTest, ReplayGivesTheStepLoopsLogProbabilities) {
  torch::manual_seed(12);
  Policy policy = makePolicy(configOf(GetParam()));
  const Scenario a = scenario(12, 3), b = scenario(7, 4);
  const ProblemData pa(a), pb(b);
  const InstanceBatch batch = makeBatch({&pa, &pb}, policy->config(), torch::kCPU);
  const Encoding e = policy->encode(batch);
  Rng rng(5);
  const std::int64_t K = 2;
  const Rollout stepwise = rollout(policy, batch, e, &rng, /*record=*/true, {}, K);
  const Replay replayed = replay(policy, batch, e, stepwise.record, K);
  EXPECT_TRUE(torch::allclose(replayed.logProbability.sum(1), stepwise.logProbability, 1e-4, 1e-4))
      << replayed.logProbability.sum(1) << stepwise.logProbability;
  EXPECT_EQ(replayed.state.size(2), policy->decoder->stateDim());
  // The replayed loss reaches the encoder and the decoder.
  replayed.logProbability.sum().backward();
  double encoderGradient = 0.0, decoderGradient = 0.0;
  for (const auto& p : policy->encoder->parameters())
    if (p.grad().defined()) encoderGradient += p.grad().abs().sum().item<double>();
  for (const auto& p : policy->decoder->parameters())
    if (p.grad().defined()) decoderGradient += p.grad().abs().sum().item<double>();
  EXPECT_GT(encoderGradient, 0.0);
  EXPECT_GT(decoderGradient, 0.0);
}

TEST_P(DesignerTest, AModelFileRoundTripsDesignerAttentionAndPlans) {
  torch::manual_seed(13);
  const ModelConfig config = configOf(GetParam());
  Policy policy = makePolicy(config);
  const std::string path = (std::filesystem::temp_directory_path() / ("autowpt-designer-" + nameOf(GetParam()) + ".pt")).string();
  saveModel(policy, path);
  Policy loaded = loadModel(path, torch::kCPU);
  std::filesystem::remove(path);
  EXPECT_EQ(loaded->config(), config);
  const Scenario s = scenario(15, 6);
  const ProblemData p(s);
  const Plan before = decodeBest(policy, p, DecodeOptions{}, torch::kCPU), after = decodeBest(loaded, p, DecodeOptions{}, torch::kCPU);
  ASSERT_EQ(before.routes.size(), after.routes.size());
  for (std::size_t r = 0; r < before.routes.size(); ++r) EXPECT_EQ(before.routes[r].iotds, after.routes[r].iotds);
}

INSTANTIATE_TEST_SUITE_P(EveryDesignerAttentionAndPooling, DesignerTest, ::testing::ValuesIn(everyVariant()),
                         [](const ::testing::TestParamInfo<Variant>& info) { return nameOf(info.param); });

TEST(DesignerTraining, EveryTrainerTrainsEveryDesignerForTwoSmokeEpochs) {
  const auto dir = std::filesystem::temp_directory_path() / ("autowpt-designer-train-" + std::to_string(::getpid()));
  for (Designer designer : {Designer::PointerNetwork, Designer::Gnn, Designer::GraphPointerNetwork, Designer::Atom})
    for (const std::string trainer : {"reinforce", "ac", "a2c", "tenma", "pomo", "imitation"}) {
      std::filesystem::remove_all(dir);
      TrainingConfig config = readTrainingConfig(io::readTextFile(AUTOWPT_SOURCE_DIR "/configs/smoke.json"), "smoke.json");
      config.model = configOf({designer, designer == Designer::Atom ? Attention::Luong : Attention::Msa, Pooling::Mean});
      config.trainer = trainer;
      if (trainer == "pomo") config.starts = 3;
      if (trainer == "imitation") config.labelPool = config.poolSize, config.teacherIterations = 5;
      const std::string label = designerName(designer) + " × " + trainer;
      Trainer t(config, dir.string(), torch::kCPU, false);
      std::ostringstream progress;
      t.run(progress, 2);
      EXPECT_EQ(t.epochsDone(), 2) << label;
      EXPECT_EQ(progress.str().find("non-finite"), std::string::npos) << label << ": " << progress.str();
      Policy trained = loadModel((dir / "model.pt").string(), torch::kCPU);
      EXPECT_EQ(trained->config().designer, designer) << label;
    }
  std::filesystem::remove_all(dir);
}

TEST(DesignerTraining, ThePointerNetworkLearnsToRouteQuickly) {
  // pn's validation curve was flat noise. At N = 20 (tenma, 12 epochs of 512, lr 1e-3,
  // d = 32) its greedy energy stayed at about 63 000 J with plain linear embeddings; normalised
  // (ModelConfig::embeddingNorm) it falls to about 40 500 J, as gpn's and atom's do.
  const auto dir = std::filesystem::temp_directory_path() / ("autowpt-pn-learns-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  TrainingConfig config = readTrainingConfig(
      R"({"model": {"designer": "pn", "embedding_dim": 32, "lstm_hidden": 32}, "trainer": "tenma", "preset": "paper",
          "n_min": 20, "n_max": 20, "pool_size": 512, "batch_size": 64, "epochs": 12, "actor_lr": 1e-3, "critic_lr": 1e-3,
          "seed": 3, "validation_size": 40, "validation_n": 20, "validation_seed": 5000})",
      "pn.json");
  ASSERT_TRUE(config.model.embeddingNorm);
  Trainer run(config, dir.string(), torch::kCPU, false);
  std::ostringstream progress;
  run.run(progress);
  std::istringstream log(io::readTextFile((dir / "log.csv").string()));
  std::string header, line;
  std::getline(log, header);
  std::vector<double> validation;
  while (std::getline(log, line)) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
    validation.push_back(std::stod(fields[9]));  // validation_energy_j
  }
  ASSERT_EQ(validation.size(), 12u);
  EXPECT_LT(validation.back(), 0.8 * validation.front()) << validation.front() << " → " << validation.back();
  std::filesystem::remove_all(dir);
}

TEST(DesignerRegistry, APointerNetworkFileFromBeforeEmbeddingNormPlansAsItAlwaysDid) {
  // A pn file whose config has no embedding_norm (written before it existed) reads without it.
  const auto path = (std::filesystem::temp_directory_path() / ("autowpt-pn-old-" + std::to_string(::getpid()) + ".pt")).string();
  ModelConfig c = configOf({Designer::PointerNetwork, Attention::Additive, Pooling::Mean});
  c.embeddingNorm = false;
  torch::manual_seed(4);
  Policy old = makePolicy(c);
  nlohmann::json written = nlohmann::json::parse(writeModelConfig(c));
  ASSERT_EQ(written.erase("embedding_norm"), 1u);  // the key, as an old file lacks it
  const std::string config = written.dump();
  torch::serialize::OutputArchive archive;
  archive.write("autowpt.format_version", torch::tensor({std::int64_t{2}}, torch::kInt64));
  archive.write("autowpt.config", c10::IValue(config));
  old->save(archive);
  archive.save_to(path);
  Policy loaded = loadModel(path, torch::kCPU);
  EXPECT_FALSE(loaded->config().embeddingNorm);
  const Scenario s = scenario(25, 8);
  const ProblemData p(s);
  EXPECT_EQ(decodeBest(loaded, p, parseDecode("greedy"), torch::kCPU).routes, decodeBest(old, p, parseDecode("greedy"), torch::kCPU).routes);
  // A new pn model normalises, and says so in its file.
  EXPECT_TRUE(makePolicy(configOf({Designer::PointerNetwork, Attention::Additive, Pooling::Mean}))->config().embeddingNorm);
  EXPECT_NE(writeModelConfig(configOf({Designer::PointerNetwork, Attention::Additive, Pooling::Mean})).find("\"embedding_norm\": true"), std::string::npos);
  std::filesystem::remove(path);
}

TEST(DesignerRegistry, NamesEveryKnownDesignerAndAttentionAndRefusesTheRest) {
  try {
    readModelConfig(R"({"designer": "transformer"})", "m.json");
    FAIL() << "an unknown designer was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("atom, pn, gnn, gpn"), std::string::npos) << e.what();
  }
  try {
    readModelConfig(R"({"attention": "cosine"})", "m.json");
    FAIL() << "an unknown attention kind was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("msa, luong, area, additive"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readModelConfig(R"({"designer": "atom", "attention": "additive"})", "m.json"), InputError);
  // The pointer networks' own glimpse is additive unless told otherwise; ATOM's attention msa.
  EXPECT_EQ(readModelConfig(R"({"designer": "pn"})", "m.json").attention, Attention::Additive);
  EXPECT_EQ(readModelConfig(R"({"designer": "gpn", "attention": "area"})", "m.json").attention, Attention::Area);
  EXPECT_EQ(readModelConfig("{}", "m.json").designer, Designer::Atom);
  EXPECT_EQ(readModelConfig("{}", "m.json").attention, Attention::Msa);
  const ModelConfig gnn = readModelConfig(R"({"designer": "gnn", "attention": "luong"})", "m.json");
  EXPECT_EQ(readModelConfig(writeModelConfig(gnn), "again.json"), gnn);
  // The torch-free core names the neural solvers before the plugin loads: the same list as the
  // designer registry's, in its order.
  EXPECT_EQ(planning::neuralSolverNames(), designerNames());
  // Every trainer the configs accept is one makeBaseline makes (imitation included).
  for (const std::string& trainer : trainerNames()) {
    TrainingConfig config;
    config.trainer = trainer;
    EXPECT_NO_THROW(makeBaseline(config, 10, torch::kCPU)) << trainer;
  }
}

TEST(DesignerRegistry, TheShippedVersionOneModelPlansExactlyAsBeforeTheInterface) {
  // The stage-6 model (shipped as models/atom-paper/model.pt until stage 7; tests/data keeps it) was
  // written before the designers existed (format version 1). These
  // energies are the eval set's first instance as bench_atom_quality measured it with the code
  // before the policy interface (runs/evalS6.csv of that session).
  torch::serialize::InputArchive archive;
  archive.load_from(AUTOWPT_SOURCE_DIR "/tests/data/atom-paper-stage6-v1.pt");
  torch::Tensor version;
  archive.read("autowpt.format_version", version);
  ASSERT_EQ(version.item<std::int64_t>(), 1);
  Policy policy = loadModel(AUTOWPT_SOURCE_DIR "/tests/data/atom-paper-stage6-v1.pt", torch::kCPU);
  EXPECT_EQ(policy->config().designer, Designer::Atom);
  EXPECT_EQ(policy->config().attention, Attention::Msa);
  const Scenario s = io::loadScenario(AUTOWPT_SOURCE_DIR "/bench/eval-set/scenarios/paper-n100-s900001.json");
  const ProblemData p(s);
  EXPECT_NEAR(evaluatePlan(p, decodeBest(policy, p, parseDecode("greedy"), torch::kCPU)).totalEnergyJ, 87332.082, 0.01);
  EXPECT_NEAR(evaluatePlan(p, decodeBest(policy, p, parseDecode("multistart:16"), torch::kCPU)).totalEnergyJ, 81037.836, 0.01);
}

}  // namespace
}  // namespace autowpt::neural
