#include "neural/AtomModel.h"

#include <cmath>

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {
constexpr std::int64_t kQueryBlock = 2048;
}

AttentionLayerImpl::AttentionLayerImpl(int dim, int heads, int feedForward) : heads_(heads) {
  attentionNorm_ = register_module("attention_norm", nn::LayerNorm(nn::LayerNormOptions({dim})));
  qkv_ = register_module("qkv", nn::Linear(dim, 3 * dim));
  out_ = register_module("out", nn::Linear(dim, dim));
  feedForwardNorm_ = register_module("feed_forward_norm", nn::LayerNorm(nn::LayerNormOptions({dim})));
  hidden_ = register_module("hidden", nn::Linear(dim, feedForward));
  back_ = register_module("back", nn::Linear(feedForward, dim));
}

torch::Tensor AttentionLayerImpl::forward(const torch::Tensor& h, const torch::Tensor& padding, const torch::Tensor& logitScale) {
  const auto B = h.size(0), n = h.size(1), d = h.size(2), dh = d / heads_;
  // (B, n, 3, H, dh) → three (B, H, n, dh)
  const torch::Tensor qkv = qkv_(attentionNorm_(h)).view({B, n, 3, heads_, dh}).permute({2, 0, 3, 1, 4});
  // 1/√dh applied to the queries (n·d values) rather than to the scores (n² values).
  // ESF multiplies the logits per instance; on the queries too.
  torch::Tensor q = qkv[0] * (1.0 / std::sqrt(static_cast<double>(dh)));
  if (logitScale.defined()) q = q * logitScale.view({B, 1, 1, 1});
  const torch::Tensor k = qkv[1], v = qkv[2];
  const torch::Tensor keysT = k.transpose(-2, -1), blocked = padding.view({B, 1, 1, n});
  // Queries in blocks, so the score matrix never holds more than kQueryBlock rows: memory
  // stays O(N·block) for very large fields (N = 10 000 is 3 GB per head set otherwise).
  std::vector<torch::Tensor> parts;
  for (std::int64_t start = 0; start < n; start += kQueryBlock) {
    const std::int64_t rows = std::min(kQueryBlock, n - start);
    torch::Tensor scores = torch::matmul(q.narrow(2, start, rows), keysT);  // (B, H, rows, n)
    scores.masked_fill_(blocked, -INFINITY);
    parts.push_back(torch::matmul(torch::softmax(scores, -1), v));                 // (B, H, rows, dh)
  }
  const torch::Tensor attended = parts.size() == 1 ? parts.front() : torch::cat(parts, 2);  // (B, H, n, dh)
  torch::Tensor x = h + out_(attended.transpose(1, 2).reshape({B, n, d}));
  return x + back_(hidden_(feedForwardNorm_(x)).relu_());
}

GraphEncoderImpl::GraphEncoderImpl(const ModelConfig& config) : config_(config) {
  const int d = config.embeddingDim, f = config.featureCount();
  own_ = register_module("own", nn::Linear(f, d));
  neighbours_ = register_module("neighbours", nn::Linear(nn::LinearOptions(f, d).bias(false)));
  depot_ = register_module("depot", nn::Linear(2, d));
  layers_ = register_module("layers", nn::ModuleList());
  for (int l = 0; l < config.layers; ++l) layers_->push_back(AttentionLayer(d, config.heads, config.feedForwardDim));
  pool_ = register_module("pool", nn::Linear(2 * d, d));
}

Encoding GraphEncoderImpl::forward(const InstanceBatch& batch) {
  const auto B = batch.batchSize, n = batch.nodes, d = static_cast<std::int64_t>(config_.embeddingDim);
  const torch::Tensor x = batch.iotdFeatures.reshape({B * n, -1});  // (B·n, F)
  // Graph embedding layer: h0_i = W1 X_i + W2 mean_{j ∈ N(i)} X_j (self loop included).
  const auto options = x.options();
  torch::Tensor sum = torch::zeros_like(x).index_add_(0, batch.edgeTarget, x.index_select(0, batch.edgeSource));
  torch::Tensor degree = torch::zeros({B * n}, options).index_add_(0, batch.edgeTarget, torch::ones({batch.edgeTarget.size(0)}, options));
  const torch::Tensor mean = sum / degree.clamp_min(1.0).unsqueeze(1);
  torch::Tensor h = (own_(x) + neighbours_(mean)).view({B, n, d});
  // The depot has its own embedding of its position.
  h = torch::cat({depot_(batch.depotFeatures).unsqueeze(1), h.narrow(1, 1, n - 1)}, 1);
  h = h.masked_fill(batch.padding.unsqueeze(2), 0.0);
  for (const auto& layer : *layers_) h = layer->as<AttentionLayer>()->forward(h, batch.padding, batch.logitScale);
  h = h.masked_fill(batch.padding.unsqueeze(2), 0.0);

  // Graph pooling over edges (i, j) of W_G [h_i ; h_j].
  torch::Tensor graph;
  const torch::Tensor flat = h.reshape({B * n, d});
  const torch::Tensor edges = batch.edgeCount.clamp_min(1.0).unsqueeze(1);  // (B, 1)
  const bool anyEdges = batch.edgeSource.size(0) > 0;
  if (config_.pooling == Pooling::Max) {
    graph = torch::zeros({B, d}, h.options());
    if (anyEdges) {
      const torch::Tensor perEdge = pool_(torch::cat({flat.index_select(0, batch.edgeSource), flat.index_select(0, batch.edgeTarget)}, 1));
      graph = graph.scatter_reduce(0, batch.edgeInstance.unsqueeze(1).expand({-1, d}), perEdge, "amax", /*include_self=*/false);
    }
  } else {
    // By linearity: Σ_edges W_G [h_i; h_j] = W_G [Σ deg_i h_i ; Σ deg_j h_j] (edges are symmetric).
    const torch::Tensor weighted = (degree.view({B, n, 1}) * h).sum(1);  // (B, d)
    const torch::Tensor stacked = torch::cat({weighted, weighted}, 1);
    const torch::Tensor bias = pool_->bias.unsqueeze(0);
    const torch::Tensor linear = torch::matmul(stacked, pool_->weight.t());  // without bias
    graph = config_.pooling == Pooling::Mean ? linear / edges + bias : linear + bias * batch.edgeCount.unsqueeze(1);
    graph = graph * (batch.edgeCount > 0).unsqueeze(1).to(graph.dtype());
  }
  return {h, graph};
}

TrajectoryDecoderImpl::TrajectoryDecoderImpl(const ModelConfig& config) : config_(config) {
  const int d = config.embeddingDim, state = 2 * d + 2;
  glimpseQuery_ = register_module("glimpse_query", nn::Linear(nn::LinearOptions(state, d).bias(false)));
  glimpseKey_ = register_module("glimpse_key", nn::Linear(nn::LinearOptions(d, d).bias(false)));
  glimpseValue_ = register_module("glimpse_value", nn::Linear(nn::LinearOptions(d, d).bias(false)));
  // Multi-head glimpses mix their heads; a single head (the paper's) needs no output projection.
  if (config.glimpseHeads > 1) glimpseOut_ = register_module("glimpse_out", nn::Linear(nn::LinearOptions(d, d).bias(false)));
  pointerQuery_ = register_module("pointer_query", nn::Linear(nn::LinearOptions(d + state, d).bias(false)));
  pointerKey_ = register_module("pointer_key", nn::Linear(nn::LinearOptions(d, d).bias(false)));
  if (config.localTerm != LocalTerm::None)
    localWeight_ = register_parameter("local_weight", torch::full({1}, config.localWeight));
}

DecoderCache TrajectoryDecoderImpl::precompute(const torch::Tensor& nodes, const torch::Tensor& glimpseScale) {
  return {glimpseKey_(nodes), glimpseValue_(nodes), pointerKey_(nodes),
          config_.esfDecoder ? glimpseScale : torch::Tensor()};
}

torch::Tensor TrajectoryDecoderImpl::decoderState(const torch::Tensor& graph, const torch::Tensor& last,
                                                  const torch::Tensor& storage, const torch::Tensor& battery) {
  return torch::cat({graph, last, storage.unsqueeze(-1).to(graph.dtype()), battery.unsqueeze(-1).to(graph.dtype())}, -1);
}

torch::Tensor TrajectoryDecoderImpl::logProbabilities(const DecoderCache& cache, const torch::Tensor& state,
                                                      const torch::Tensor& mask, const torch::Tensor& localBias) {
  // One step is T = 1 of the general case: T decoder states queried in parallel.
  const bool oneStep = state.dim() == 2;
  const torch::Tensor states = oneStep ? state.unsqueeze(1) : state;  // (B, T, 2d + 2)
  const torch::Tensor allowed = oneStep ? mask.unsqueeze(1) : mask;   // (B, T, n)
  const auto B = states.size(0), T = states.size(1), d = cache.pointerKeys.size(2), n = cache.pointerKeys.size(1);
  const int heads = config_.glimpseHeads;
  const auto dh = d / heads;
  const torch::Tensor blocked = allowed.logical_not();
  // Glimpse: a_i = softmax over allowed nodes of q·k_i/√d; context c = Σ a_i v_i.
  const torch::Tensor q = glimpseQuery_(states).view({B, T, heads, dh}).transpose(1, 2);  // (B, H, T, dh)
  const torch::Tensor k = cache.glimpseKeys.view({B, n, heads, dh}).transpose(1, 2);     // (B, H, n, dh)
  const torch::Tensor v = cache.glimpseValues.view({B, n, heads, dh}).transpose(1, 2);
  torch::Tensor scores = torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(static_cast<double>(dh));  // (B, H, T, n)
  if (cache.glimpseScale.defined()) scores = scores * cache.glimpseScale.view({B, 1, 1, 1});
  scores = scores.masked_fill(blocked.unsqueeze(1), -INFINITY);
  torch::Tensor context = torch::matmul(torch::softmax(scores, -1), v).transpose(1, 2).reshape({B, T, d});  // (B, T, d)
  if (heads > 1) context = glimpseOut_(context);
  // Pointer: u_i = C·tanh((W_c [c ; h_s])·(W_p h_i)/√d), masked −inf.
  const torch::Tensor query = pointerQuery_(torch::cat({context, states}, 2));                   // (B, T, d)
  torch::Tensor logits = torch::matmul(query, cache.pointerKeys.transpose(1, 2)) / std::sqrt(static_cast<double>(d));  // (B, T, n)
  logits = config_.tanhClip * torch::tanh(logits);
  if (localWeight_.defined()) {
    TORCH_CHECK(localBias.defined(), "the model has a local term: logProbabilities needs its bias");
    logits = logits + localWeight_ * (oneStep ? localBias.unsqueeze(1) : localBias);
  }
  logits = logits.masked_fill(blocked, -INFINITY);
  const torch::Tensor logp = torch::log_softmax(logits, -1);
  return oneStep ? logp.squeeze(1) : logp;
}

AtomModelImpl::AtomModelImpl(const ModelConfig& config) : config_(config) {
  encoder = register_module("encoder", GraphEncoder(config));
  decoder = register_module("decoder", TrajectoryDecoder(config));
}

}  // namespace autowpt::neural
