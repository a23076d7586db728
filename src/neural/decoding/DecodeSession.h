#pragma once
// Decoding one encoded batch without gradients: the choice between the CPU's allocation-free row
// decoder (FastDecoder.h) and the batched step loop (BatchedDecoder.h) is made here, once, when
// the session opens; every decode of the session (samples, greedy references, forced starts,
// first routes) then runs on that path. Decoding strategies (Decoding.h), training's sampling
// and baselines, and imitation's replay all decode through a session.

#include <atomic>
#include <memory>
#include <vector>

#include "neural/decoding/BatchedDecoder.h"

namespace autowpt::neural {

/// What one decode of every instance of a session's batch draws and keeps.
struct DecodeRequest {
  std::int64_t samples = 1;                 ///< K decodes per instance, rows b·K + k
  Rng* rng = nullptr;                       ///< null: greedy; else samples with it
  /// Instead of `rng`: instance b's rows sample with (*instanceRngs)[b], so that an instance's
  /// samples do not depend on the others in the batch (data-parallel training).
  std::vector<Rng>* instanceRngs = nullptr;
  /// B·K entries: row r's first action is that IoTD when ≥ 1 (multi-start).
  const std::vector<std::int64_t>* forcedFirst = nullptr;
  bool record = false;                      ///< keep what `replay` needs
};

/// An encoded batch ready to decode. It refers to the batch it was opened with, which must
/// outlive it. Sampling draws differently on the two paths, so the same seed
/// gives other samples; greedy decodes agree (a test).
class DecodeSession {
 public:
  virtual ~DecodeSession() = default;
  /// True on the CPU's row decoder.
  virtual bool fast() const = 0;
  /// Every instance `request.samples` times. The rollout's logProbability is undefined (`replay`
  /// recomputes it with gradients).
  virtual Rollout decode(const DecodeRequest& request) = 0;
  /// One greedy decode per k of instance `instances[k]` whose first action is IoTD `starts[k]`;
  /// with `stop` set the fast path ends between decodes (fewer plans).
  virtual std::vector<Plan> decodeFrom(const std::vector<std::int64_t>& instances, const std::vector<std::int64_t>& starts,
                                       const std::atomic<bool>* stop) = 0;
  /// The first route of instance b's greedy decode (the fast path stops there).
  virtual Route firstRoute(std::int64_t b) = 0;
  /// The K IoTDs the policy rates highest at instance b's first step, best first (fewer when the
  /// instance has fewer).
  virtual std::vector<std::int64_t> firstStepRanking(std::int64_t b, int K) = 0;
};

/// Which path a session decodes on.
enum class DecodePath {
  Chosen,   ///< the row decoder when the encoding is on the CPU and the policy's decoder has a row path, else the step loop
  Batched,  ///< the step loop even where the row decoder could run (differential tests)
};

/// The one dispatch.
std::unique_ptr<DecodeSession> openDecoding(Policy& policy, const InstanceBatch& batch, const Encoding& encoding,
                                            DecodePath path = DecodePath::Chosen);

}  // namespace autowpt::neural
