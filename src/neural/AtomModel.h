#pragma once
// ATOM (SPEC §3): graph-transformer encoder + trajectory decoder, LibTorch modules.

#include <torch/torch.h>

#include "neural/Environment.h"
#include "neural/ModelConfig.h"

namespace autowpt::neural {

/// Pre-norm multi-head self-attention layer with a ReLU feed-forward sublayer.
class AttentionLayerImpl : public torch::nn::Module {
 public:
  AttentionLayerImpl(int dim, int heads, int feedForward);
  /// h: (B, n, d); padding: (B, n) bool; logitScale: (B,) ESF factors or undefined → (B, n, d)
  torch::Tensor forward(const torch::Tensor& h, const torch::Tensor& padding, const torch::Tensor& logitScale = {});

 private:
  int heads_;
  torch::nn::LayerNorm attentionNorm_{nullptr}, feedForwardNorm_{nullptr};
  torch::nn::Linear qkv_{nullptr}, out_{nullptr}, hidden_{nullptr}, back_{nullptr};
};
TORCH_MODULE(AttentionLayer);

struct Encoding {
  torch::Tensor nodes;  ///< (B, n, d) node embeddings h^L (row 0: depot)
  torch::Tensor graph;  ///< (B, d) pooled graph embedding h_sa
};

class GraphEncoderImpl : public torch::nn::Module {
 public:
  explicit GraphEncoderImpl(const ModelConfig& config);
  Encoding forward(const InstanceBatch& batch);

 private:
  ModelConfig config_;
  torch::nn::Linear own_{nullptr}, neighbours_{nullptr}, depot_{nullptr}, pool_{nullptr};
  torch::nn::ModuleList layers_;
};
TORCH_MODULE(GraphEncoder);

/// Per-instance projections of the node embeddings, computed once before decoding.
struct DecoderCache {
  torch::Tensor glimpseKeys;    ///< (B, n, d)
  torch::Tensor glimpseValues;  ///< (B, n, d)
  torch::Tensor pointerKeys;    ///< (B, n, d)
  torch::Tensor glimpseScale;   ///< (B,) ESF factors of the glimpse logits, or undefined (1)
};

class TrajectoryDecoderImpl : public torch::nn::Module {
 public:
  explicit TrajectoryDecoderImpl(const ModelConfig& config);
  /// glimpseScale: the batch's ESF factors (InstanceBatch::logitScale), used when the config
  /// applies ESF to the decoder.
  DecoderCache precompute(const torch::Tensor& nodes, const torch::Tensor& glimpseScale = {});
  /// h_s(t) = [h_sa ; h_last ; C_t/C_max ; E_t/E_max], (B, 2d + 2), or (B, T, 2d + 2) for T steps.
  /// graph: (B, d); last: (B, d) embedding of the current node; storage, battery: (B,) shares
  /// (each with a T dimension after B for T steps).
  torch::Tensor decoderState(const torch::Tensor& graph, const torch::Tensor& last, const torch::Tensor& storage,
                             const torch::Tensor& battery);
  /// Log-probabilities over the nodes, (B, n); masked nodes −inf. state: (B, 2d + 2); mask: (B, n).
  /// With state (B, T, 2d + 2) and mask (B, T, n): all T steps at once, (B, T, n).
  /// localBias: b_j of the local term (localTermBias, shaped as mask); required when the config
  /// has one.
  torch::Tensor logProbabilities(const DecoderCache& cache, const torch::Tensor& state, const torch::Tensor& mask,
                                 const torch::Tensor& localBias = {});
  /// The learned weight w of the local term (1,), undefined without one.
  const torch::Tensor& localWeight() const { return localWeight_; }

 private:
  ModelConfig config_;
  torch::nn::Linear glimpseQuery_{nullptr}, glimpseKey_{nullptr}, glimpseValue_{nullptr}, glimpseOut_{nullptr};
  torch::nn::Linear pointerQuery_{nullptr}, pointerKey_{nullptr};
  torch::Tensor localWeight_;
};
TORCH_MODULE(TrajectoryDecoder);

class AtomModelImpl : public torch::nn::Module {
 public:
  explicit AtomModelImpl(const ModelConfig& config);
  const ModelConfig& config() const { return config_; }
  GraphEncoder encoder{nullptr};
  TrajectoryDecoder decoder{nullptr};

 private:
  ModelConfig config_;
};
TORCH_MODULE(AtomModel);

}  // namespace autowpt::neural
