#include "neural/policies/attention/Attention.h"

#include <cmath>
#include <limits>

namespace autowpt::neural {

namespace nn = torch::nn;

EncoderLayerImpl::EncoderLayerImpl(int dim, int feedForward) {
  attentionNorm_ = register_module("attention_norm", nn::LayerNorm(nn::LayerNormOptions({dim})));
  feedForwardNorm_ = register_module("feed_forward_norm", nn::LayerNorm(nn::LayerNormOptions({dim})));
  hidden_ = register_module("hidden", nn::Linear(dim, feedForward));
  back_ = register_module("back", nn::Linear(feedForward, dim));
}

torch::Tensor EncoderLayerImpl::forward(const torch::Tensor& h, const torch::Tensor& padding, const torch::Tensor& logitScale,
                                        const InstanceBatch& batch) {
  torch::Tensor x = h + mix(attentionNorm_(h), padding, logitScale, batch);
  return x + back_(hidden_(feedForwardNorm_(x)).relu_());
}

EncoderLayer makeEncoderLayer(const ModelConfig& config) {
  switch (config.attention) {
    case Attention::Luong: return makeLuongLayer(config);
    case Attention::Area: return makeAreaLayer(config);
    case Attention::Msa:
    case Attention::Additive: break;  // additive is refused for encoders by readModelConfig
  }
  return makeMsaLayer(config);
}

Glimpse makeGlimpse(Attention kind, int queryDim, const ModelConfig& config) {
  switch (kind) {
    case Attention::Luong: return makeLuongGlimpse(queryDim, config);
    case Attention::Area: return makeAreaGlimpse(queryDim, config);
    case Attention::Additive: return makeAdditiveGlimpse(queryDim, config);
    case Attention::Msa: break;
  }
  return makeMsaGlimpse(queryDim, config);
}

GlimpseKeys GlimpseKeys::perRow(std::int64_t k) const {
  if (k == 1) return *this;
  auto repeat = [k](const torch::Tensor& t) { return t.defined() ? t.repeat_interleave(k, 0) : t; };
  return {repeat(keys), repeat(values), repeat(areaKeys), repeat(areaValues), repeat(areaMembers), repeat(scale)};
}

void maskedSoftmax(const float* scores, const char* allowed, int count, float scale, float* w) {
  float best = -std::numeric_limits<float>::infinity();
  for (int i = 0; i < count; ++i)
    if (allowed[i]) best = std::max(best, scores[i] * scale);
  float total = 0.0f;
  for (int i = 0; i < count; ++i) {
    w[i] = allowed[i] ? std::exp(scores[i] * scale - best) : 0.0f;
    total += w[i];
  }
  for (int i = 0; i < count; ++i) w[i] /= total;
}

}  // namespace autowpt::neural
