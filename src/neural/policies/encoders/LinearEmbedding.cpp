// The pointer network's encoder (docs/model.md, Nazari et al. 2018): each node embedded on its own,
// e_i = W X_i (the depot its own embedding of its position), no attention, no graph, each
// layer-normalised (ModelConfig::embeddingNorm); the graph embedding is pooled as every
// designer's is (the critics use it).

#include "neural/policies/encoders/Encoders.h"

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {

class LinearEmbeddingImpl : public EncoderImpl {
 public:
  explicit LinearEmbeddingImpl(const EncoderOptions& options) : options_(options) {
    const int d = options.dim;
    input_ = register_module("input", nn::Linear(options.features, d));
    depot_ = register_module("depot", nn::Linear(2, d));
    pool_ = register_module("pool", nn::Linear(2 * d, d));
  }
  Encoding forward(const InstanceBatch& batch) override {
    torch::Tensor h = withDepotRow(input_(batch.iotdFeatures), depot_(batch.depotFeatures), batch.padding);
    if (options_.embeddingNorm) h = torch::layer_norm(h, {options_.dim});  // ModelConfig::embeddingNorm: why
    return {h, poolGraph(h, nodeDegrees(batch, h.options()), batch, options_.pooling, pool_)};
  }

 private:
  EncoderOptions options_;
  nn::Linear input_{nullptr}, depot_{nullptr}, pool_{nullptr};
};

}  // namespace

Encoder makeLinearEmbeddingEncoder(const EncoderOptions& options) { return holderOf<Encoder, LinearEmbeddingImpl>(options); }

}  // namespace autowpt::neural
