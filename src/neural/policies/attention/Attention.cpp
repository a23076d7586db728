#include "neural/policies/attention/Attention.h"

#include <cmath>
#include <limits>
#include <vector>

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

torch::Tensor attendInBlocks(const torch::Tensor& q, const torch::Tensor& keys, const torch::Tensor& values,
                             const torch::Tensor& blocked) {
  // At most kScoreFloats scores at once (128 MB): a training batch is one block, N = 10 000
  // takes 400 query rows at a time (8 heads), where all rows at once would be 3.2 GB.
  constexpr std::int64_t kScoreFloats = std::int64_t{32} << 20;
  const std::int64_t rowsDim = q.dim() - 2, n = q.size(rowsDim), m = keys.size(-2);
  const std::int64_t perRow = std::max<std::int64_t>(1, q.numel() / std::max<std::int64_t>(1, q.size(-1) * n) * m);
  const std::int64_t block = std::max<std::int64_t>(64, kScoreFloats / perRow);
  const torch::Tensor keysT = keys.transpose(-2, -1);
  std::vector<torch::Tensor> parts;
  for (std::int64_t start = 0; start < n; start += block) {
    const torch::Tensor scores = withBlockedOut(torch::matmul(q.narrow(rowsDim, start, std::min(block, n - start)), keysT), blocked);
    parts.push_back(torch::matmul(torch::softmax(scores, -1), values));
  }
  return parts.size() == 1 ? parts.front() : torch::cat(parts, rowsDim);
}

torch::Tensor attendNeighbours(const torch::Tensor& q, const torch::Tensor& keys, const torch::Tensor& values,
                               const torch::Tensor& neighbours) {
  const auto B = q.size(0), H = q.size(1), n = q.size(2), dh = q.size(3), M = neighbours.size(2);
  // Gathered keys and values of 1 024 query rows hold H · 1 024 · M · dh floats each (8 heads,
  // M = 66: 35 MB).
  constexpr std::int64_t kRows = 1024;
  torch::Tensor out = torch::empty_like(q);
  for (std::int64_t b = 0; b < B; ++b)
    for (std::int64_t start = 0; start < n; start += kRows) {
      const std::int64_t rows = std::min(kRows, n - start);
      const torch::Tensor index = neighbours[b].narrow(0, start, rows).reshape({-1});
      const torch::Tensor k = keys[b].index_select(1, index).view({H, rows, M, dh});
      const torch::Tensor v = values[b].index_select(1, index).view({H, rows, M, dh});
      const torch::Tensor scores = torch::matmul(q[b].narrow(1, start, rows).unsqueeze(2), k.transpose(-2, -1));  // (H, rows, 1, M)
      out[b].narrow(1, start, rows).copy_(torch::matmul(torch::softmax(scores, -1), v).squeeze(2));
    }
  return out;
}

std::array<torch::Tensor, 3> multiHeadProjections(torch::nn::Linear& qkv, const torch::Tensor& h, int heads,
                                                  const torch::Tensor& logitScale) {
  const auto B = h.size(0), n = h.size(1), dh = h.size(2) / heads;
  // (B, n, 3, H, dh) → three (B, H, n, dh)
  const torch::Tensor split = qkv(h).view({B, n, 3, heads, dh}).permute({2, 0, 3, 1, 4});
  torch::Tensor q = split[0] * (1.0 / std::sqrt(static_cast<double>(dh)));
  if (logitScale.defined()) q = q * logitScale.view({B, 1, 1, 1});
  return {q, split[1], split[2]};
}

EncoderLayerOptions EncoderLayerOptions::of(const ModelConfig& config) {
  return {config.attention, config.embeddingDim, config.feedForwardDim, config.heads};
}

GlimpseOptions GlimpseOptions::of(int queryDim, const ModelConfig& config) {
  return {queryDim, config.embeddingDim, config.glimpseHeads, config.esfDecoder};
}

EncoderLayer makeEncoderLayer(const EncoderLayerOptions& options) {
  switch (options.kind) {
    case Attention::Luong: return makeLuongLayer(options);
    case Attention::Area: return makeAreaLayer(options);
    case Attention::Msa:
    case Attention::Additive: break;  // additive is refused for encoders by readModelConfig
  }
  return makeMsaLayer(options);
}

Glimpse makeGlimpse(Attention kind, const GlimpseOptions& options) {
  switch (kind) {
    case Attention::Luong: return makeLuongGlimpse(options);
    case Attention::Area: return makeAreaGlimpse(options);
    case Attention::Additive: return makeAdditiveGlimpse(options);
    case Attention::Msa: break;
  }
  return makeMsaGlimpse(options);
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
