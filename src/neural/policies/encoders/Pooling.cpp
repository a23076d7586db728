#include "neural/policies/encoders/Encoders.h"

namespace autowpt::neural {

EncoderOptions EncoderOptions::of(const ModelConfig& config) {
  return {config.featureCount(), config.embeddingDim, config.layers, config.pooling, config.embeddingNorm, EncoderLayerOptions::of(config)};
}

torch::Tensor nodeDegrees(const InstanceBatch& batch, const torch::TensorOptions& options) {
  return torch::zeros({batch.batchSize * batch.nodes}, options)
      .index_add_(0, batch.edgeTarget, torch::ones({batch.edgeTarget.size(0)}, options));
}

torch::Tensor poolGraph(const torch::Tensor& h, const torch::Tensor& degree, const InstanceBatch& batch, Pooling pooling,
                        torch::nn::Linear& pool) {
  const auto B = h.size(0), n = h.size(1), d = h.size(2);
  const torch::Tensor flat = h.reshape({B * n, d});
  const torch::Tensor edges = batch.edgeCount.clamp_min(1.0).unsqueeze(1);  // (B, 1)
  if (pooling == Pooling::Max) {
    torch::Tensor graph = torch::zeros({B, d}, h.options());
    if (batch.edgeSource.size(0) == 0) return graph;
    const torch::Tensor perEdge = pool(torch::cat({flat.index_select(0, batch.edgeSource), flat.index_select(0, batch.edgeTarget)}, 1));
    return graph.scatter_reduce(0, batch.edgeInstance.unsqueeze(1).expand({-1, d}), perEdge, "amax", /*include_self=*/false);
  }
  // By linearity: Σ_edges W_G [h_i; h_j] = W_G [Σ deg_i h_i ; Σ deg_j h_j] (edges are symmetric).
  const torch::Tensor weighted = (degree.view({B, n, 1}) * h).sum(1);  // (B, d)
  const torch::Tensor stacked = torch::cat({weighted, weighted}, 1);
  const torch::Tensor bias = pool->bias.unsqueeze(0);
  const torch::Tensor linear = torch::matmul(stacked, pool->weight.t());  // without bias
  const torch::Tensor graph = pooling == Pooling::Mean ? linear / edges + bias : linear + bias * batch.edgeCount.unsqueeze(1);
  return graph * (batch.edgeCount > 0).unsqueeze(1).to(graph.dtype());
}

torch::Tensor withDepotRow(const torch::Tensor& h, const torch::Tensor& depotEmbedding, const torch::Tensor& padding) {
  const auto n = h.size(1);
  return torch::cat({depotEmbedding.unsqueeze(1), h.narrow(1, 1, n - 1)}, 1).masked_fill(padding.unsqueeze(2), 0.0);
}

}  // namespace autowpt::neural
