// The encoder of gnn and gpn (docs/model.md): h0_i = W_in X_i (the depot its own embedding of its
// position), then L message-passing layers on the communication graph,
// h ← LN(h + ReLU(W_s h_i + W_n mean_{j ∈ N(i)} h_j)), and the graph pooling. The depot has no
// edges: its row keeps its own embedding through the residuals.

#include "neural/policies/encoders/Encoders.h"

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {

/// One layer: h ← LN(h + ReLU(W_s h_i + W_n mean_{j ∈ N(i)} h_j)), on (B·n, d).
class MessageLayerImpl : public nn::Module {
 public:
  explicit MessageLayerImpl(int d) {
    self_ = register_module("self", nn::Linear(d, d));
    neighbours_ = register_module("neighbours", nn::Linear(nn::LinearOptions(d, d).bias(false)));
    norm_ = register_module("norm", nn::LayerNorm(nn::LayerNormOptions({d})));
  }
  torch::Tensor forward(const torch::Tensor& h, const InstanceBatch& batch, const torch::Tensor& inverseDegree) {
    const torch::Tensor mean = torch::zeros_like(h).index_add_(0, batch.edgeTarget, h.index_select(0, batch.edgeSource)) * inverseDegree;
    return norm_(h + torch::relu(self_(h) + neighbours_(mean)));
  }

 private:
  nn::Linear self_{nullptr}, neighbours_{nullptr};
  nn::LayerNorm norm_{nullptr};
};
TORCH_MODULE(MessageLayer);

class MessagePassingImpl : public EncoderImpl {
 public:
  explicit MessagePassingImpl(const EncoderOptions& options) : options_(options) {
    const int d = options.dim, f = options.features;
    input_ = register_module("input", nn::Linear(f, d));
    depot_ = register_module("depot", nn::Linear(2, d));
    layers_ = register_module("layers", nn::ModuleList());
    for (int l = 0; l < options.layers; ++l) layers_->push_back(MessageLayer(d));
    pool_ = register_module("pool", nn::Linear(2 * d, d));
  }

  Encoding forward(const InstanceBatch& batch) override {
    const auto B = batch.batchSize, n = batch.nodes, d = static_cast<std::int64_t>(options_.dim);
    const torch::Tensor x = batch.iotdFeatures.reshape({B * n, -1});
    const torch::Tensor degree = nodeDegrees(batch, x.options());
    const torch::Tensor inverseDegree = (1.0 / degree.clamp_min(1.0)).unsqueeze(1);  // (B·n, 1)
    torch::Tensor h = withDepotRow(input_(x).view({B, n, d}), depot_(batch.depotFeatures), batch.padding).reshape({B * n, d});
    for (const auto& layer : *layers_) h = layer->as<MessageLayerImpl>()->forward(h, batch, inverseDegree);
    h = h.view({B, n, d}).masked_fill(batch.padding.unsqueeze(2), 0.0);
    return {h, poolGraph(h, degree, batch, options_.pooling, pool_)};
  }

 private:
  EncoderOptions options_;
  nn::Linear input_{nullptr}, depot_{nullptr}, pool_{nullptr};
  nn::ModuleList layers_;
};

}  // namespace

Encoder makeMessagePassingEncoder(const EncoderOptions& options) { return holderOf<Encoder, MessagePassingImpl>(options); }

}  // namespace autowpt::neural
