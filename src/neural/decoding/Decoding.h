#pragma once
// Decoding strategies (docs/model.md): greedy, sampling best of K, the 8 symmetric transforms of the
// square, and both together; the plan of least total energy wins.

#include <torch/torch.h>

#include <string>
#include <vector>

#include "neural/policies/Policy.h"
#include "planning/DecodeOptions.h"
#include "system/Random.h"

namespace autowpt::neural {

using planning::DecodeOptions;
using planning::parseDecode;

struct Rollout {
  std::vector<Plan> plans;      ///< one per row
  torch::Tensor logProbability; ///< (R,) Σ_t log p(π_t), differentiable unless under NoGradGuard; undefined on the fast path
  torch::Tensor flightMetres;   ///< (R,) float64, total flight length of each plan
  DecodeRecord record;          ///< filled when asked for
};

/// Where decoding runs: the allocation-free CPU path (FastDecoder.h) when the device is the CPU
/// and the policy's decoder has a row path, else the batched step loop. The one place that
/// chooses.
bool useFastPath(Policy& policy, torch::Device device);

/// The instances `index` of `batch` (repeats allowed) as a batch for decoding: every
/// environment tensor is picked; the graph's edges are not (such a batch is not encoded).
InstanceBatch selectRows(const InstanceBatch& batch, const std::vector<std::int64_t>& index);
/// The rows of `batch` each repeated K times (row b·K + k is instance b), for decoding: every
/// environment tensor is repeated; the graph's edges are not (a repeated batch is not encoded).
InstanceBatch repeatForDecoding(const InstanceBatch& batch, std::int64_t K);

/// The batched step loop: decodes each instance of `batch` K times (rows b·K + k) from its one
/// `encoding`. Greedy when `rng` is null, else samples with it; `record` keeps what `replay`
/// needs; `forcedFirst` (B·K,) long, optional: row r's first action is that node when ≥ 1.
/// `instanceRngs` (B generators, optional): samples instance b's rows with its own generator
/// instead of `rng`, so an instance's samples do not depend on the others in the batch (data-
/// parallel training splits a batch over ranks and must draw what one process would).
Rollout rollout(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, Rng* rng, bool record = false,
                const torch::Tensor& forcedFirst = {}, std::int64_t K = 1, std::vector<Rng>* instanceRngs = nullptr);

/// The same without gradients, on the fast path when useFastPath allows (else the batched
/// loop): logProbability is left undefined (use `replay`). Sampling draws differently on the
/// two paths, so the same seed gives other samples. `forcedFirst` (B·K entries, optional).
/// `context` (optional): the decoder already started on `batch` and `encoding` with one row per
/// instance, so that several decodes of one encoding project its keys once (fast path only).
Rollout decodeRows(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, Rng* rng, bool record = false,
                   std::int64_t K = 1, const std::vector<std::int64_t>* forcedFirst = nullptr,
                   const DecodeContext* context = nullptr, std::vector<Rng>* instanceRngs = nullptr);

/// The K IoTDs (node numbers ≥ 1) the policy rates highest at the first step of instance b,
/// best first (fewer when the instance has fewer). `context`: started on `batch` with one row
/// per instance; the fast path needs it, the batched one starts its own (a step advances it).
std::vector<std::int64_t> firstStepRanking(Policy& policy, const InstanceBatch& batch, const Encoding& encoding,
                                           const DecodeContext* context, std::int64_t b, int K);
/// The same for every instance of `batch` at once (one batched step; training's top-K starts).
std::vector<std::vector<std::int64_t>> firstStepRankings(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, int K);
/// (B, nodes) float32 on the CPU: every row's first-step log-probabilities (−inf where masked),
/// from a fresh context (a step advances a recurrent decoder's state). One batched step.
torch::Tensor firstStepLogProbabilities(Policy& policy, const InstanceBatch& batch, const Encoding& encoding);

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

/// Greedy, route by route: after each return to the depot the IoTDs left are a new instance (the
/// next UAV starts full), so each UAV's route is the first route of a greedy decode of the IoTDs
/// still unserved, encoded afresh in the whole instance's frame (the first route is plain
/// greedy's). One encoding per UAV; `firstRoute`, the first route of the view's greedy plan when
/// the caller has it, saves the first.
Plan decodeRouteByRoute(Policy& policy, const ProblemData& problem, SquareTransform view, torch::Device device,
                        const Route* firstRoute = nullptr);

/// Plans one instance with the chosen strategy, without gradients. With sampling, each view's
/// greedy plan joins the candidates, so `sample:K` and `aug:K` are never worse than greedy and aug;
/// with `reencode` each view's decodeRouteByRoute plan joins them too.
Plan decodeBest(Policy& policy, const ProblemData& problem, const DecodeOptions& options, torch::Device device);

/// +resolve on its own: improves `plan` by re-planning groups of neighbouring routes with the
/// model (decoded with `options`, its resolve fields giving the budget); never worse. Without
/// sampling it stops early once no group can change (the budget's remaining iterations would
/// decode what they decoded before); `groupsDecoded` (optional): how many groups it decoded.
Plan resolveRoutes(Policy& policy, const ProblemData& problem, Plan plan, const DecodeOptions& options, torch::Device device,
                   int* groupsDecoded = nullptr);

}  // namespace autowpt::neural
