// additive: Bahdanau attention, the pointer network's glimpse (Bello et al. 2016): s_j =
// v · tanh(W1 e_j + W2 q), context Σ_j a_j W1 e_j over the allowed nodes.

#include <cmath>
#include <vector>

#include "neural/Blas.h"
#include "neural/policies/attention/Attention.h"

namespace autowpt::neural {

namespace nn = torch::nn;

torch::Tensor additiveScores(const torch::Tensor& ref, const torch::Tensor& query, const torch::Tensor& v) {
  return torch::matmul(torch::tanh(ref.unsqueeze(1) + query.unsqueeze(2)), v);  // (R, T, n, d) · (d) → (R, T, n)
}

namespace {

class AdditiveRowGlimpse : public RowGlimpse {
 public:
  AdditiveRowGlimpse(const torch::Tensor& ref, const torch::Tensor& queryWeight, const torch::Tensor& v, float scale)
      : d_(static_cast<int>(ref.size(1))), scale_(scale), ref_(ref.data_ptr<float>(), ref.data_ptr<float>() + ref.numel()),
        queryWeight_(queryWeight), v_(v), q_(static_cast<std::size_t>(d_)), scores_(ref_.size() / static_cast<std::size_t>(d_)),
        weights_(scores_.size()) {}
  void context(const float* input, const char* allowed, int active, float* out) override {
    const int width = static_cast<int>(queryWeight_.size(1));
    blas::matVec(queryWeight_.data_ptr<float>(), d_, width, width, input, q_.data());
    additiveRowScores(ref_.data(), active, d_, q_.data(), v_.data_ptr<float>(), scores_.data());
    maskedSoftmax(scores_.data(), allowed, active, scale_, weights_.data());
    blas::matTVec(ref_.data(), active, d_, d_, weights_.data(), out);
  }
  void moveRow(int from, int to) override { std::copy(ref_.begin() + from * d_, ref_.begin() + (from + 1) * d_, ref_.begin() + to * d_); }

 private:
  int d_;
  float scale_;
  std::vector<float> ref_;
  torch::Tensor queryWeight_, v_;
  std::vector<float> q_, scores_, weights_;
};

class AdditiveGlimpseImpl : public GlimpseImpl {
 public:
  explicit AdditiveGlimpseImpl(const GlimpseOptions& options) : esf_(options.esf) {
    const int d = options.dim, queryDim = options.queryDim;
    query_ = register_module("query", nn::Linear(nn::LinearOptions(queryDim, d).bias(false)));
    ref_ = register_module("ref", nn::Linear(d, d));
    v_ = register_parameter("v", torch::randn({d}) / std::sqrt(static_cast<double>(d)));
  }
  GlimpseKeys precompute(const torch::Tensor& nodes, const InstanceBatch& batch) override {
    GlimpseKeys keys;
    keys.keys = ref_(nodes);
    keys.values = keys.keys;
    if (esf_) keys.scale = batch.logitScale;
    return keys;
  }
  torch::Tensor forward(const GlimpseKeys& keys, const torch::Tensor& query, const torch::Tensor& mask) override {
    torch::Tensor scores = additiveScores(keys.keys, query_(query), v_);  // (R, T, n)
    if (keys.scale.defined()) scores = scores * keys.scale.view({-1, 1, 1});
    scores = scores.masked_fill(mask.logical_not(), -INFINITY);
    return torch::matmul(torch::softmax(scores, -1), keys.values);  // (R, T, d)
  }
  std::unique_ptr<RowGlimpse> row(const GlimpseKeys& keys, std::int64_t b, std::int64_t nodes) override {
    const float scale = keys.scale.defined() ? keys.scale[b].item<float>() : 1.0f;
    return std::make_unique<AdditiveRowGlimpse>(keys.keys[b].narrow(0, 0, nodes).contiguous(), query_->weight.contiguous(),
                                                v_.contiguous(), scale);
  }

 private:
  bool esf_;
  nn::Linear query_{nullptr}, ref_{nullptr};
  torch::Tensor v_;
};

}  // namespace

Glimpse makeAdditiveGlimpse(const GlimpseOptions& options) {
  return holderOf<Glimpse, AdditiveGlimpseImpl>(options);
}

}  // namespace autowpt::neural
