// msa: multi-head scaled dot-product attention (Vaswani et al. 2017), ATOM's own.

#include <cmath>
#include <vector>

#include "neural/Blas.h"
#include "neural/policies/attention/Attention.h"

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {

/// The fast path: per head, scores over the active key rows, softmax, values summed.
class MsaRowGlimpse : public RowGlimpse {
 public:
  MsaRowGlimpse(const torch::Tensor& keys, const torch::Tensor& values, const torch::Tensor& query,
                const torch::Tensor& out, int heads, float scale)
      : d_(static_cast<int>(keys.size(1))), heads_(heads), scale_(scale),
        keys_(keys.data_ptr<float>(), keys.data_ptr<float>() + keys.numel()),
        values_(values.data_ptr<float>(), values.data_ptr<float>() + values.numel()), query_(query), out_(out),
        q_(static_cast<std::size_t>(d_)), mixed_(static_cast<std::size_t>(d_)), scores_(keys_.size() / static_cast<std::size_t>(d_)),
        weights_(scores_.size()) {}
  void context(const float* input, const char* allowed, int active, float* out) override {
    blas::matVec(query_.data_ptr<float>(), d_, static_cast<int>(query_.size(1)), static_cast<int>(query_.size(1)), input, q_.data());
    const int dh = d_ / heads_;
    float* target = out_.defined() ? mixed_.data() : out;
    for (int h = 0; h < heads_; ++h) {
      blas::matVec(keys_.data() + h * dh, active, dh, d_, q_.data() + h * dh, scores_.data());
      maskedSoftmax(scores_.data(), allowed, active, scale_, weights_.data());
      blas::matTVec(values_.data() + h * dh, active, dh, d_, weights_.data(), target + h * dh);
    }
    if (out_.defined()) blas::matVec(out_.data_ptr<float>(), d_, d_, d_, mixed_.data(), out);
  }
  void moveRow(int from, int to) override {
    for (std::vector<float>* m : {&keys_, &values_})
      std::copy(m->begin() + from * d_, m->begin() + (from + 1) * d_, m->begin() + to * d_);
  }

 private:
  int d_, heads_;
  float scale_;
  std::vector<float> keys_, values_;
  torch::Tensor query_, out_;
  std::vector<float> q_, mixed_, scores_, weights_;
};

class MsaGlimpseImpl : public GlimpseImpl {
 public:
  explicit MsaGlimpseImpl(const GlimpseOptions& options) : heads_(options.heads), esf_(options.esf) {
    const int d = options.dim, queryDim = options.queryDim;
    query_ = register_module("query", nn::Linear(nn::LinearOptions(queryDim, d).bias(false)));
    key_ = register_module("key", nn::Linear(nn::LinearOptions(d, d).bias(false)));
    value_ = register_module("value", nn::Linear(nn::LinearOptions(d, d).bias(false)));
    if (heads_ > 1) out_ = register_module("out", nn::Linear(nn::LinearOptions(d, d).bias(false)));
  }
  GlimpseKeys precompute(const torch::Tensor& nodes, const InstanceBatch& batch) override {
    GlimpseKeys keys;
    keys.keys = key_(nodes);
    keys.values = value_(nodes);
    if (esf_) keys.scale = batch.logitScale;
    return keys;
  }
  torch::Tensor forward(const GlimpseKeys& keys, const torch::Tensor& query, const torch::Tensor& mask) override {
    const torch::Tensor context = dotProductContext(query_(query), keys, mask, heads_);
    return heads_ > 1 ? out_(context) : context;
  }
  std::unique_ptr<RowGlimpse> row(const GlimpseKeys& keys, std::int64_t b, std::int64_t nodes) override {
    const auto dh = keys.values.size(2) / heads_;
    float scale = 1.0f / std::sqrt(static_cast<float>(dh));
    if (keys.scale.defined()) scale *= keys.scale[b].item<float>();
    return dotProductRowGlimpse(keys.keys[b].narrow(0, 0, nodes).contiguous(), keys.values[b].narrow(0, 0, nodes).contiguous(),
                                query_->weight.contiguous(), out_ ? out_->weight.contiguous() : torch::Tensor(), heads_, scale);
  }

 private:
  int heads_;
  bool esf_;
  nn::Linear query_{nullptr}, key_{nullptr}, value_{nullptr}, out_{nullptr};
};

}  // namespace

MultiHeadLayerImpl::MultiHeadLayerImpl(const EncoderLayerOptions& options)
    : EncoderLayerImpl(options.dim, options.feedForward), heads_(options.heads) {
  const int d = options.dim;
  qkv_ = register_module("qkv", nn::Linear(d, 3 * d));
  out_ = register_module("out", nn::Linear(d, d));
}

torch::Tensor MultiHeadLayerImpl::mix(const torch::Tensor& h, const torch::Tensor& padding, const torch::Tensor& logitScale,
                                      const InstanceBatch& batch) {
  const auto B = h.size(0), n = h.size(1), d = h.size(2);
  auto [q, k, v] = multiHeadProjections(qkv_, h, heads_, logitScale);
  torch::Tensor attended;  // (B, H, n, dh)
  if (batch.attentionNeighbours.defined()) {
    attended = attendNeighbours(q, k, v, batch.attentionNeighbours);  // msa only (ModelConfig::sparseEncoder)
  } else {
    torch::Tensor blocked = padding;
    extraKeys(k, v, blocked, batch);
    attended = attendInBlocks(q, k, v, blocked.view({B, 1, 1, -1}));
  }
  return out_(attended.transpose(1, 2).reshape({B, n, d}));
}

torch::Tensor dotProductContext(const torch::Tensor& query, const GlimpseKeys& keys, const torch::Tensor& mask, int heads) {
  const auto R = query.size(0), T = query.size(1), n = keys.keys.size(1), d = keys.values.size(2), dh = d / heads;
  const torch::Tensor q = query.view({R, T, heads, dh}).transpose(1, 2);       // (R, H, T, dh)
  const torch::Tensor k = keys.keys.view({R, n, heads, dh}).transpose(1, 2);   // (R, H, n, dh)
  const torch::Tensor v = keys.values.view({R, n, heads, dh}).transpose(1, 2);
  torch::Tensor scores = torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(static_cast<double>(dh));  // (R, H, T, n)
  if (keys.scale.defined()) scores = scores * keys.scale.view({R, 1, 1, 1});
  scores = withBlockedOut(scores, mask.logical_not().unsqueeze(1));
  return torch::matmul(torch::softmax(scores, -1), v).transpose(1, 2).reshape({R, T, d});  // (R, T, d)
}

std::unique_ptr<RowGlimpse> dotProductRowGlimpse(const torch::Tensor& keys, const torch::Tensor& values,
                                                 const torch::Tensor& queryWeight, const torch::Tensor& outWeight,
                                                 int heads, float scale) {
  return std::make_unique<MsaRowGlimpse>(keys, values, queryWeight, outWeight, heads, scale);
}

EncoderLayer makeMsaLayer(const EncoderLayerOptions& options) { return holderOf<EncoderLayer, MultiHeadLayerImpl>(options); }
Glimpse makeMsaGlimpse(const GlimpseOptions& options) {
  return holderOf<Glimpse, MsaGlimpseImpl>(options);
}

}  // namespace autowpt::neural
