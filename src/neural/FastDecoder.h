#pragma once
// The inference decoder for the CPU: the same computation as TrajectoryDecoder + DecodeState,
// one instance at a time, with every buffer allocated once and every step a handful of BLAS
// matrix–vector products over the precomputed keys (O(N·d) per step, no per-step tensors).
// Training and GPU decoding use the differentiable batched path (rollout).

#include <vector>

#include "neural/AtomModel.h"
#include "system/Random.h"

namespace autowpt::neural {

/// Decodes row `b` of `batch` (embeddings from `encoding`, decoder keys from `cache`); greedy
/// when `rng` is null, else sampling. Returns the plan. Throws if decoding gets stuck.
Plan decodeRowFast(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding, const DecoderCache& cache,
                   std::int64_t b, Rng* rng);

}  // namespace autowpt::neural
