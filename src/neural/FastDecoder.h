#pragma once
// The inference decoder for the CPU: the same computation as TrajectoryDecoder + DecodeState,
// one instance at a time, with every buffer allocated once and every step a handful of BLAS
// matrix–vector products over the precomputed keys (O(N·d) per step, no per-step tensors).
// GPU decoding and the reference path use the batched rollout; CPU training decodes here
// without gradients and replays the recorded steps batched (Decoding.h).

#include <vector>

#include "neural/AtomModel.h"
#include "system/Random.h"

namespace autowpt::neural {

/// What one row's decode saw before each step (for DecodeRecord), node-indexed.
struct RowTrace {
  std::vector<std::int64_t> current, action;  ///< per step
  std::vector<double> storage, battery;       ///< per step, shares before the step
  std::vector<char> mask;                     ///< steps × n (this row's nodes, depot first)
};

/// Decodes row `b` of `batch` (embeddings from `encoding`, decoder keys from `cache`); greedy
/// when `rng` is null, else sampling. Returns the plan; `flightMetres` (optional) gets its flight
/// length and `trace` (optional) every step. With `firstRouteOnly` it stops when the first UAV is
/// back at the depot. `forcedFirst` ≥ 1 makes that IoTD the first action (multi-start; it must be
/// allowed, as every IoTD is from the depot). With `firstStepScores` nothing is decoded: it gets
/// the first step's pointer logits u_j per node (−inf where not allowed) and the plan is empty.
/// Throws if decoding gets stuck.
Plan decodeRowFast(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding, const DecoderCache& cache,
                   std::int64_t b, Rng* rng, double* flightMetres = nullptr, RowTrace* trace = nullptr,
                   bool firstRouteOnly = false, std::int64_t forcedFirst = -1, std::vector<float>* firstStepScores = nullptr);

}  // namespace autowpt::neural
