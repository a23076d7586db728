#pragma once
// The trainers of docs/training.md differ only in their baseline: one interface, chosen by name
// (rl4co's shape). Each turns a sampled rollout and its reward into the actor's loss and, where
// it has a critic, the critic's loss.

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "neural/decoding/Decoding.h"
#include "neural/training/TrainingConfig.h"

namespace autowpt::neural {

/// B instances, each sampled K times: sample rows are instance-major (row b·K + k).
struct BaselineInput {
  Policy& actor;
  const InstanceBatch& batch;   ///< the B instances
  const Encoding& encoding;     ///< the actor's encoding of the B instances (with gradients)
  std::int64_t samples;         ///< K, plans sampled per instance
  const Rollout& sampled;       ///< the B·K sampled plans (decoded without gradients)
  const Replay& steps;          ///< their per-step figures, (B·K, T), differentiable
  const torch::Tensor& logProbability;  ///< (B·K,) Σ_t log p(π_t) of the sampled plans, differentiable
  const torch::Tensor& reward;  ///< (B·K,) R = −flight length / S
  /// Multi-start: each row's forced first IoTD (B·K entries), else null.
  const std::vector<std::int64_t>* starts = nullptr;
  /// The session that decoded the samples, from the detached encoding: greedy references decode
  /// on its path and (on the CPU) from its projected keys.
  DecodeSession& decodes;
  /// The mean of `reward` over the global batch (data-parallel: over every rank's rows).
  double batchMeanReward = 0.0;
};

struct BaselineOutput {
  torch::Tensor actorLoss;     ///< scalar
  torch::Tensor criticLoss;    ///< scalar, undefined without a critic
  double baselineMean = 0.0;   ///< mean baseline value b (for the log)
};

class Baseline {
 public:
  virtual ~Baseline() = default;
  virtual BaselineOutput evaluate(const BaselineInput& input) = 0;
  /// The critic's parameters (empty: no critic, no critic optimizer).
  virtual std::vector<torch::Tensor> parameters() { return {}; }
  virtual void save(torch::serialize::OutputArchive& archive) const = 0;
  virtual void load(torch::serialize::InputArchive& archive) = 0;
};

/// reinforce | ac | a2c | tenma | pomo | imitation; anything else throws InputError listing the
/// known names. `stateDim`: the width of the actor's decoder state (a2c's critic input). The
/// critics see only what every policy gives (Encoding, the decoder state), never a designer's
/// internals.
std::unique_ptr<Baseline> makeBaseline(const TrainingConfig& config, std::int64_t stateDim, torch::Device device);

}  // namespace autowpt::neural
