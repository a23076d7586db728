#pragma once
// Decoding strategies (SPEC §3): greedy, sampling best of K, the 8 symmetric transforms of the
// square, and both together; the plan of least total energy wins.

#include <torch/torch.h>

#include <string>
#include <vector>

#include "neural/AtomModel.h"
#include "system/Random.h"

namespace autowpt::neural {

struct DecodeOptions {
  bool augment = false;  ///< decode all 8 symmetric transforms of the instance
  int samples = 0;       ///< 0: greedy; K: sample K plans (per transform)
  std::uint64_t seed = 1;
};

/// "greedy", "sample:K", "aug" or "aug:K"; throws InputError naming --decode otherwise.
DecodeOptions parseDecode(const std::string& text);

/// One decoding step, kept for per-step trainers (A2C).
struct RolloutStep {
  torch::Tensor state;           ///< (B, 2d + 2) decoder state h_s(t)
  torch::Tensor logProbability;  ///< (B,) log p(π_t), 0 for finished rows
  torch::Tensor entropy;         ///< (B,) entropy of the step's distribution
  torch::Tensor active;          ///< (B,) bool, rows not yet finished
};

struct Rollout {
  std::vector<Plan> plans;      ///< one per batch row
  torch::Tensor logProbability; ///< (B,) Σ_t log p(π_t), differentiable unless under NoGradGuard
  torch::Tensor flightMetres;   ///< (B,) float64, total flight length of each plan
  std::vector<RolloutStep> steps;  ///< filled when traced
};

/// Decodes every row of `batch` with node embeddings `encoding` (rows aligned with the batch).
/// Greedy when `rng` is null, else samples with it; `trace` keeps every step.
Rollout rollout(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding, Rng* rng, bool trace = false);

/// Plans one instance with the chosen strategy, without gradients.
Plan decodeBest(AtomModel& model, const ProblemData& problem, const DecodeOptions& options, torch::Device device);

}  // namespace autowpt::neural
