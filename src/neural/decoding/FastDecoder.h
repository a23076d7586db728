#pragma once
// The inference decoder for the CPU: the same computation as the batched step loop
// (DecodeState + the decoder's step), one instance at a time, with every buffer allocated once.
// The environment is core's RowEnvironment (of which DecodeState is the batched form), the
// pointer's local term is here, and the scores come from the decoder's RowScorer (Policy.h), a
// handful of BLAS matrix–vector products over the rows still active (O(N·d) per step, no per-step tensors). GPU decoding, and decoders without
// a row path, use the batched rollout; CPU training decodes here without gradients and replays
// the recorded steps batched (Decoding.h).

#include <vector>

#include "neural/policies/Policy.h"
#include "system/Random.h"

namespace autowpt::neural {

/// What one row's decode saw before each step (for DecodeRecord), node-indexed.
struct RowTrace {
  std::vector<std::int64_t> current, action;  ///< per step
  std::vector<double> storage, battery;       ///< per step, shares before the step
  std::vector<char> mask;                     ///< steps × n (this row's nodes, depot first)
};

/// How one row is decoded.
struct RowDecode {
  Rng* rng = nullptr;                 ///< null: greedy; else sampling
  double* flightMetres = nullptr;     ///< gets the plan's flight length
  RowTrace* trace = nullptr;          ///< gets every step
  bool firstRouteOnly = false;        ///< stop when the first UAV is back at the depot
  std::int64_t forcedFirst = -1;      ///< ≥ 1: that IoTD is the first action (multi-start; it must be allowed)
  /// Set: nothing is decoded, it gets the first step's scores u_j (+ w·b_j) per node (−inf
  /// where not allowed) and the plan is empty.
  std::vector<float>* firstStepScores = nullptr;
};

/// Decodes instance `b` of `batch` with the decoder context `context` (started with one row
/// per instance; the decoder must have a row path). Returns the plan. Throws if decoding gets
/// stuck.
Plan decodeRowFast(Policy& policy, const InstanceBatch& batch, const DecodeContext& context, std::int64_t b,
                   const RowDecode& how = {});

}  // namespace autowpt::neural
