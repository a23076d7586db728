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
  /// Each view's greedy plan is also decoded route by route (decodeRouteByRoute) and joins the
  /// candidates.
  bool reencode = false;
  /// K > 0: per view, K greedy plans each forced to start at another IoTD (the K the policy
  /// rates highest at the first step, so its own greedy plan is one of them).
  int multistart = 0;
  /// Neural improvement after the plan is built (+resolve:T or +resolve:Xs): T times (or for X
  /// seconds) a random route and the routes whose centroids lie nearest it (about 100 IoTDs
  /// together) are planned again as an instance of their own with the same decode, kept only
  /// when their energy drops.
  int resolveIterations = 0;
  double resolveSeconds = 0.0;
  std::uint64_t seed = 1;
};

/// "greedy", "sample:K", "aug", "aug:K" or "multistart:K", then optionally "+multistart:K"
/// (after sample/aug), "+reencode" and "+resolve:T" or "+resolve:Xs", in this order (e.g.
/// "aug+multistart:16+reencode", "aug+resolve:30"); throws InputError naming --decode otherwise.
DecodeOptions parseDecode(const std::string& text);

/// What a decode saw before each of its T steps, so that its log-probabilities can be
/// recomputed later in one batched pass with gradients (`replay`) instead of step by step.
struct DecodeRecord {
  torch::Tensor current;  ///< (B, T) long, the node before step t (0 at t = 0)
  torch::Tensor storage;  ///< (B, T) float64, C_t / C_max before step t
  torch::Tensor battery;  ///< (B, T) float64, E_t / E_max before step t
  torch::Tensor mask;     ///< (B, T, n) bool, the action mask at step t
  torch::Tensor action;   ///< (B, T) long, the node chosen at step t (0 once finished)
  torch::Tensor active;   ///< (B, T) bool, rows not finished before step t
};

struct Rollout {
  std::vector<Plan> plans;      ///< one per batch row
  torch::Tensor logProbability; ///< (B,) Σ_t log p(π_t), differentiable unless under NoGradGuard
  torch::Tensor flightMetres;   ///< (B,) float64, total flight length of each plan
  DecodeRecord record;          ///< filled when asked for
};

/// Decodes every row of `batch` with node embeddings `encoding` (rows aligned with the batch).
/// Greedy when `rng` is null, else samples with it; `record` keeps what `replay` needs.
/// `forcedFirst` (B,) long, optional: row b's first action is that node when ≥ 1 (multi-start).
Rollout rollout(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding, Rng* rng, bool record = false,
                const torch::Tensor& forcedFirst = {});

/// The same as `rollout` without gradients on the CPU, one row at a time through the
/// allocation-free decoder (FastDecoder.h); logProbability is left undefined (use `replay`).
/// Sampling draws differently from `rollout`'s sampler, so the same seed gives other samples.
/// With `samplesPerInstance` = K each instance is decoded K times from its one set of keys;
/// the result has B·K rows, row b·K + k (as `replay` with rowsPerInstance = K expects).
/// `forcedFirst` (B·K entries, optional): each row's first action when ≥ 1 (multi-start).
Rollout rolloutFast(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding, Rng* rng, bool record = false,
                    std::int64_t samplesPerInstance = 1, const std::vector<std::int64_t>* forcedFirst = nullptr);

/// The K IoTDs (node numbers ≥ 1) the policy rates highest at the first step of row b, best
/// first (fewer when the instance has fewer). `cache` from model->decoder->precompute.
std::vector<std::int64_t> firstStepRanking(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding,
                                           const DecoderCache& cache, std::int64_t b, int K);

/// Per-step figures of a recorded decode, all T steps at once (teacher forcing).
struct Replay {
  torch::Tensor state;           ///< (B, T, 2d + 2) decoder states h_s(t)
  torch::Tensor logProbability;  ///< (B, T) log p(π_t), 0 where the row had finished
  torch::Tensor entropy;         ///< (B, T) entropy of each step's distribution, 0 where finished
  torch::Tensor active;          ///< (B, T) float, 1 for rows not yet finished
};

/// Recomputes the log-probabilities of a recorded decode under the model's current weights,
/// differentiably, as T parallel queries rather than T sequential steps: the same values the
/// step-by-step rollout gives (a test), at a fraction of the autograd work.
/// With `rowsPerInstance` = K, the record's rows are K decodes of each instance of `encoding`
/// (row b·K + k), and the keys are projected once per instance.
/// `batch` is the encoded batch (its coordinates give the local term, its sizes ESF).
Replay replay(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding, const DecodeRecord& record,
              std::int64_t rowsPerInstance = 1);

/// Greedy, route by route: after each return to the depot the IoTDs left are a new instance (the
/// next UAV starts full), so each UAV's route is the first route of a greedy decode of the IoTDs
/// still unserved, encoded afresh in the whole instance's frame (the first route is plain
/// greedy's). One encoding per UAV; `firstRoute`, the first route of the view's greedy plan when
/// the caller has it, saves the first.
Plan decodeRouteByRoute(AtomModel& model, const ProblemData& problem, SquareTransform view, torch::Device device,
                        const Route* firstRoute = nullptr);

/// Plans one instance with the chosen strategy, without gradients. With sampling, each view's
/// greedy plan joins the candidates, so `sample:K` and `aug:K` are never worse than greedy and aug;
/// with `reencode` each view's decodeRouteByRoute plan joins them too.
Plan decodeBest(AtomModel& model, const ProblemData& problem, const DecodeOptions& options, torch::Device device);

/// +resolve on its own: improves `plan` by re-planning groups of neighbouring routes with the
/// model (decoded with `options`, its resolve fields giving the budget); never worse.
Plan resolveRoutes(AtomModel& model, const ProblemData& problem, Plan plan, const DecodeOptions& options, torch::Device device);

}  // namespace autowpt::neural
