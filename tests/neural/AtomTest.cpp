#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sys/wait.h>
#include <set>

#include "generate/Generator.h"
#include "io/ScenarioJson.h"
#include "neural/decoding/Decoding.h"
#include "neural/decoding/FastDecoder.h"
#include "neural/ModelFile.h"
#include "neural/NeuralPlanner.h"
#include "system/InputError.h"
#include "system/Random.h"
#include "system/Verifier.h"

namespace autowpt::neural {
namespace {

ModelConfig smallConfig() {
  ModelConfig c;
  c.embeddingDim = 32;
  c.layers = 2;
  c.heads = 4;
  c.feedForwardDim = 64;
  return c;
}

/// The decoder's variants every decoding and training test runs on: the paper's single-head
/// glimpse, a multi-head one, and the size-invariance options (the local term in both forms,
/// ESF in the encoder and the glimpse) with a non-zero w, so that they change the decisions.
std::vector<ModelConfig> decoderVariants() {
  std::vector<ModelConfig> variants(4, smallConfig());
  variants[1].glimpseHeads = 4;
  variants[2].localTerm = LocalTerm::Log;
  variants[2].localK = 6;
  variants[2].localWeight = 1.5;
  variants[2].esfTrainN = 8;
  variants[3].localTerm = LocalTerm::Linear;
  variants[3].localK = 4;
  variants[3].localWeight = 2.0;
  variants[3].esfTrainN = 5;
  variants[3].esfDecoder = false;
  variants.push_back(smallConfig());  // returns that follow from the state
  variants[4].returns = ReturnRule::Forced;
  variants.push_back(smallConfig());
  variants[5].returns = ReturnRule::Implied;
  return variants;
}

Scenario scenario(std::size_t n, std::uint64_t seed, bool tight = false) {
  auto settings = generate::paperPreset();
  settings.n = n;
  if (tight) {
    settings.uav.storageMb = 4.0;
    settings.uav.batteryMah = 900.0;
  }
  return generate::generateScenario(settings, seed);
}

TEST(AtomEncoder, IsPermutationEquivariant) {
  torch::manual_seed(3);
  Policy model = makePolicy(smallConfig());
  model->eval();
  torch::NoGradGuard noGrad;
  const Scenario a = scenario(30, 5);
  Scenario b = a;
  std::vector<std::size_t> perm(a.iotds.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = (i * 7 + 3) % perm.size();  // 7 is coprime to 30
  for (std::size_t i = 0; i < perm.size(); ++i) b.iotds[i] = a.iotds[perm[i]];
  const ProblemData pa(a), pb(b);
  const Encoding ea = model->encode(makeBatch({&pa}, model->config(), torch::kCPU));
  const Encoding eb = model->encode(makeBatch({&pb}, model->config(), torch::kCPU));
  EXPECT_TRUE(torch::allclose(ea.graph, eb.graph, 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(ea.nodes[0][0], eb.nodes[0][0], 1e-4, 1e-5));  // the depot
  for (std::size_t i = 0; i < perm.size(); ++i)
    EXPECT_TRUE(torch::allclose(eb.nodes[0][static_cast<std::int64_t>(i + 1)], ea.nodes[0][static_cast<std::int64_t>(perm[i] + 1)], 1e-4, 1e-5));
}

TEST(AtomEncoder, NeighbourAttentionOverEveryNodeIsFullAttention) {
  // With sparse_k = N − 1 each node's neighbours are all N + 1 nodes once: the same encoding
  // as full attention, by another computation (gathered keys, per-row softmax). With fewer
  // neighbours it differs, and every plan it leads to still verifies.
  torch::manual_seed(4);
  ModelConfig full = smallConfig();
  full.esfTrainN = 10;  // ESF: the neighbour path scales by M keys, which is N + 1 here
  Policy model = makePolicy(full);
  model->eval();
  torch::NoGradGuard noGrad;
  const Scenario s = scenario(60, 6);
  const ProblemData p(s);
  ModelConfig sparse = full;
  sparse.sparseK = 59;
  sparse.sparseFromN = 59;
  ASSERT_TRUE(sparse.sparseEncoder(60));
  const InstanceBatch sparseBatch = makeBatch({&p}, sparse, torch::kCPU);
  ASSERT_TRUE(sparseBatch.attentionNeighbours.defined());
  EXPECT_EQ(sparseBatch.attentionNeighbours.sizes(), (std::vector<std::int64_t>{1, 61, 61}));
  for (std::int64_t node = 0; node <= 60; ++node)  // every node exactly once
    EXPECT_EQ(std::get<0>(torch::_unique(sparseBatch.attentionNeighbours[0][node])).numel(), 61) << node;
  const Encoding a = model->encode(makeBatch({&p}, full, torch::kCPU));
  const Encoding b = model->encode(sparseBatch);
  EXPECT_TRUE(torch::allclose(a.nodes, b.nodes, 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(a.graph, b.graph, 1e-4, 1e-5));

  sparse.sparseK = 8;
  sparse.sparseFromN = 20;
  const Encoding c = model->encode(makeBatch({&p}, sparse, torch::kCPU));
  EXPECT_FALSE(torch::allclose(a.nodes, c.nodes, 1e-3, 1e-4));
  torch::manual_seed(4);
  Policy local = makePolicy(sparse);  // the same weights, the config decides the attention
  local->eval();
  const Scenario big = scenario(300, 7);
  const ProblemData q(big);
  EXPECT_TRUE(verifyPlan(big, decodeBest(local, q, parseDecode("greedy"), torch::kCPU)).ok());
  EXPECT_TRUE(verifyPlan(big, decodeBest(local, q, parseDecode("aug:4"), torch::kCPU)).ok());
}

TEST(AtomEncoder, PoolsWithEveryPoolingKind) {
  for (Pooling pooling : {Pooling::Mean, Pooling::Sum, Pooling::Max}) {
    ModelConfig c = smallConfig();
    c.pooling = pooling;
    torch::manual_seed(1);
    Policy model = makePolicy(c);
    const Scenario s = scenario(40, 2);
    const ProblemData p(s);
    const Encoding e = model->encode(makeBatch({&p}, c, torch::kCPU));
    EXPECT_EQ(e.graph.sizes(), (std::vector<std::int64_t>{1, 32}));
    EXPECT_TRUE(torch::isfinite(e.graph).all().item<bool>());
    EXPECT_GT(e.graph.abs().sum().item<float>(), 0.0f);
  }
}

TEST(Environment, BuildsTheNearestNeighbourGraphWhenAsked) {
  ModelConfig c = smallConfig();
  c.nearestK = 2;
  const Scenario s = scenario(10, 4);
  const ProblemData p(s);
  const InstanceBatch batch = makeBatch({&p}, c, torch::kCPU);
  // 10 self loops plus both directions of at least 10 undirected pairs (each IoTD's 2 nearest).
  const auto edges = batch.edgeSource.size(0);
  EXPECT_GE(edges, 10 + 2 * 10);
  EXPECT_LE(edges, 10 + 2 * 20);
  EXPECT_EQ(batch.edgeCount[0].item<float>(), static_cast<float>(edges));
  // Symmetric: every edge appears in both directions.
  const auto src = batch.edgeSource.accessor<std::int64_t, 1>(), dst = batch.edgeTarget.accessor<std::int64_t, 1>();
  for (std::int64_t e = 0; e < edges; ++e) {
    bool reverse = false;
    for (std::int64_t f = 0; f < edges && !reverse; ++f) reverse = src[f] == dst[e] && dst[f] == src[e];
    EXPECT_TRUE(reverse);
  }
}

/// The mask of docs/system-model.md computed the plain way, for one instance.
std::vector<bool> scalarMask(const ProblemData& p, int current, double batteryJ, double storageBits,
                             const std::vector<bool>& served, bool done) {
  const std::size_t n = p.size();
  std::vector<bool> mask(n + 1, false);
  if (done) {
    mask[0] = true;
    return mask;
  }
  const Point here = current == 0 ? p.depot() : p.position(static_cast<std::size_t>(current - 1));
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (served[i] || p.dataBits(i) > storageBits) continue;
    const double need = p.flightJoulesPerMetre() * (p.scenario().distance(here, p.position(i)) + p.distanceToDepot(i)) + p.hoverEnergy(i);
    if (batteryJ - need >= -1e-9 * p.batteryJ()) mask[i + 1] = any = true;
  }
  mask[0] = current != 0 || !any;
  return mask;
}

TEST(Environment, BatchedMaskEqualsAPlainReimplementationOnRandomStates) {
  std::vector<Scenario> scenarios;
  for (std::uint64_t k = 0; k < 6; ++k) scenarios.push_back(scenario(5 + 7 * k, 10 + k, k % 2 == 0));
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  for (const auto& p : problems) pointers.push_back(&p);
  const InstanceBatch batch = makeBatch(pointers, smallConfig(), torch::kCPU);
  DecodeState state(batch);
  Rng rng(4);
  struct Tracked {
    int current = 0;
    double batteryJ;
    double storageBits;
    std::vector<bool> served;
    bool done = false;
  };
  std::vector<Tracked> tracked;
  for (const auto& p : problems) tracked.push_back({0, p.batteryJ(), p.storageBits(), std::vector<bool>(p.size(), false), false});
  int steps = 0;
  while (!state.allDone()) {
    ASSERT_LT(++steps, 1000);
    const torch::Tensor mask = state.mask();
    torch::Tensor action = torch::zeros({batch.batchSize}, torch::kInt64);
    for (std::int64_t b = 0; b < batch.batchSize; ++b) {
      const ProblemData& p = problems[static_cast<std::size_t>(b)];
      Tracked& t = tracked[static_cast<std::size_t>(b)];
      const std::vector<bool> expected = scalarMask(p, t.current, t.batteryJ, t.storageBits, t.served, t.done);
      std::vector<std::int64_t> allowed;
      for (std::size_t i = 0; i < expected.size(); ++i) {
        ASSERT_EQ(mask[b][static_cast<std::int64_t>(i)].item<bool>(), expected[i]) << "instance " << b << " node " << i << " step " << steps;
        if (expected[i]) allowed.push_back(static_cast<std::int64_t>(i));
      }
      const std::int64_t a = allowed[rng.below(allowed.size())];
      action[b] = a;
      if (t.done) continue;
      const Point here = t.current == 0 ? p.depot() : p.position(static_cast<std::size_t>(t.current - 1));
      if (a == 0) {
        t = {0, p.batteryJ(), p.storageBits(), t.served, false};
      } else {
        const auto i = static_cast<std::size_t>(a - 1);
        t.batteryJ -= p.flightJoulesPerMetre() * p.scenario().distance(here, p.position(i)) + p.hoverEnergy(i);
        t.storageBits -= p.dataBits(i);
        t.served[i] = true;
        t.current = static_cast<int>(a);
      }
      t.done = t.current == 0 && std::all_of(t.served.begin(), t.served.end(), [](bool s) { return s; });
    }
    state.step(action);
  }
  for (std::int64_t b = 0; b < batch.batchSize; ++b) {
    const Plan plan = sequenceToPlan(state.actions(), state.returnsBefore(), b);
    const Verification v = verifyPlan(scenarios[static_cast<std::size_t>(b)], plan);
    EXPECT_TRUE(v.ok()) << v.violations.front();
    EXPECT_NEAR(state.flownMetres()[b].item<double>(), evaluatePlan(problems[static_cast<std::size_t>(b)], plan).totalDistanceM, 1e-6);
  }
}

TEST(Environment, AReplaysLocalTermBiasIsEachSteps) {
  // A replay computes the local term's bias for all T steps at once, from the instances'
  // pairwise distances; it must be the per-step decode's bias bit for bit (both kinds, k above and
  // below the allowed count, K rows per instance, padded instances of different N).
  std::vector<Scenario> scenarios;
  for (std::uint64_t k = 0; k < 3; ++k) scenarios.push_back(scenario(6 + 9 * k, 20 + k, k == 1));
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  for (const auto& p : problems) pointers.push_back(&p);
  const std::int64_t K = 2;
  std::vector<const ProblemData*> rows;
  for (const auto* p : pointers) rows.insert(rows.end(), K, p);
  for (const LocalTerm kind : {LocalTerm::Log, LocalTerm::Linear}) {
    for (const int k : {3, 50}) {
      ModelConfig config = smallConfig();
      config.localTerm = kind;
      config.localK = k;
      const InstanceBatch batch = makeBatch(pointers, config, torch::kCPU), rowBatch = makeBatch(rows, config, torch::kCPU);
      DecodeState state(rowBatch);
      Rng rng(7);
      std::vector<torch::Tensor> currents, masks, perStep;
      while (!state.allDone()) {
        const torch::Tensor mask = state.mask();
        currents.push_back(state.current());
        masks.push_back(mask);
        perStep.push_back(localTermBias(rowBatch, config, state.current(), mask));
        torch::Tensor action = torch::zeros({rowBatch.batchSize}, torch::kInt64);
        for (std::int64_t b = 0; b < rowBatch.batchSize; ++b) {
          std::vector<std::int64_t> allowed;
          for (std::int64_t i = 0; i < mask.size(1); ++i)
            if (mask[b][i].item<bool>()) allowed.push_back(i);
          action[b] = allowed[rng.below(allowed.size())];
        }
        state.step(action);
      }
      const torch::Tensor replayed = localTermBias(batch, config, torch::stack(currents, 1), torch::stack(masks, 1), K);  // (B·K, T, n)
      EXPECT_TRUE(torch::equal(replayed, torch::stack(perStep, 1))) << "kind " << static_cast<int>(kind) << " k " << k;
      EXPECT_GT(replayed.abs().sum().item<double>(), 0.0);  // the bias is not all zero
    }
  }
}

TEST(Environment, AStuckDecodeIsAnErrorNotAHang) {
  const Scenario s = scenario(5, 1);
  const ProblemData p(s);
  const InstanceBatch batch = makeBatch({&p}, smallConfig(), torch::kCPU);
  DecodeState state(batch);
  // A decoder that keeps choosing the depot never finishes; the step limit must stop it.
  auto spin = [&] {
    for (std::int64_t k = 0; k < 10 * state.maxSteps(); ++k) state.step(torch::zeros({1}, torch::kInt64));
  };
  EXPECT_THROW(spin(), std::runtime_error);
}

TEST(AtomDecoding, EveryPlanPassesTheVerifierWithRandomWeights) {
  torch::manual_seed(7);
  Policy model = makePolicy(smallConfig());
  for (std::size_t n : {0u, 1u, 2u, 10u, 100u})
    for (bool tight : {false, true})
      for (const char* decode : {"greedy", "sample:4", "aug", "greedy+reencode", "sample:2+reencode"}) {
        const Scenario s = scenario(n, 20 + n, tight);
        const ProblemData p(s);
        const Plan plan = decodeBest(model, p, parseDecode(decode), torch::kCPU);
        const Verification v = verifyPlan(s, plan);
        EXPECT_TRUE(v.ok()) << "N=" << n << " " << decode << ": " << (v.ok() ? "" : v.violations.front());
      }
}

TEST(AtomDecoding, AMixedBatchDecodesLikeOneInstanceAtATime) {
  torch::manual_seed(11);
  Policy model = makePolicy(smallConfig());
  model->eval();
  torch::NoGradGuard noGrad;
  std::vector<Scenario> scenarios{scenario(8, 1), scenario(25, 2, true), scenario(3, 3), scenario(40, 4)};
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  for (const auto& p : problems) pointers.push_back(&p);
  const InstanceBatch batch = makeBatch(pointers, model->config(), torch::kCPU);
  const Rollout together = rollout(model, batch, model->encode(batch), nullptr);
  for (std::size_t b = 0; b < problems.size(); ++b) {
    const InstanceBatch one = makeBatch({&problems[b]}, model->config(), torch::kCPU);
    const Rollout alone = rollout(model, one, model->encode(one), nullptr);
    EXPECT_EQ(together.plans[b].routes, alone.plans[0].routes) << "instance " << b;
    EXPECT_NEAR(together.logProbability[static_cast<std::int64_t>(b)].item<float>(), alone.logProbability[0].item<float>(), 1e-3);
  }
}

TEST(AtomDecoding, TheFastCpuDecoderDecodesLikeTheBatchedPath) {
  int variant = 0;
  for (const ModelConfig& c : decoderVariants()) {
    ++variant;
    torch::manual_seed(21);
    Policy model = makePolicy(c);
    model->eval();
    torch::NoGradGuard noGrad;
    for (std::uint64_t k = 0; k < 6; ++k) {
      const Scenario s = scenario(10 + 15 * k, 40 + k, k % 2 == 1);
      const ProblemData p(s);
      const InstanceBatch batch = makeBatch({&p}, c, torch::kCPU);
      const Encoding e = model->encode(batch);
      const Plan batched = rollout(model, batch, e, nullptr).plans[0];
      const Plan fast = decodeRowFast(model, batch, *model->decoder->start(batch, e, 1), 0);
      EXPECT_EQ(fast.routes, batched.routes) << "variant " << variant << " instance " << k;
      // Rows repeated for K decodes keep the instance's rule (returns included): greedy twice is
      // the same plan twice.
      const Rollout twice = rollout(model, batch, e, nullptr, false, {}, 2);
      for (const Plan& again : twice.plans) EXPECT_EQ(again.routes, batched.routes) << "variant " << variant << " instance " << k << ", K = 2";
    }
  }
}

TEST(DecodeSessions, TheRowAndTheBatchedSessionDecodeAlikeWhateverTheyAreAsked) {
  // Every decode a session offers, on the path openDecoding chooses on the CPU (the row decoder)
  // and on the step loop: greedy plans and records, first-step rankings, forced starts, first routes.
  int variant = 0;
  for (const ModelConfig& c : decoderVariants()) {
    ++variant;
    torch::manual_seed(23);
    Policy model = makePolicy(c);
    model->eval();
    torch::NoGradGuard noGrad;
    std::vector<Scenario> scenarios{scenario(30, 61), scenario(18, 62, true), scenario(0, 63)};
    std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
    const InstanceBatch batch = makeBatch({&problems[0], &problems[1], &problems[2]}, c, torch::kCPU);
    const Encoding e = model->encode(batch);
    const auto rows = openDecoding(model, batch, e), steps = openDecoding(model, batch, e, DecodePath::Batched);
    ASSERT_TRUE(rows->fast());
    ASSERT_FALSE(steps->fast());
    const Rollout a = rows->decode({.samples = 2, .record = true}), b = steps->decode({.samples = 2, .record = true});
    ASSERT_EQ(a.plans.size(), 6u);
    for (std::size_t r = 0; r < a.plans.size(); ++r) EXPECT_EQ(a.plans[r].routes, b.plans[r].routes) << "variant " << variant << " row " << r;
    EXPECT_FALSE(a.logProbability.defined() || b.logProbability.defined());  // replay gives them
    EXPECT_TRUE(torch::equal(a.record.action, b.record.action)) << "variant " << variant;
    EXPECT_TRUE(torch::equal(a.record.mask, b.record.mask)) << "variant " << variant;
    std::vector<std::int64_t> instances, starts;
    for (std::int64_t i = 0; i < 2; ++i) {
      const std::vector<std::int64_t> ranked = rows->firstStepRanking(i, 4);
      EXPECT_EQ(ranked, steps->firstStepRanking(i, 4)) << "variant " << variant << " instance " << i;
      EXPECT_EQ(ranked.front(), static_cast<std::int64_t>(a.plans[static_cast<std::size_t>(2 * i)].routes.front().iotds.front()) + 1);
      for (std::int64_t first : ranked) {
        instances.push_back(i);
        starts.push_back(first);
      }
      EXPECT_EQ(rows->firstRoute(i).iotds, a.plans[static_cast<std::size_t>(2 * i)].routes.front().iotds);
      EXPECT_EQ(steps->firstRoute(i).iotds, a.plans[static_cast<std::size_t>(2 * i)].routes.front().iotds);
    }
    const std::vector<Plan> fromRows = rows->decodeFrom(instances, starts, nullptr), fromSteps = steps->decodeFrom(instances, starts, nullptr);
    ASSERT_EQ(fromRows.size(), starts.size());
    ASSERT_EQ(fromSteps.size(), starts.size());
    for (std::size_t k = 0; k < starts.size(); ++k) {
      EXPECT_EQ(fromRows[k].routes, fromSteps[k].routes) << "variant " << variant << " start " << k;
      EXPECT_EQ(static_cast<std::int64_t>(fromRows[k].routes.front().iotds.front()) + 1, starts[k]);
      EXPECT_TRUE(verifyPlan(scenarios[static_cast<std::size_t>(instances[k])], fromRows[k]).ok());
    }
    // A stop request ends the row decoder's forced decodes between passes.
    const std::atomic<bool> stop{true};
    EXPECT_TRUE(rows->decodeFrom(instances, starts, &stop).empty());
  }
}

TEST(AtomDecoding, TheLocalTermChangesPlansOnlyThroughItsWeight) {
  // w = 0 (an untrained term, or an old model reconfigured) plans exactly as without the term;
  // ESF is 1 at and below its trained size.
  torch::manual_seed(31);
  Policy plain = makePolicy(smallConfig());
  ModelConfig withTerm = smallConfig();
  withTerm.localTerm = LocalTerm::Log;
  withTerm.esfTrainN = 500;
  Policy termed = makePolicy(withTerm);
  torch::NoGradGuard noGrad;
  const auto from = plain->named_parameters();
  for (auto& p : termed->named_parameters())
    if (const torch::Tensor* t = from.find(p.key())) p.value().copy_(*t);
  EXPECT_EQ(termed->decoder->localWeight().item<float>(), 0.0f);
  DecodeOptions aug;
  aug.augment = true;
  aug.samples = 2;
  bool changed = false;
  for (std::uint64_t k = 0; k < 4; ++k) {
    const Scenario s = scenario(40 + 30 * k, 70 + k, k % 2 == 1);
    const ProblemData p(s);
    EXPECT_EQ(decodeBest(termed, p, {}, torch::kCPU).routes, decodeBest(plain, p, {}, torch::kCPU).routes) << k;
    EXPECT_EQ(decodeBest(termed, p, aug, torch::kCPU).routes, decodeBest(plain, p, aug, torch::kCPU).routes) << k;
    termed->decoder->localWeight().fill_(3.0);
    const Plan local = decodeBest(termed, p, {}, torch::kCPU);
    EXPECT_TRUE(verifyPlan(s, local).ok());
    changed = changed || local.routes != decodeBest(plain, p, {}, torch::kCPU).routes;
    termed->decoder->localWeight().fill_(0.0);
  }
  EXPECT_TRUE(changed) << "w = 3 never changed a plan";
}

TEST(AtomDecoding, ResolvingNeverRaisesTheEnergyAndFollowsTheSeed) {
  torch::manual_seed(51);
  Policy model = makePolicy(decoderVariants()[2]);
  model->eval();
  bool improved = false;
  for (std::uint64_t k = 0; k < 3; ++k) {
    const Scenario s = scenario(150 + 60 * k, 90 + k, /*tight=*/true);  // many short routes
    const ProblemData p(s);
    const Plan greedy = decodeBest(model, p, {}, torch::kCPU);
    DecodeOptions options = parseDecode("greedy+resolve:6");
    options.seed = 3;
    const Plan resolved = decodeBest(model, p, options, torch::kCPU);
    const Verification v = verifyPlan(s, resolved);
    EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.violations.front());
    const double before = evaluatePlan(p, greedy).totalEnergyJ, after = evaluatePlan(p, resolved).totalEnergyJ;
    EXPECT_LE(after, before + 1e-9) << k;
    improved = improved || after < before;
    EXPECT_EQ(decodeBest(model, p, options, torch::kCPU).routes, resolved.routes) << "same seed, same plan";
    // resolveRoutes on its own from any feasible plan, here one UAV per IoTD: never worse, verified.
    Plan singles;
    for (std::size_t i = 0; i < p.size(); ++i) singles.routes.push_back(Route{{i}});
    const Plan fromSingles = resolveRoutes(model, p, singles, options, torch::kCPU);
    EXPECT_TRUE(verifyPlan(s, fromSingles).ok());
    EXPECT_LT(evaluatePlan(p, fromSingles).totalEnergyJ, evaluatePlan(p, singles).totalEnergyJ);
  }
  EXPECT_TRUE(improved) << "resolving never improved an untrained model's greedy plan";
  {
    // Without sampling a group decodes the same until the plan changes: resolving stops once
    // every route's group has failed, and more iterations give the very same plan.
    const Scenario s = scenario(150, 97, /*tight=*/true);
    const ProblemData p(s);
    const Plan greedy = decodeBest(model, p, {}, torch::kCPU);
    int decoded = 0, decodedLonger = 0;
    const Plan some = resolveRoutes(model, p, greedy, parseDecode("greedy+resolve:400"), torch::kCPU, &decoded);
    const Plan more = resolveRoutes(model, p, greedy, parseDecode("greedy+resolve:4000"), torch::kCPU, &decodedLonger);
    EXPECT_LT(decoded, 400);
    EXPECT_GE(decoded, static_cast<int>(some.routes.size()));  // each route of the final plan was tried
    EXPECT_EQ(decodedLonger, decoded);
    EXPECT_EQ(more.routes, some.routes);
    EXPECT_TRUE(verifyPlan(s, some).ok());
    // With sampling each iteration draws anew: every one is decoded.
    int sampled = 0;
    resolveRoutes(model, p, greedy, parseDecode("sample:2+resolve:12"), torch::kCPU, &sampled);
    EXPECT_EQ(sampled, 12);
  }
  EXPECT_EQ(parseDecode("aug+resolve:2.5s").resolveSeconds, 2.5);
  EXPECT_THROW(parseDecode("greedy+resolve"), InputError);
  EXPECT_THROW(parseDecode("greedy+resolve:4+reencode"), InputError);
}

TEST(AtomDecoding, GreedyIsDeterministicAndSamplingFollowsTheSeed) {
  torch::manual_seed(5);
  Policy model = makePolicy(smallConfig());
  const Scenario s = scenario(60, 9);
  const ProblemData p(s);
  EXPECT_EQ(decodeBest(model, p, parseDecode("greedy"), torch::kCPU).routes,
            decodeBest(model, p, parseDecode("greedy"), torch::kCPU).routes);
  DecodeOptions sampled = parseDecode("sample:8");
  sampled.seed = 3;
  EXPECT_EQ(decodeBest(model, p, sampled, torch::kCPU).routes, decodeBest(model, p, sampled, torch::kCPU).routes);
}

TEST(AtomDecoding, SamplingIsNeverWorseThanGreedy) {
  // Best-of-K keeps each view's greedy plan among its candidates: sample:K ≤ greedy and
  // aug:K ≤ aug, even for a model whose samples are poor (random weights here).
  torch::manual_seed(7);
  Policy model = makePolicy(smallConfig());
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Scenario s = scenario(40 + 10 * seed, seed, seed % 2 == 0);
    const ProblemData p(s);
    auto energy = [&](const char* decode) { return evaluatePlan(p, decodeBest(model, p, parseDecode(decode), torch::kCPU)).totalEnergyJ; };
    EXPECT_LE(energy("sample:2"), energy("greedy")) << seed;
    EXPECT_LE(energy("aug:2"), energy("aug")) << seed;
    EXPECT_LE(energy("aug"), energy("greedy")) << seed;
  }
}

TEST(AtomDecoding, ReencodingDecodesEachRouteAsAFreshInstanceOfTheIotdsLeft) {
  torch::manual_seed(13);
  Policy model = makePolicy(smallConfig());
  model->eval();
  torch::NoGradGuard noGrad;
  const Scenario s = scenario(60, 4, /*tight=*/true);
  const ProblemData p(s);
  const Plan whole = decodeBest(model, p, parseDecode("greedy"), torch::kCPU);
  const Plan byRoute = decodeRouteByRoute(model, p, SquareTransform{}, torch::kCPU);
  ASSERT_GE(byRoute.routes.size(), 3u);
  EXPECT_TRUE(verifyPlan(s, byRoute).ok());
  // The first UAV sees the whole instance either way.
  EXPECT_EQ(byRoute.routes.front(), whole.routes.front());
  // So the greedy plan's first route may be handed over instead of decoded again.
  EXPECT_EQ(decodeRouteByRoute(model, p, SquareTransform{}, torch::kCPU, &whole.routes.front()).routes, byRoute.routes);
  // Every later route is the first route of a greedy decode of the IoTDs still unserved.
  std::vector<char> served(s.iotds.size(), 0);
  for (std::size_t r = 0; r + 1 < byRoute.routes.size(); ++r) {
    for (std::size_t i : byRoute.routes[r].iotds) served[i] = 1;
    Scenario rest = s;
    rest.iotds.clear();
    std::vector<std::size_t> index;
    for (std::size_t i = 0; i < s.iotds.size(); ++i)
      if (!served[i]) {
        rest.iotds.push_back(s.iotds[i]);
        index.push_back(i);
      }
    const ProblemData restProblem(rest);
    const Plan restPlan = decodeBest(model, restProblem, parseDecode("greedy"), torch::kCPU);
    Route expected;
    for (std::size_t k : restPlan.routes.front().iotds) expected.iotds.push_back(index[k]);
    EXPECT_EQ(byRoute.routes[r + 1], expected) << "route " << r + 1;
  }
}

TEST(AtomDecoding, ReencodingKeepsTheWholeInstancesFrameWithoutAnArea) {
  // Without an area the frame is the bounding box (docs/model.md); the IoTDs left must keep the
  // whole instance's frame, or the first UAV would see other features than plain greedy.
  torch::manual_seed(17);
  Policy model = makePolicy(smallConfig());
  Scenario s = scenario(50, 8, /*tight=*/true);
  s.area.reset();
  s.depot = {3000.0, -2000.0};  // was (0, 0): everything moves with it, in no area
  for (Iotd& iotd : s.iotds) iotd.position = {iotd.position.x + 3000.0, iotd.position.y - 2000.0};
  const ProblemData p(s);
  const Plan whole = decodeBest(model, p, parseDecode("greedy"), torch::kCPU);
  const Plan byRoute = decodeRouteByRoute(model, p, SquareTransform{}, torch::kCPU);
  EXPECT_TRUE(verifyPlan(s, byRoute).ok());
  EXPECT_EQ(byRoute.routes.front(), whole.routes.front());
}

TEST(AtomDecoding, ReencodingIsNeverWorseAndFollowsTheSeed) {
  // +reencode adds each view's route-by-route plan to the candidates.
  torch::manual_seed(19);
  Policy model = makePolicy(smallConfig());
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scenario s = scenario(30 + 10 * seed, seed, /*tight=*/true);
    const ProblemData p(s);
    auto energy = [&](const char* decode) { return evaluatePlan(p, decodeBest(model, p, parseDecode(decode), torch::kCPU)).totalEnergyJ; };
    EXPECT_LE(energy("greedy+reencode"), energy("greedy")) << seed;
    EXPECT_LE(energy("greedy+reencode"), evaluatePlan(p, decodeRouteByRoute(model, p, SquareTransform{}, torch::kCPU)).totalEnergyJ) << seed;
    EXPECT_LE(energy("aug:2+reencode"), energy("aug:2")) << seed;
  }
  const Scenario s = scenario(40, 9, /*tight=*/true);
  const ProblemData p(s);
  DecodeOptions sampled = parseDecode("aug:3+reencode");
  sampled.seed = 4;
  EXPECT_EQ(decodeBest(model, p, sampled, torch::kCPU).routes, decodeBest(model, p, sampled, torch::kCPU).routes);
}

TEST(AtomDecoding, ParsesDecodeOptions) {
  EXPECT_TRUE(parseDecode("greedy+split").split);
  EXPECT_TRUE(parseDecode("aug:4+split+reencode").split);
  EXPECT_FALSE(parseDecode("greedy").split);
  EXPECT_THROW(parseDecode("split"), InputError);
  EXPECT_THROW(parseDecode("greedy+split+split"), InputError);
  EXPECT_THROW(parseDecode("greedy+resolve:3+split"), InputError);
  EXPECT_EQ(parseDecode("sample:128").samples, 128);
  EXPECT_TRUE(parseDecode("aug").augment);
  EXPECT_EQ(parseDecode("aug:16").samples, 16);
  EXPECT_FALSE(parseDecode("aug:16").reencode);
  const DecodeOptions reencoded = parseDecode("aug:16+reencode");
  EXPECT_TRUE(reencoded.reencode && reencoded.augment);
  EXPECT_EQ(reencoded.samples, 16);
  EXPECT_TRUE(parseDecode("greedy+reencode").reencode);
  EXPECT_THROW(parseDecode("+reencode"), InputError);
  EXPECT_THROW(parseDecode("greedy+"), InputError);
  EXPECT_THROW(parseDecode("greedy+reencode+reencode"), InputError);
  EXPECT_THROW(parseDecode("beam"), InputError);
  EXPECT_THROW(parseDecode("sample"), InputError);
  EXPECT_THROW(parseDecode("sample:0"), InputError);
  EXPECT_THROW(parseDecode("greedy:2"), InputError);
  EXPECT_EQ(parseDecode("multistart:12").multistart, 12);
  const DecodeOptions all = parseDecode("aug:4+multistart:8+reencode");
  EXPECT_TRUE(all.augment && all.reencode);
  EXPECT_EQ(all.samples, 4);
  EXPECT_EQ(all.multistart, 8);
  EXPECT_THROW(parseDecode("multistart"), InputError);
  EXPECT_THROW(parseDecode("multistart:4+multistart:4"), InputError);
  EXPECT_THROW(parseDecode("greedy+reencode+multistart:4"), InputError);
}

TEST(AtomDecoding, MultiStartPlansStartAtDistinctIotdsAndTheBestIsNeverWorseThanGreedy) {
  for (const ModelConfig& c : decoderVariants()) {
    torch::manual_seed(41);
    Policy model = makePolicy(c);
    model->eval();
    torch::NoGradGuard noGrad;
    for (std::uint64_t k = 0; k < 4; ++k) {
      const Scenario s = scenario(12 + 20 * k, 80 + k, k % 2 == 1);
      const ProblemData p(s);
      const InstanceBatch batch = makeBatch({&p}, c, torch::kCPU);
      const Encoding e = model->encode(batch);
      const auto context = model->decoder->start(batch, e, 1);
      const std::vector<std::int64_t> starts = openDecoding(model, batch, e)->firstStepRanking(0, 6);
      EXPECT_EQ(firstStepRankings(model, batch, e, 6).front(), starts);  // the batched step ranks alike
      ASSERT_EQ(starts.size(), 6u);
      EXPECT_EQ(std::set<std::int64_t>(starts.begin(), starts.end()).size(), 6u);
      // The best-rated start is greedy's own first step.
      const Plan greedy = decodeRowFast(model, batch, *context, 0);
      EXPECT_EQ(static_cast<std::int64_t>(greedy.routes.front().iotds.front()) + 1, starts.front());
      // Forced starts decode alike on the fast and the batched path, and start where forced.
      const std::vector<const ProblemData*> rows(starts.size(), &p);
      const InstanceBatch rowBatch = makeBatch(rows, c, torch::kCPU);
      const Encoding rowEncoding{e.nodes.repeat_interleave(6, 0), e.graph.repeat_interleave(6, 0)};
      const Rollout batched = rollout(model, rowBatch, rowEncoding, nullptr, false, torch::tensor(starts, torch::kInt64));
      for (std::size_t r = 0; r < starts.size(); ++r) {
        const Plan fast = decodeRowFast(model, batch, *context, 0, RowDecode{.forcedFirst = starts[r]});
        EXPECT_EQ(static_cast<std::int64_t>(fast.routes.front().iotds.front()) + 1, starts[r]);
        EXPECT_EQ(fast.routes, batched.plans[r].routes) << r;
        EXPECT_TRUE(verifyPlan(s, fast).ok());
      }
      DecodeOptions multistart;
      multistart.multistart = 6;
      const double best = evaluatePlan(p, decodeBest(model, p, multistart, torch::kCPU)).totalEnergyJ;
      EXPECT_LE(best, evaluatePlan(p, greedy).totalEnergyJ + 1e-9);
    }
  }
}

TEST(AtomTraining, ASampledLossReachesEveryParameter) {
  for (const ModelConfig& c : decoderVariants()) {
    torch::manual_seed(2);
    Policy model = makePolicy(c);
    model->train();
    // A depot away from the corner: at (0, 0) its features are zero and so its weight's gradient.
    std::vector<Scenario> scenarios{scenario(12, 1), scenario(20, 2, true)};
    for (Scenario& s : scenarios) s.depot = {400.0, 300.0};
    std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
    const InstanceBatch batch = makeBatch({&problems[0], &problems[1]}, c, torch::kCPU);
    Rng rng(1);
    const Rollout r = rollout(model, batch, model->encode(batch), &rng);
    const torch::Tensor advantage = torch::tensor({1.0f, -0.5f});
    (advantage * r.logProbability).sum().backward();
    for (const auto& named : model->named_parameters()) {
      ASSERT_TRUE(named.value().grad().defined()) << named.key();
      EXPECT_GT(named.value().grad().abs().sum().item<float>(), 0.0f) << named.key();
    }
  }
}

TEST(AtomDecoding, TheReturnContextStartsAtZeroAndIsTheSameOnEveryPath) {
  // return_context's map starts at zero: a trained model given it plans exactly as before.
  // Moved away from zero, it changes plans, and the fast row decoder, the batched decoder and
  // the replay of a recorded decode still see the same work shares (one function of the weights).
  torch::manual_seed(41);
  Policy plain = makePolicy(smallConfig());
  ModelConfig withContext = smallConfig();
  withContext.returnContext = true;
  Policy contextual = makePolicy(withContext);
  EXPECT_EQ(readModelConfig(writeModelConfig(withContext), "m").returnContext, true);
  EXPECT_EQ(writeModelConfig(smallConfig()).find("return_context"), std::string::npos);  // old files unchanged
  torch::NoGradGuard noGrad;
  const auto from = plain->named_parameters();
  torch::Tensor weights;
  for (auto& p : contextual->named_parameters()) {
    if (const torch::Tensor* t = from.find(p.key())) p.value().copy_(*t);
    if (p.key().find("return_context") != std::string::npos) weights = p.value();
  }
  ASSERT_TRUE(weights.defined());
  EXPECT_EQ(weights.abs().sum().item<float>(), 0.0f);
  bool changed = false;
  for (std::uint64_t k = 0; k < 5; ++k) {
    const Scenario s = scenario(30 + 25 * k, 90 + k, k % 2 == 1);
    const ProblemData p(s);
    weights.zero_();
    EXPECT_EQ(decodeBest(contextual, p, {}, torch::kCPU).routes, decodeBest(plain, p, {}, torch::kCPU).routes) << k;
    // Small: the shares reach 20 and more (unserved data / C_max), and large weights saturate
    // the pointer's tanh into exact ties that the two paths' rounding breaks differently.
    weights.normal_(0.0, 0.05);
    const InstanceBatch batch = makeBatch({&p}, withContext, torch::kCPU);
    const Encoding e = contextual->encode(batch);
    const Rollout batched = rollout(contextual, batch, e, nullptr, /*record=*/true);
    const Plan fast = decodeRowFast(contextual, batch, *contextual->decoder->start(batch, e, 1), 0);
    EXPECT_EQ(fast.routes, batched.plans[0].routes) << k;
    EXPECT_TRUE(verifyPlan(s, fast).ok());
    changed = changed || fast.routes != decodeBest(plain, p, {}, torch::kCPU).routes;
    // The replay's log p of the recorded actions is the step loop's.
    const Replay again = replay(contextual, batch, e, batched.record);
    EXPECT_NEAR(again.logProbability.sum().item<double>(), batched.logProbability.sum().item<double>(),
                1e-3 * std::max(1.0, std::abs(batched.logProbability.sum().item<double>())))
        << k;
  }
  EXPECT_TRUE(changed) << "a non-zero return context never changed a plan";
  ModelConfig pointer = smallConfig();
  pointer.designer = Designer::PointerNetwork;
  pointer.returnContext = true;
  EXPECT_THROW(readModelConfig(writeModelConfig(pointer), "m"), InputError);
}

TEST(AtomTraining, ReplayGivesTheStepByStepLogProbabilitiesAndGradients) {
  // Training samples without gradients and replays the recorded decode in one batched pass;
  // that must be the same function of the weights as back-propagating through the step loop.
  for (const ModelConfig& c : decoderVariants()) {
    torch::manual_seed(5);
    Policy model = makePolicy(c);
    model->train();
    std::vector<Scenario> scenarios{scenario(15, 1), scenario(30, 2, true), scenario(0, 3), scenario(7, 4)};
    for (Scenario& s : scenarios) s.depot = {400.0, 300.0};
    std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
    const InstanceBatch batch = makeBatch({&problems[0], &problems[1], &problems[2], &problems[3]}, c, torch::kCPU);
    const torch::Tensor advantage = torch::tensor({1.0f, -0.5f, 2.0f, 0.25f});
    for (bool sampled : {false, true}) {
      Rng first(11), second(11);
      const Rollout stepwise = rollout(model, batch, model->encode(batch), sampled ? &first : nullptr);
      model->zero_grad();
      (advantage * stepwise.logProbability).sum().backward();
      std::vector<torch::Tensor> expected;
      for (const auto& p : model->parameters()) expected.push_back(p.grad().clone());

      const Encoding encoding = model->encode(batch);
      Rollout recorded;
      {
        torch::NoGradGuard noGrad;
        recorded = rollout(model, batch, {encoding.nodes.detach(), encoding.graph.detach()}, sampled ? &second : nullptr, true);
      }
      ASSERT_EQ(recorded.plans.size(), stepwise.plans.size());
      for (std::size_t b = 0; b < recorded.plans.size(); ++b) EXPECT_EQ(recorded.plans[b].routes, stepwise.plans[b].routes);
      const Replay steps = replay(model, batch, encoding, recorded.record);
      EXPECT_EQ(steps.logProbability.size(1), recorded.record.action.size(1));
      EXPECT_TRUE(torch::allclose(steps.logProbability.sum(1), stepwise.logProbability.detach(), 1e-4, 1e-4))
          << steps.logProbability.sum(1) << stepwise.logProbability;
      EXPECT_EQ(steps.logProbability[2].abs().sum().item<float>(), 0.0f);  // the empty instance
      model->zero_grad();
      (advantage * steps.logProbability.sum(1)).sum().backward();
      const auto params = model->parameters();
      for (std::size_t i = 0; i < params.size(); ++i)
        EXPECT_TRUE(torch::allclose(params[i].grad(), expected[i], 1e-3, 1e-5)) << "parameter " << i << " sampled " << sampled << " local term " << static_cast<int>(c.localTerm);
      // Every row's entropy is positive on its real steps and 0 once finished.
      EXPECT_TRUE((steps.entropy() >= -1e-6).all().item<bool>());
      EXPECT_EQ((steps.entropy() * (1.0 - steps.active)).abs().sum().item<float>(), 0.0f);
    }
  }
}

TEST(AtomTraining, FastRolloutRecordsWhatTheBatchedRolloutRecords) {
  torch::manual_seed(6);
  Policy model = makePolicy(smallConfig());
  model->eval();
  std::vector<Scenario> scenarios{scenario(25, 1), scenario(40, 2, true), scenario(0, 3), scenario(9, 4, true)};
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  const InstanceBatch batch = makeBatch({&problems[0], &problems[1], &problems[2], &problems[3]}, model->config(), torch::kCPU);
  torch::NoGradGuard noGrad;
  const Encoding encoding = model->encode(batch);
  const Rollout batched = rollout(model, batch, encoding, nullptr, true), fast = openDecoding(model, batch, encoding)->decode({.record = true});
  for (std::size_t b = 0; b < batched.plans.size(); ++b) EXPECT_EQ(fast.plans[b].routes, batched.plans[b].routes) << b;
  EXPECT_TRUE(torch::allclose(fast.flightMetres, batched.flightMetres, 1e-12, 1e-9));
  const DecodeRecord &a = fast.record, &e = batched.record;
  EXPECT_TRUE(torch::equal(a.current, e.current));
  EXPECT_TRUE(torch::equal(a.action, e.action));
  EXPECT_TRUE(torch::equal(a.active, e.active));
  EXPECT_TRUE(torch::equal(a.mask, e.mask));
  EXPECT_TRUE(torch::allclose(a.storage, e.storage, 0.0, 1e-12));
  EXPECT_TRUE(torch::allclose(a.battery, e.battery, 0.0, 1e-12));
  // A sampled fast decode replays to finite log-probabilities of plans the verifier accepts.
  Rng rng(4);
  const Rollout sampled = openDecoding(model, batch, encoding)->decode({.rng = &rng, .record = true});
  const Replay steps = replay(model, batch, encoding, sampled.record);
  EXPECT_TRUE(torch::isfinite(steps.logProbability).all().item<bool>());
  EXPECT_LT(steps.logProbability.sum().item<float>(), 0.0f);
  for (std::size_t b = 0; b < sampled.plans.size(); ++b) EXPECT_TRUE(verifyPlan(scenarios[b], sampled.plans[b]).ok()) << b;

  // K samples per instance: replaying with keys shared per instance equals replaying the
  // K-fold repeated encoding.
  const std::int64_t K = 3;
  std::vector<const ProblemData*> repeated;
  for (const ProblemData& p : problems) repeated.insert(repeated.end(), K, &p);
  const InstanceBatch rows = makeBatch(repeated, model->config(), torch::kCPU);
  const Encoding expanded{encoding.nodes.repeat_interleave(K, 0), encoding.graph.repeat_interleave(K, 0)};
  Rng many(9);
  const Rollout k = openDecoding(model, rows, expanded)->decode({.rng = &many, .record = true});
  ASSERT_EQ(k.plans.size(), problems.size() * K);
  // Decoding each instance K times from its own keys gives exactly the repeated batch's rows.
  Rng again(9);
  const Rollout perInstance = openDecoding(model, batch, encoding)->decode({.samples = K, .rng = &again, .record = true});
  for (std::size_t r = 0; r < k.plans.size(); ++r) EXPECT_EQ(perInstance.plans[r].routes, k.plans[r].routes) << r;
  EXPECT_TRUE(torch::equal(perInstance.record.mask, k.record.mask));
  EXPECT_TRUE(torch::equal(perInstance.record.action, k.record.action));
  EXPECT_TRUE(torch::equal(perInstance.flightMetres, k.flightMetres));
  const Replay shared = replay(model, batch, encoding, k.record, K), full = replay(model, rows, expanded, k.record);
  EXPECT_TRUE(torch::allclose(shared.logProbability, full.logProbability, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(shared.entropy(), full.entropy(), 1e-5, 1e-6));
}

TEST(AtomDecoding, ForcedReturnsNeverChooseTheDepotWhileAnIotdFits) {
  ModelConfig c = smallConfig();
  c.returns = ReturnRule::Forced;
  torch::manual_seed(5);
  Policy model = makePolicy(c);
  model->eval();
  torch::NoGradGuard noGrad;
  int returns = 0;
  for (std::uint64_t k = 0; k < 6; ++k) {
    const Scenario s = scenario(30 + 10 * k, 70 + k, /*tight=*/true);
    const ProblemData p(s);
    const InstanceBatch batch = makeBatch({&p}, c, torch::kCPU);
    const Encoding e = model->encode(batch);
    Rng rng(k);
    const Rollout sampled = rollout(model, batch, e, &rng, /*record=*/true);
    const auto mask = sampled.record.mask[0], action = sampled.record.action[0], current = sampled.record.current[0];
    for (std::int64_t t = 0; t < action.size(0); ++t) {
      if (action[t].item<std::int64_t>() != 0 || current[t].item<std::int64_t>() == 0) continue;
      ++returns;
      EXPECT_FALSE(mask[t].narrow(0, 1, mask.size(1) - 1).any().item<bool>()) << "instance " << k << " step " << t;
    }
    // Planned, the decode is split where its order says: verified, never above the raw decode.
    const Plan raw = rollout(model, batch, e, nullptr).plans[0];
    const Plan planned = decodeBest(model, p, {}, torch::kCPU);
    EXPECT_TRUE(verifyPlan(s, evaluatePlan(p, planned)).ok());
    EXPECT_LE(evaluatePlan(p, planned).totalEnergyJ, evaluatePlan(p, raw).totalEnergyJ * (1.0 + 1e-12));
  }
  EXPECT_GT(returns, 6);  // the tight UAV returns often: the rule was exercised
}

TEST(AtomDecoding, ImpliedReturnsGoThroughTheDepotExactlyWhenTheChoiceDoesNotFit) {
  ModelConfig c = smallConfig();
  c.returns = ReturnRule::Implied;
  torch::manual_seed(6);
  Policy model = makePolicy(c);
  model->eval();
  torch::NoGradGuard noGrad;
  int implied = 0;
  for (std::uint64_t k = 0; k < 6; ++k) {
    const Scenario s = scenario(30 + 10 * k, 90 + k, /*tight=*/true);
    const ProblemData p(s);
    const InstanceBatch batch = makeBatch({&p}, c, torch::kCPU);
    const Encoding e = model->encode(batch);
    Rng rng(k);
    DecodeState state(batch);
    // Sampled by hand so that each step's state is seen: the depot is chosen only at the end,
    // and a choice goes through the depot iff the paper's mask would not have allowed it.
    while (!state.allDone()) {
      const torch::Tensor mask = state.mask()[0];
      const std::int64_t unserved = mask.narrow(0, 1, p.size()).sum().item<std::int64_t>();
      EXPECT_EQ(mask[0].item<bool>(), unserved == 0);
      std::vector<std::int64_t> candidates;
      for (std::int64_t i = 0; i < mask.size(0); ++i)
        if (mask[i].item<bool>()) candidates.push_back(i);
      const std::int64_t pick = candidates[static_cast<std::size_t>(rng.below(candidates.size()))];
      const int here = static_cast<int>(state.current()[0].item<std::int64_t>());
      const Point from = here == 0 ? s.depot : p.position(static_cast<std::size_t>(here - 1));
      const bool fits = pick == 0 || (p.dataBits(static_cast<std::size_t>(pick - 1)) <= state.storageShare()[0].item<double>() * p.storageBits() * (1 + 1e-12) &&
                                      state.batteryShare()[0].item<double>() * p.batteryJ() -
                                              p.flightJoulesPerMetre() * (s.distance(from, p.position(static_cast<std::size_t>(pick - 1))) +
                                                                          s.distance(p.position(static_cast<std::size_t>(pick - 1)), s.depot)) -
                                              p.hoverEnergy(static_cast<std::size_t>(pick - 1)) >= -1e-6);
      state.step(torch::tensor({pick}, torch::kInt64));
      const bool via = state.returnsBefore().back()[0].item<bool>();
      if (here != 0) {
        EXPECT_EQ(via, !fits) << "instance " << k << " IoTD " << pick;
      }
      implied += via;
    }
    const Plan plan = sequenceToPlan(state.actions(), state.returnsBefore(), 0);
    const Verification v = verifyPlan(s, plan);
    ASSERT_TRUE(v.ok()) << v.violations.front();
    EXPECT_NEAR(state.flownMetres()[0].item<double>(), evaluatePlan(p, plan).totalDistanceM, 1e-6);
    // The model's own decodes: the fast path agrees with the batched one (also a variant of
    // decoderVariants), and planned they are split, verified and never above the raw decode.
    const Plan raw = rollout(model, batch, e, nullptr).plans[0];
    EXPECT_TRUE(verifyPlan(s, raw).ok());
    const Plan planned = decodeBest(model, p, {}, torch::kCPU);
    EXPECT_TRUE(verifyPlan(s, evaluatePlan(p, planned)).ok());
    EXPECT_LE(evaluatePlan(p, planned).totalEnergyJ, evaluatePlan(p, raw).totalEnergyJ * (1.0 + 1e-12));
  }
  EXPECT_GT(implied, 6);
}

class ModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("autowpt-model-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string file(const char* name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(ModelFileTest, WeightsThatAreNotFiniteAreRefusedNamingTheTensor) {
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    torch::manual_seed(8);
    Policy model = makePolicy(smallConfig());
    const auto parameters = model->named_parameters();
    const std::string name = parameters.begin()->key();
    {
      torch::NoGradGuard noGrad;
      parameters.begin()->value().view(-1)[0] = bad;
    }
    saveModel(model, file("bad.pt"));
    try {
      loadModel(file("bad.pt"), torch::kCPU);
      ADD_FAILURE() << "a model with " << bad << " loaded";
    } catch (const InputError& error) {
      const std::string what = error.what();
      EXPECT_NE(what.find(file("bad.pt") + ": weights: "), std::string::npos) << what;
      EXPECT_NE(what.find("not finite"), std::string::npos) << what;
      EXPECT_NE(what.find(name), std::string::npos) << what;
    }
    // As a user runs it: one line and exit 2, not a crash.
    const Scenario s = scenario(20, 3);
    const std::string scenarioFile = file("s.json");
    std::ofstream(scenarioFile) << io::writeScenarioJson(s);
    const std::string command = std::string(AUTOWPT_BINARY) + " plan " + scenarioFile + " --solver atom --model " + file("bad.pt") + " > /dev/null 2>&1";
    const int status = std::system(command.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status;
  }
}

TEST_F(ModelFileTest, SaveThenLoadGivesBitIdenticalOutputs) {
  torch::manual_seed(8);
  ModelConfig c = smallConfig();
  c.pooling = Pooling::Max;
  c.glimpseHeads = 2;
  Policy model = makePolicy(c);
  saveModel(model, file("m.pt"));
  Policy loaded = loadModel(file("m.pt"), torch::kCPU);
  EXPECT_EQ(loaded->config(), c);
  const Scenario s = scenario(50, 3);
  const ProblemData p(s);
  torch::NoGradGuard noGrad;
  model->eval();
  loaded->eval();
  const InstanceBatch batch = makeBatch({&p}, c, torch::kCPU);
  const Encoding a = model->encode(batch), b = loaded->encode(batch);
  EXPECT_TRUE(torch::equal(a.nodes, b.nodes));
  EXPECT_TRUE(torch::equal(a.graph, b.graph));
  EXPECT_TRUE(torch::equal(rollout(model, batch, a, nullptr).logProbability, rollout(loaded, batch, b, nullptr).logProbability));
}

TEST(ModelConfigFile, RefusesOptionsOfAFeatureThatIsOffAndModelSetDropsThem) {
  // Found by fuzzing the config reader: {"esf_decoder": false} without esf_n_train read, but
  // writing it back lost the option. Such options are refused; switching a feature off with
  // `model set` drops its options.
  for (const char* json : {R"({"esf_decoder": false})", R"({"local_k": 20})", R"({"local_term": "none", "local_weight": 2})",
                           R"({"sparse_from_n": 3000})", R"({"sparse_k": 0, "sparse_from_n": 3000})"})
    EXPECT_THROW(readModelConfig(json, "c.json"), InputError) << json;
  const ModelConfig on = readModelConfig(R"({"local_term": "log", "local_k": 20, "esf_n_train": 250, "esf_decoder": false,
                                             "sparse_k": 64, "sparse_from_n": 5000})", "c.json");
  EXPECT_EQ(readModelConfig(writeModelConfig(on), "again"), on);
  const ModelConfig off = withAssignments(on, {"local_term=none", "esf_n_train=0", "sparse_k=0"}, "model set");
  EXPECT_EQ(off.localTerm, LocalTerm::None);
  EXPECT_EQ(off.esfTrainN, 0);
  EXPECT_EQ(off.sparseK, 0);
  EXPECT_EQ(readModelConfig(writeModelConfig(off), "again"), off);
  EXPECT_THROW(withAssignments(on, {"sparse_k=0", "sparse_from_n=100"}, "model set"), InputError);
}

TEST_F(ModelFileTest, ModelSetKeepsEveryWeightAndAddsTheDecodeTimeOptions) {
  torch::manual_seed(9);
  Policy model = makePolicy(smallConfig());
  saveModel(model, file("old.pt"));
  reconfigureModelFile(file("old.pt"), {"local_term=log", "local_k=7", "local_weight=2.5", "esf_n_train=250"}, file("new.pt"));
  Policy changed = loadModel(file("new.pt"), torch::kCPU);
  EXPECT_EQ(changed->config().localTerm, LocalTerm::Log);
  EXPECT_EQ(changed->config().localK, 7);
  EXPECT_EQ(changed->config().esfTrainN, 250);
  EXPECT_FLOAT_EQ(changed->decoder->localWeight().item<float>(), 2.5f);
  const auto before = model->named_parameters();
  for (const auto& p : changed->named_parameters())
    if (p.key() != "decoder.local_weight") {
      EXPECT_TRUE(torch::equal(p.value(), *before.find(p.key()))) << p.key();
    }
  // Switched off again: the original config and weights, and old-style files stay as they were.
  reconfigureModelFile(file("new.pt"), {"local_term=none", "esf_n_train=0"}, file("back.pt"));
  EXPECT_EQ(loadModel(file("back.pt"), torch::kCPU)->config(), smallConfig());
  EXPECT_EQ(writeModelConfig(smallConfig()).find("local"), std::string::npos);
  EXPECT_THROW(reconfigureModelFile(file("old.pt"), {"embedding_dim=64"}, file("x.pt")), InputError);
  EXPECT_THROW(reconfigureModelFile(file("old.pt"), {"local_term=cubic"}, file("x.pt")), InputError);
}

TEST_F(ModelFileTest, RefusesTruncatedForeignAndMismatchedFiles) {
  torch::manual_seed(8);
  Policy model = makePolicy(smallConfig());
  saveModel(model, file("m.pt"));
  const auto size = std::filesystem::file_size(file("m.pt"));
  std::filesystem::copy_file(file("m.pt"), file("cut.pt"));
  std::filesystem::resize_file(file("cut.pt"), size / 2);
  EXPECT_THROW(loadModel(file("cut.pt"), torch::kCPU), InputError);
  std::ofstream(file("text.pt")) << "not a model";
  EXPECT_THROW(loadModel(file("text.pt"), torch::kCPU), InputError);
  EXPECT_THROW(loadModel(file("missing.pt"), torch::kCPU), InputError);

  // Weights of one config under the config of another.
  torch::serialize::OutputArchive archive;
  archive.write("autowpt.format_version", torch::tensor({kModelFormatVersion}, torch::kInt64));
  ModelConfig bigger = smallConfig();
  bigger.embeddingDim = 64;
  archive.write("autowpt.config", c10::IValue(writeModelConfig(bigger)));
  model->save(archive);
  archive.save_to(file("mismatch.pt"));
  try {
    loadModel(file("mismatch.pt"), torch::kCPU);
    ADD_FAILURE() << "loaded weights that do not fit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("do not fit the model config"), std::string::npos) << e.what();
  }

  torch::serialize::OutputArchive future;
  future.write("autowpt.format_version", torch::tensor({kModelFormatVersion + 1}, torch::kInt64));
  future.save_to(file("future.pt"));
  try {
    loadModel(file("future.pt"), torch::kCPU);
    ADD_FAILURE() << "loaded a file of another version";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not supported"), std::string::npos) << e.what();
  }
}

TEST_F(ModelFileTest, AveragingWeightsGivesTheirMeanAndRefusesOtherConfigs) {
  torch::manual_seed(5);
  Policy a = makePolicy(smallConfig()), b = makePolicy(smallConfig()), c = makePolicy(smallConfig());
  saveModel(a, file("a.pt"));
  saveModel(b, file("b.pt"));
  saveModel(c, file("c.pt"));
  averageModelFiles({file("a.pt"), file("b.pt"), file("c.pt")}, file("mean.pt"));
  const Policy mean = loadModel(file("mean.pt"), torch::kCPU);
  EXPECT_EQ(mean->config(), smallConfig());
  const auto pa = a->named_parameters(), pb = b->named_parameters(), pc = c->named_parameters();
  for (const auto& p : mean->named_parameters()) {
    const torch::Tensor expected = (*pa.find(p.key()) + *pb.find(p.key()) + *pc.find(p.key())) / 3.0;
    EXPECT_TRUE(torch::allclose(p.value(), expected, 1e-6, 1e-7)) << p.key();
  }
  ModelConfig other = smallConfig();
  other.embeddingDim = 16;
  Policy d = makePolicy(other);
  saveModel(d, file("d.pt"));
  EXPECT_THROW(averageModelFiles({file("a.pt"), file("d.pt")}, file("bad.pt")), InputError);
  EXPECT_THROW(averageModelFiles({file("a.pt"), file("missing.pt")}, file("bad.pt")), InputError);
  EXPECT_THROW(averageModelFiles({file("a.pt")}, file("bad.pt")), InputError);
  EXPECT_FALSE(std::filesystem::exists(file("bad.pt")));
}

}  // namespace
}  // namespace autowpt::neural
