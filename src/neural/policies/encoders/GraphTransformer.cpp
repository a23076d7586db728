// ATOM's encoder (docs/model.md): the graph embedding layer h0_i = W1 X_i + W2 mean_{j ∈ N(i)} X_j
// (self loop included; the depot its own embedding of its position), L pre-norm attention
// layers of the model's attention kind, and the graph pooling.

#include "neural/policies/attention/Attention.h"
#include "neural/policies/encoders/Encoders.h"

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {

class GraphTransformerImpl : public EncoderImpl {
 public:
  explicit GraphTransformerImpl(const EncoderOptions& options) : options_(options) {
    const int d = options.dim, f = options.features;
    own_ = register_module("own", nn::Linear(f, d));
    neighbours_ = register_module("neighbours", nn::Linear(nn::LinearOptions(f, d).bias(false)));
    depot_ = register_module("depot", nn::Linear(2, d));
    layers_ = register_module("layers", nn::ModuleList());
    for (int l = 0; l < options.layers; ++l) layers_->push_back(makeEncoderLayer(options.layer).ptr());
    pool_ = register_module("pool", nn::Linear(2 * d, d));
  }

  Encoding forward(const InstanceBatch& batch) override {
    const auto B = batch.batchSize, n = batch.nodes, d = static_cast<std::int64_t>(options_.dim);
    const torch::Tensor x = batch.iotdFeatures.reshape({B * n, -1});  // (B·n, F)
    const torch::Tensor degree = nodeDegrees(batch, x.options());
    const torch::Tensor sum = torch::zeros_like(x).index_add_(0, batch.edgeTarget, x.index_select(0, batch.edgeSource));
    const torch::Tensor mean = sum / degree.clamp_min(1.0).unsqueeze(1);
    torch::Tensor h = withDepotRow((own_(x) + neighbours_(mean)).view({B, n, d}), depot_(batch.depotFeatures), batch.padding);
    // Neighbour attention sees M keys per node, not N + 1: its ESF factor is M's.
    const torch::Tensor& logitScale = batch.attentionNeighbours.defined() ? batch.neighbourLogitScale : batch.logitScale;
    for (const auto& layer : *layers_) h = layer->as<EncoderLayerImpl>()->forward(h, batch.padding, logitScale, batch);
    h = h.masked_fill(batch.padding.unsqueeze(2), 0.0);
    return {h, poolGraph(h, degree, batch, options_.pooling, pool_)};
  }

 private:
  EncoderOptions options_;
  nn::Linear own_{nullptr}, neighbours_{nullptr}, depot_{nullptr}, pool_{nullptr};
  nn::ModuleList layers_;
};

}  // namespace

Encoder makeGraphTransformerEncoder(const EncoderOptions& options) { return holderOf<Encoder, GraphTransformerImpl>(options); }

}  // namespace autowpt::neural
