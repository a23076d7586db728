// luong: single-head multiplicative attention (Luong et al. 2015, "general" score), score
// s_ij = h_iᵀ W h_j, values the embeddings themselves. Scaled by 1/√d as msa is, so that its
// softmax starts as soft as msa's at d = 128 (W is learned, so the scale only sets the start).

#include <cmath>
#include <vector>

#include "neural/policies/attention/Attention.h"

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {

class LuongLayerImpl : public EncoderLayerImpl {
 public:
  explicit LuongLayerImpl(const EncoderLayerOptions& options) : EncoderLayerImpl(options.dim, options.feedForward) {
    const int d = options.dim;
    score_ = register_module("score", nn::Linear(nn::LinearOptions(d, d).bias(false)));
    out_ = register_module("out", nn::Linear(d, d));
  }

 protected:
  torch::Tensor mix(const torch::Tensor& h, const torch::Tensor& padding, const torch::Tensor& logitScale,
                    const InstanceBatch&) override {
    const auto B = h.size(0), n = h.size(1), d = h.size(2);
    torch::Tensor q = score_(h) * (1.0 / std::sqrt(static_cast<double>(d)));  // (B, n, d): W h_i
    if (logitScale.defined()) q = q * logitScale.view({B, 1, 1});
    return out_(attendInBlocks(q, h, h, padding.view({B, 1, n})));  // (B, n, d)
  }

 private:
  nn::Linear score_{nullptr}, out_{nullptr};
};

/// The glimpse: s_j = qᵀ W e_j with q = W_q·query; context Σ a_j e_j.
class LuongGlimpseImpl : public GlimpseImpl {
 public:
  explicit LuongGlimpseImpl(const GlimpseOptions& options) : esf_(options.esf) {
    const int d = options.dim, queryDim = options.queryDim;
    query_ = register_module("query", nn::Linear(nn::LinearOptions(queryDim, d).bias(false)));
    score_ = register_module("score", nn::Linear(nn::LinearOptions(d, d).bias(false)));
  }
  GlimpseKeys precompute(const torch::Tensor& nodes, const InstanceBatch& batch) override {
    GlimpseKeys keys;
    keys.keys = score_(nodes);  // W e_j, so that qᵀ W e_j = q · keys_j
    keys.values = nodes;
    if (esf_) keys.scale = batch.logitScale;
    return keys;
  }
  torch::Tensor forward(const GlimpseKeys& keys, const torch::Tensor& query, const torch::Tensor& mask) override {
    const auto R = query.size(0), d = keys.values.size(2);
    torch::Tensor scores = torch::matmul(query_(query), keys.keys.transpose(1, 2)) / std::sqrt(static_cast<double>(d));  // (R, T, n)
    if (keys.scale.defined()) scores = scores * keys.scale.view({R, 1, 1});
    scores = scores.masked_fill(mask.logical_not(), -INFINITY);
    return torch::matmul(torch::softmax(scores, -1), keys.values);  // (R, T, d)
  }
  std::unique_ptr<RowGlimpse> row(const GlimpseKeys& keys, std::int64_t b, std::int64_t nodes) override {
    float scale = 1.0f / std::sqrt(static_cast<float>(keys.values.size(2)));
    if (keys.scale.defined()) scale *= keys.scale[b].item<float>();
    return dotProductRowGlimpse(keys.keys[b].narrow(0, 0, nodes).contiguous(), keys.values[b].narrow(0, 0, nodes).contiguous(),
                                query_->weight.contiguous(), torch::Tensor(), 1, scale);
  }

 private:
  bool esf_;
  nn::Linear query_{nullptr}, score_{nullptr};
};

}  // namespace

EncoderLayer makeLuongLayer(const EncoderLayerOptions& options) { return holderOf<EncoderLayer, LuongLayerImpl>(options); }
Glimpse makeLuongGlimpse(const GlimpseOptions& options) {
  return holderOf<Glimpse, LuongGlimpseImpl>(options);
}

}  // namespace autowpt::neural
