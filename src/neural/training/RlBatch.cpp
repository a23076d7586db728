#include "neural/training/RlBatch.h"

#include <algorithm>

#include "generate/Generator.h"

namespace autowpt::neural {

BaselineOutput rlBatchLoss(const RlBatch& in, torch::Tensor& reward) {
  const TrainingConfig& config = in.config;
  const int batchIndex = in.batchIndex, first = in.first, last = in.last;
  // What the whole batch shares, from its own stream (the same on every rank).
  Rng shared(streamSeed(config.seed, in.epoch, batchIndex, 0));
  const int n = config.minN + static_cast<int>(shared.below(static_cast<std::uint64_t>(config.maxN - config.minN + 1)));
  auto settings = presetAt(config.preset, config.overrides, n);
  // Varied UAVs, one draw per batch (drawn only when asked, so other runs keep their streams).
  if (config.batteryMaxMah > 0.0)
    settings.uav.batteryMah = config.batteryMinMah + (config.batteryMaxMah - config.batteryMinMah) * shared.uniform();
  if (config.storageSpread > 0.0) settings.uav.storageMb *= 1.0 + config.storageSpread * (2.0 * shared.uniform() - 1.0);
  // This rank's instances of the global batch, each with its own stream: the instance, its
  // multi-start IoTDs and its samples.
  std::vector<Rng> instanceRngs;
  std::vector<Scenario> scenarios;
  for (int i = first; i < last; ++i) {
    instanceRngs.emplace_back(streamSeed(config.seed, in.epoch, batchIndex, i + 1));
    scenarios.push_back(generate::generateScenario(settings, instanceRngs.back().next()));
  }
  const int size = last - first;
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  for (const auto& p : problems) pointers.push_back(&p);
  const InstanceBatch batch = makeBatch(pointers, config.model, in.device);

  // Each instance is encoded once and sampled K times (rows b·K + k): the encoder, most of a
  // step's work, is shared by the K plans.
  // With multi-start, the K rows of an instance start at K distinct IoTDs (rows b·K + k): drawn at
  // random, or the K the policy rates highest at the first step (start_choice top).
  const std::int64_t K = config.starts > 0 ? std::max<std::int64_t>(1, std::min<std::int64_t>(n, config.starts))
                                            : config.samplesPerInstance;
  const Encoding encoding = in.actor->encode(batch);
  std::vector<std::int64_t> starts;
  if (config.starts > 0 && config.startChoice == "top") {
    torch::NoGradGuard noGrad;
    const Encoding fixed{encoding.nodes.detach(), encoding.graph.detach()};
    const std::vector<std::vector<std::int64_t>> top = firstStepRankings(in.actor, batch, fixed, static_cast<int>(K));
    for (int b = 0; b < size && n > 0; ++b) {
      starts.insert(starts.end(), top[static_cast<std::size_t>(b)].begin(), top[static_cast<std::size_t>(b)].end());
      starts.resize(static_cast<std::size_t>((b + 1) * K), top[static_cast<std::size_t>(b)].front());  // fewer allowed than K: the best again
    }
  } else if (config.starts > 0) {
    std::vector<std::int64_t> nodes(static_cast<std::size_t>(n));
    for (int b = 0; b < size && n > 0; ++b) {
      for (std::int64_t i = 0; i < n; ++i) nodes[static_cast<std::size_t>(i)] = i + 1;
      for (std::int64_t k = 0; k < K; ++k) {  // a partial Fisher–Yates shuffle
        const auto pick = k + static_cast<std::int64_t>(instanceRngs[static_cast<std::size_t>(b)].below(static_cast<std::uint64_t>(n - k)));
        std::swap(nodes[static_cast<std::size_t>(k)], nodes[static_cast<std::size_t>(pick)]);
        starts.push_back(nodes[static_cast<std::size_t>(k)]);
      }
    }
  }
  if (config.starts > 0 && n == 0) starts.assign(static_cast<std::size_t>(size * K), -1);  // nothing to start at
  const std::vector<std::int64_t>* forced = starts.empty() ? nullptr : &starts;
  // Sample without gradients (the fast path where it can), then recompute every step's
  // log-probability in one batched pass: the same gradient as back-propagating through the
  // step loop, far less autograd work.
  const Encoding fixed{encoding.nodes.detach(), encoding.graph.detach()};
  // One session: the samples and tenma's greedy references decode on one path, from the same
  // projected keys.
  const std::unique_ptr<DecodeSession> decodes = openDecoding(in.actor, batch, fixed);
  const Rollout sampled = decodes->decode({.samples = K, .instanceRngs = &instanceRngs, .forcedFirst = forced, .record = true});
  const Replay perStep = replay(in.actor, batch, encoding, sampled.record, K);
  // A forced first step was not the policy's choice: it takes no part in the gradient.
  const torch::Tensor logProbability =
      forced ? perStep.logProbability.narrow(1, 1, std::max<std::int64_t>(0, perStep.logProbability.size(1) - 1)).sum(1)
             : perStep.logProbability.sum(1);
  reward = planReward(batch, sampled.flightMetres, K);
  // The global batch's mean reward (reinforce's moving average follows it): one process's own.
  double meanReward = reward.mean().item<double>();
  if (in.ranks.worldSize() > 1 && config.trainer == "reinforce") {
    std::vector<torch::Tensor> sum{torch::tensor({meanReward * size, static_cast<double>(size)}, torch::kFloat64)};
    in.ranks.allReduceSum(sum);
    meanReward = sum[0][0].item<double>() / sum[0][1].item<double>();
  }
  return in.baseline.evaluate({in.actor, batch, encoding, K, sampled, perStep, logProbability, reward, forced, *decodes, meanReward});
}

}  // namespace autowpt::neural
