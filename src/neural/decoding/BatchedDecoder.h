#pragma once
// The batched step loop: every row of a batch decoded together, one LibTorch step per move
// (DecodeState + the decoder's step), on any device and with gradients when asked; and its
// teacher-forced form, replay, which recomputes a recorded decode's log-probabilities in one
// pass. The CPU's allocation-free row decoder is FastDecoder.h; DecodeSession.h chooses between
// the two.

#include <torch/torch.h>

#include <vector>

#include "neural/policies/Policy.h"
#include "system/Random.h"

namespace autowpt::neural {

struct Rollout {
  std::vector<Plan> plans;      ///< one per row
  torch::Tensor logProbability; ///< (R,) Σ_t log p(π_t), differentiable unless under NoGradGuard; undefined when decoded without gradients
  torch::Tensor flightMetres;   ///< (R,) float64, total flight length of each plan
  DecodeRecord record;          ///< filled when asked for
};

/// The instances `index` of `batch` (repeats allowed) as a batch for decoding: every
/// environment tensor is picked; the graph's edges are not (such a batch is not encoded).
InstanceBatch selectRows(const InstanceBatch& batch, const std::vector<std::int64_t>& index);
/// The rows of `batch` each repeated K times (row b·K + k is instance b), for decoding: every
/// environment tensor is repeated; the graph's edges are not (a repeated batch is not encoded).
InstanceBatch repeatForDecoding(const InstanceBatch& batch, std::int64_t K);

/// Decodes each instance of `batch` K times (rows b·K + k) from its one `encoding`. Greedy when
/// `rng` is null, else samples with it; `record` keeps what `replay` needs; `forcedFirst` (B·K,)
/// long, optional: row r's first action is that node when ≥ 1. `instanceRngs` (B generators,
/// optional): samples instance b's rows with its own generator instead of `rng`, so an
/// instance's samples do not depend on the others in the batch (data-parallel training splits
/// a batch over ranks and must draw what one process would).
Rollout rollout(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, Rng* rng, bool record = false,
                const torch::Tensor& forcedFirst = {}, std::int64_t K = 1, std::vector<Rng>* instanceRngs = nullptr);

/// (B, nodes) float32 on the CPU: every row's first-step log-probabilities (−inf where masked),
/// from a fresh context (a step advances a recurrent decoder's state). One batched step.
torch::Tensor firstStepLogProbabilities(Policy& policy, const InstanceBatch& batch, const Encoding& encoding);
/// The K IoTDs (node numbers ≥ 1) of every instance of `batch` that the policy rates highest at
/// the first step, best first (one batched step; training's top-K starts).
std::vector<std::vector<std::int64_t>> firstStepRankings(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, int K);
/// The K nodes ≥ 1 of `scores` (n entries) with the highest finite scores, best first; ties to
/// the lower node, as greedy's argmax.
std::vector<std::int64_t> highestScoringIotds(const float* scores, std::int64_t n, int K);

/// Per-step figures of a recorded decode, all T steps at once (teacher forcing).
struct Replay {
  torch::Tensor state;           ///< (B, T, S) the decoder's state features (DecoderImpl::stateDim)
  torch::Tensor logProbability;  ///< (B, T) log p(π_t), 0 where the row had finished
  torch::Tensor active;          ///< (B, T) float, 1 for rows not yet finished
  torch::Tensor distribution;    ///< (B, T, n) every node's log-probability (−inf where masked); undefined when T = 0
  torch::Tensor allowed;         ///< (B, T, n) bool, the record's masks
  /// (B, T) entropy of each step's distribution, 0 where finished. On demand: three passes over
  /// (B, T, n) that only the entropy bonus needs (8 % of an imitation step at N = 300).
  torch::Tensor entropy() const;
};

/// Recomputes the log-probabilities of a recorded decode under the model's current weights,
/// differentiably, as T parallel queries rather than T sequential steps: the same values the
/// step-by-step rollout gives (a test), at a fraction of the autograd work.
/// With `rowsPerInstance` = K, the record's rows are K decodes of each instance of `encoding`
/// (row b·K + k), and the keys are projected once per instance.
/// `batch` is the encoded batch (its coordinates give the local term, its sizes ESF).
/// `targets` (R, T) long: the nodes whose log-probability logProbability holds at each step, in
/// place of the record's own actions (imitation of an expert along the policy's own decode).
Replay replay(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, const DecodeRecord& record,
              std::int64_t rowsPerInstance = 1, const torch::Tensor* targets = nullptr);

}  // namespace autowpt::neural
