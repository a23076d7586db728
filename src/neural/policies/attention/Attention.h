#pragma once
// The attention kinds of docs/model.md (ModelConfig::attention), in two roles:
//  - an encoder layer's token mixing (ATOM's encoder): msa, luong, area;
//  - a decoder's glimpse, context c = Σ_j a_j v_j over the allowed nodes (pn, gpn, and gnn when
//    its attention is not msa): msa, luong, area, additive.
// One file per kind (Msa.cpp, Luong.cpp, Area.cpp, Additive.cpp); this header has the two
// interfaces and the factories.

#include <torch/torch.h>

#include <array>
#include <memory>

#include "neural/policies/Holder.h"
#include "neural/ModelConfig.h"
#include "neural/environment/Environment.h"
#include "neural/policies/attention/AdditiveRow.h"

namespace autowpt::neural {

/// What an encoder layer is built from (the model's config gives it: of).
struct EncoderLayerOptions {
  Attention kind = Attention::Msa;  ///< msa, luong or area
  int dim = 128;                    ///< the embeddings' width d
  int feedForward = 512;            ///< the feed-forward's hidden width
  int heads = 8;                    ///< msa and area heads
  static EncoderLayerOptions of(const ModelConfig& config);
};

/// What a decoder's glimpse is built from.
struct GlimpseOptions {
  int queryDim = 0;   ///< the query's width
  int dim = 128;      ///< the node embeddings' width d
  int heads = 1;      ///< msa and area glimpse heads
  bool esf = false;   ///< scores scaled by the instance's ESF factor
  static GlimpseOptions of(int queryDim, const ModelConfig& config);
};

/// Pre-norm encoder layer: x = h + mix(LN(h)); out = x + FF(LN(x)) with a ReLU feed-forward.
/// The kinds differ only in `mix`; the norms and the feed-forward have the parameter names
/// ATOM's model files have always used.
class EncoderLayerImpl : public torch::nn::Module {
 public:
  EncoderLayerImpl(int dim, int feedForward);
  /// h: (B, n, d); padding: (B, n) bool; logitScale: (B,) ESF factors or undefined → (B, n, d)
  torch::Tensor forward(const torch::Tensor& h, const torch::Tensor& padding, const torch::Tensor& logitScale,
                        const InstanceBatch& batch);

 protected:
  /// The attended values, output projection included: (B, n, d).
  virtual torch::Tensor mix(const torch::Tensor& normed, const torch::Tensor& padding, const torch::Tensor& logitScale,
                            const InstanceBatch& batch) = 0;

 private:
  torch::nn::LayerNorm attentionNorm_{nullptr}, feedForwardNorm_{nullptr};
  torch::nn::Linear hidden_{nullptr}, back_{nullptr};
};
TORCH_MODULE(EncoderLayer);

/// softmax(q·kᵀ masked by `blocked`)·v with the queries in blocks, so the score matrix never
/// holds more than 32 Mi scores (128 MB): memory O(N·block) for very large fields (N = 10 000
/// would be 3.2 GB for 8 heads at once). q (…, n, k), keys (…, m, k), values (…, m, v), blocked
/// broadcastable to (…, n, m) → (…, n, v).
torch::Tensor attendInBlocks(const torch::Tensor& q, const torch::Tensor& keys, const torch::Tensor& values,
                             const torch::Tensor& blocked);
/// Neighbour attention: each query row i attends only to keys neighbours[b, i, :] (B, n, M)
/// int64, in blocks of query rows; q (B, H, n, dh), keys and values (B, H, m, dh) → (B, H, n, dh).
/// O(n·M) instead of O(n·m): the encoder's attention on fields far larger than it was trained on.
torch::Tensor attendNeighbours(const torch::Tensor& q, const torch::Tensor& keys, const torch::Tensor& values,
                               const torch::Tensor& neighbours);
/// The multi-head projections of an msa-style layer: qkv(h) split into q, k, v (B, H, n, dh),
/// q scaled by 1/√dh and, with ESF, by each instance's factor (on the queries: n·d values
/// rather than n² scores).
std::array<torch::Tensor, 3> multiHeadProjections(torch::nn::Linear& qkv, const torch::Tensor& h, int heads,
                                                  const torch::Tensor& logitScale);

/// A multi-head layer (msa, and area on top of it): q, k, v from one projection (`heads` heads),
/// attention over the nodes and whatever extraKeys adds, then the output projection.
class MultiHeadLayerImpl : public EncoderLayerImpl {
 public:
  explicit MultiHeadLayerImpl(const EncoderLayerOptions& options);

 protected:
  torch::Tensor mix(const torch::Tensor& h, const torch::Tensor& padding, const torch::Tensor& logitScale,
                    const InstanceBatch& batch) override;
  /// More keys and values beside the nodes' (area: the areas'): k, v (B, H, n, dh) and the
  /// keys' mask `blocked` (B, n) are extended in place. Nothing by default.
  virtual void extraKeys(torch::Tensor& /*k*/, torch::Tensor& /*v*/, torch::Tensor& /*blocked*/, const InstanceBatch&) {}

 private:
  int heads_;
  torch::nn::Linear qkv_{nullptr}, out_{nullptr};
};

/// The encoder layer of `options.kind` (msa, luong or area).
EncoderLayer makeEncoderLayer(const EncoderLayerOptions& options);

/// A glimpse's projections of the node embeddings, computed once per decode; rows of a
/// context decoding K times per instance are repeated by perRow.
struct GlimpseKeys {
  torch::Tensor keys;         ///< (R, n, k) what the scores compare the query with
  torch::Tensor values;       ///< (R, n, d) what the context sums
  torch::Tensor areaKeys;     ///< area only: (R, A, k) mean of the members' keys
  torch::Tensor areaValues;   ///< area only: (R, A, d) sum of the members' values
  torch::Tensor areaMembers;  ///< area only: (R, A, n) membership
  torch::Tensor scale;        ///< (R,) ESF factors of the scores, or undefined (1)
  GlimpseKeys perRow(std::int64_t rowsPerInstance) const;
};

/// The fast CPU path of a glimpse for one row (its buffers compact over the active rows, as
/// decoding/FastDecoder.cpp keeps them).
class RowGlimpse {
 public:
  virtual ~RowGlimpse() = default;
  /// out (d) = the context of `query` over the first `active` rows, `allowed` per row.
  virtual void context(const float* query, const char* allowed, int active, float* out) = 0;
  virtual void moveRow(int from, int to) = 0;
};

class GlimpseImpl : public torch::nn::Module {
 public:
  /// nodes: (B, n, d). The batch gives ESF factors (applied when GlimpseOptions::esf) and areas.
  virtual GlimpseKeys precompute(const torch::Tensor& nodes, const InstanceBatch& batch) = 0;
  /// query: (R, T, q), mask: (R, T, n) bool → context (R, T, d).
  virtual torch::Tensor forward(const GlimpseKeys& keys, const torch::Tensor& query, const torch::Tensor& mask) = 0;
  /// Row b of `keys` (computed for one row per instance) with its first `nodes` nodes; null
  /// when the kind has no fast path (area: an area's mask is a reduction over its members at
  /// every step, which the batched path does in one product).
  virtual std::unique_ptr<RowGlimpse> row(const GlimpseKeys&, std::int64_t /*b*/, std::int64_t /*nodes*/) { return nullptr; }
};
TORCH_MODULE(Glimpse);

/// The glimpse of `kind`.
Glimpse makeGlimpse(Attention kind, const GlimpseOptions& options);

// The kinds' own factories (one per file), used by the two above.
EncoderLayer makeMsaLayer(const EncoderLayerOptions& options);
EncoderLayer makeLuongLayer(const EncoderLayerOptions& options);
EncoderLayer makeAreaLayer(const EncoderLayerOptions& options);
Glimpse makeMsaGlimpse(const GlimpseOptions& options);
Glimpse makeLuongGlimpse(const GlimpseOptions& options);
Glimpse makeAreaGlimpse(const GlimpseOptions& options);
Glimpse makeAdditiveGlimpse(const GlimpseOptions& options);

/// The context of a dot-product glimpse (msa): per head softmax of q·k_j/√dh (× the ESF scale)
/// over the allowed nodes, Σ a_j v_j; q (R, T, d) already projected, mask (R, T, n) → (R, T, d),
/// heads not yet mixed.
torch::Tensor dotProductContext(const torch::Tensor& q, const GlimpseKeys& keys, const torch::Tensor& mask, int heads);

/// The row path of a dot-product glimpse (msa, luong): q = W_q·query, per head softmax of
/// scale·q·k_j over the allowed rows, context Σ w_j v_j, then W_o when defined. keys, values:
/// (nodes, d) of the row; queryWeight (d, q); outWeight (d, d) or undefined.
std::unique_ptr<RowGlimpse> dotProductRowGlimpse(const torch::Tensor& keys, const torch::Tensor& values,
                                                 const torch::Tensor& queryWeight, const torch::Tensor& outWeight,
                                                 int heads, float scale);

/// Additive (Bahdanau) scores s_tj = v · tanh(ref_j + q_t): ref (R, n, d), query (R, T, d),
/// v (d) → (R, T, n). Holds an (R, T, n, d) intermediate: replaying long decodes of large
/// instances with it needs memory in proportion.
torch::Tensor additiveScores(const torch::Tensor& ref, const torch::Tensor& query, const torch::Tensor& v);

/// Softmax over the last dimension where `allowed`, for a row path: w_i = exp(s_i − max)/Σ,
/// 0 where not allowed. Returns nothing; writes w.
void maskedSoftmax(const float* scores, const char* allowed, int count, float scale, float* w);

}  // namespace autowpt::neural
