#pragma once
// The designers' encoders (docs/model.md), one file each: ATOM's graph transformer
// (GraphTransformer.cpp), the message-passing GNN of gnn and gpn (MessagePassing.cpp) and the
// pointer network's linear embedding (LinearEmbedding.cpp). All pool the graph embedding the same
// way (Pooling.cpp), so `pooling` means one thing for every designer.

#include "neural/policies/Holder.h"
#include "neural/policies/Policy.h"
#include "neural/policies/attention/Attention.h"

namespace autowpt::neural {

/// What an encoder is built from (the model's config gives it: of).
struct EncoderOptions {
  int features = 4;            ///< input features per IoTD (ModelConfig::featureCount)
  int dim = 128;               ///< the embeddings' width d
  int layers = 3;              ///< graph transformer and message passing layers
  Pooling pooling = Pooling::Mean;
  bool embeddingNorm = false;  ///< the linear embedding's layer norm (ModelConfig::embeddingNorm)
  EncoderLayerOptions layer;   ///< the graph transformer's layers
  static EncoderOptions of(const ModelConfig& config);
};

Encoder makeGraphTransformerEncoder(const EncoderOptions& options);
Encoder makeMessagePassingEncoder(const EncoderOptions& options);
Encoder makeLinearEmbeddingEncoder(const EncoderOptions& options);

/// Each node's degree in the communication graph (self loop included), (B·n,) float.
torch::Tensor nodeDegrees(const InstanceBatch& batch, const torch::TensorOptions& options);
/// The graph embedding pooled over edges (i, j) of W_G [h_i ; h_j] (mean, sum or max; docs/model.md):
/// h (B, n, d), degree from nodeDegrees, pool the Linear(2d, d) W_G → (B, d).
torch::Tensor poolGraph(const torch::Tensor& h, const torch::Tensor& degree, const InstanceBatch& batch, Pooling pooling,
                        torch::nn::Linear& pool);
/// Row 0 (the depot) from its own embedding of its position, padding rows zero: h (B, n, d).
torch::Tensor withDepotRow(const torch::Tensor& h, const torch::Tensor& depotEmbedding, const torch::Tensor& padding);

}  // namespace autowpt::neural
