// ATOM's trajectory decoder (docs/model.md). Decoder state h_s(t) = [h_sa ; h_last ; C_t/C_max ;
// E_t/E_max] (2d + 2); glimpse c = Σ_i a_i v_i over the allowed nodes, a = softmax(q·k_i/√dh)
// with q = W_q h_s (`glimpse_heads` heads); pointer u_i = C·tanh((W_c [c ; h_s])·(W_p h_i)/√d)
// (+ w·b_i with a local term), masked −inf. With return_context the pointer's query adds
// W_r·[unserved data, hover, count, distance home] (4 shares, W_r zero at the start). gnn uses
// this decoder too; with an attention kind other than msa its glimpse is that kind's
// (policies/attention).

#include <cmath>
#include <stdexcept>
#include <vector>

#include "neural/Blas.h"
#include "neural/policies/attention/Attention.h"
#include "neural/policies/decoders/Decoders.h"

namespace autowpt::neural {

namespace nn = torch::nn;

constexpr std::int64_t kWorkShares = 4;  ///< DecodeState::workShares' width

namespace {

struct TrajectoryContext : DecodeContext {
  torch::Tensor nodes;        ///< (R, n, d) node embeddings per row
  torch::Tensor graph;        ///< (R, d)
  torch::Tensor pointerKeys;  ///< (R, n, d) W_p h_i
  GlimpseKeys glimpse;        ///< per row
};

/// The fast path's row: the glimpse's row path, then the pointer over the active rows.
class TrajectoryRowScorer : public RowScorer {
 public:
  TrajectoryRowScorer(std::unique_ptr<RowGlimpse> glimpse, const torch::Tensor& nodes, const torch::Tensor& graph,
                      const torch::Tensor& pointerKeys, const torch::Tensor& pointerQuery, const torch::Tensor& returnContext,
                      double clip)
      : returnContext_(returnContext), glimpse_(std::move(glimpse)), d_(static_cast<int>(nodes.size(1))), state_(static_cast<std::size_t>(2 * d_ + 2)),
        pointerIn_(static_cast<std::size_t>(3 * d_ + 2)), pointerQuery_(static_cast<std::size_t>(d_)), nodes_(nodes),
        pointerRows_(pointerKeys.data_ptr<float>(), pointerKeys.data_ptr<float>() + pointerKeys.numel()), wc_(pointerQuery),
        clip_(static_cast<float>(clip)), scale_(1.0f / std::sqrt(static_cast<float>(d_))) {
    std::copy(graph.data_ptr<float>(), graph.data_ptr<float>() + d_, state_.begin());
  }
  void score(std::int64_t current, double storage, double battery, const double* work, const char* allowed, int active,
             float* logits) override {
    float* s = state_.data();
    const float* last = nodes_.data_ptr<float>() + current * d_;
    std::copy(last, last + d_, s + d_);
    s[2 * d_] = static_cast<float>(storage);
    s[2 * d_ + 1] = static_cast<float>(battery);
    float* pin = pointerIn_.data();
    glimpse_->context(s, allowed, active, pin);  // pin = [c ; h_s]
    std::copy(s, s + 2 * d_ + 2, pin + d_);
    blas::matVec(wc_.data_ptr<float>(), d_, 3 * d_ + 2, 3 * d_ + 2, pin, pointerQuery_.data());
    if (returnContext_.defined() && work) {  // + W_r·work, W_r (d, 4)
      const float w[4] = {static_cast<float>(work[0]), static_cast<float>(work[1]), static_cast<float>(work[2]), static_cast<float>(work[3])};
      blas::matVecAdd(returnContext_.data_ptr<float>(), d_, 4, 4, w, pointerQuery_.data());
    }
    blas::matVec(pointerRows_.data(), active, d_, d_, pointerQuery_.data(), logits);
    for (int r = 0; r < active; ++r) logits[r] = clip_ * std::tanh(logits[r] * scale_);
  }
  void moveRow(int from, int to) override {
    glimpse_->moveRow(from, to);
    std::copy(pointerRows_.begin() + from * d_, pointerRows_.begin() + (from + 1) * d_, pointerRows_.begin() + to * d_);
  }

 private:
  torch::Tensor returnContext_;  ///< W_r (d, 4), undefined without return_context
  std::unique_ptr<RowGlimpse> glimpse_;
  int d_;
  std::vector<float> state_, pointerIn_, pointerQuery_;
  torch::Tensor nodes_;
  std::vector<float> pointerRows_;
  torch::Tensor wc_;
  float clip_, scale_;
};

class TrajectoryDecoderImpl : public DecoderImpl {
 public:
  explicit TrajectoryDecoderImpl(const TrajectoryDecoderOptions& options) : options_(options) {
    const int d = options.dim, state = 2 * d + 2;
    // ATOM's own glimpse keeps the parameter names its model files have always had.
    ownGlimpse_ = options.ownGlimpse;
    if (ownGlimpse_) {
      glimpseQuery_ = register_module("glimpse_query", nn::Linear(nn::LinearOptions(state, d).bias(false)));
      glimpseKey_ = register_module("glimpse_key", nn::Linear(nn::LinearOptions(d, d).bias(false)));
      glimpseValue_ = register_module("glimpse_value", nn::Linear(nn::LinearOptions(d, d).bias(false)));
      // Multi-head glimpses mix their heads; a single head (the paper's) needs no output projection.
      if (options.glimpse.heads > 1) glimpseOut_ = register_module("glimpse_out", nn::Linear(nn::LinearOptions(d, d).bias(false)));
    } else {
      glimpse_ = register_module("glimpse", makeGlimpse(options.attention, options.glimpse));
    }
    pointerQuery_ = register_module("pointer_query", nn::Linear(nn::LinearOptions(d + state, d).bias(false)));
    pointerKey_ = register_module("pointer_key", nn::Linear(nn::LinearOptions(d, d).bias(false)));
    if (options.returnContext) {
      returnContext_ = register_module("return_context", nn::Linear(nn::LinearOptions(kWorkShares, d).bias(false)));
      torch::NoGradGuard noGrad;
      returnContext_->weight.zero_();  // plans exactly as without it until training moves it
    }
    registerLocalWeight(options.local.learned, options.local.initial);
  }

  std::unique_ptr<DecodeContext> start(const InstanceBatch& batch, const Encoding& encoding, std::int64_t K) override {
    auto context = std::make_unique<TrajectoryContext>();
    context->rowsPerInstance = K;
    auto perRow = [K](const torch::Tensor& t) { return K == 1 || !t.defined() ? t : t.repeat_interleave(K, 0); };
    // Keys projected once per instance, then shared by its rows.
    context->glimpse = glimpseKeys(encoding.nodes, batch).perRow(K);
    context->pointerKeys = perRow(pointerKey_(encoding.nodes));
    context->nodes = perRow(encoding.nodes);
    context->graph = perRow(encoding.graph);
    return context;
  }

  torch::Tensor step(DecodeContext& base, const StepInput& in) override {
    auto& c = static_cast<TrajectoryContext&>(base);
    const auto R = c.nodes.size(0), d = c.nodes.size(2);
    const torch::Tensor last = c.nodes.gather(1, in.current.view({R, 1, 1}).expand({R, 1, d}));  // (R, 1, d)
    const torch::Tensor state = decoderState(c.graph.unsqueeze(1), last, in.storage.unsqueeze(1), in.battery.unsqueeze(1));
    return scores(c.glimpse, c.pointerKeys, state, in.mask.unsqueeze(1), in.localBias.defined() ? in.localBias.unsqueeze(1) : in.localBias,
                  in.work.defined() ? in.work.unsqueeze(1) : in.work)
        .squeeze(1);
  }

  StepScores replay(const InstanceBatch& batch, const Encoding& encoding, const DecodeRecord& record, std::int64_t K,
                    const torch::Tensor& localBias) override {
    const auto started = start(batch, encoding, K);
    const auto& c = static_cast<const TrajectoryContext&>(*started);
    const auto R = c.nodes.size(0), T = record.action.size(1), d = c.nodes.size(2);
    // h_last for every step: (R, T, d) gathered from the node embeddings.
    const torch::Tensor last = c.nodes.gather(1, record.current.unsqueeze(2).expand({R, T, d}));
    StepScores out;
    out.state = decoderState(c.graph.unsqueeze(1).expand({R, T, d}), last, record.storage, record.battery);  // (R, T, 2d + 2)
    const torch::Tensor work = returnContext_ ? workSharesOfRecord(batch, record.current, record.action, K) : torch::Tensor();
    out.logProbability = scores(c.glimpse, c.pointerKeys, out.state, record.mask, localBias, work);
    return out;
  }

  std::int64_t stateDim() const override { return 2 * options_.dim + 2; }

  std::unique_ptr<RowScorer> rowScorer(const DecodeContext& base, std::int64_t b, std::int64_t n) override {
    const auto& c = static_cast<const TrajectoryContext&>(base);
    auto rows = [&](const torch::Tensor& t) { return t[b].narrow(0, 0, n).contiguous(); };
    std::unique_ptr<RowGlimpse> glimpse;
    if (ownGlimpse_) {
      const auto dh = options_.dim / options_.glimpse.heads;
      float scale = 1.0f / std::sqrt(static_cast<float>(dh));
      if (c.glimpse.scale.defined()) scale *= c.glimpse.scale[b].item<float>();  // ESF
      glimpse = dotProductRowGlimpse(rows(c.glimpse.keys), rows(c.glimpse.values), glimpseQuery_->weight.contiguous(),
                                     glimpseOut_ ? glimpseOut_->weight.contiguous() : torch::Tensor(), options_.glimpse.heads, scale);
    } else {
      glimpse = glimpse_->row(c.glimpse, b, n);
      if (!glimpse) return nullptr;
    }
    return std::make_unique<TrajectoryRowScorer>(std::move(glimpse), rows(c.nodes), c.graph[b].contiguous(), rows(c.pointerKeys),
                                                 pointerQuery_->weight.contiguous(),
                                                 returnContext_ ? returnContext_->weight.contiguous() : torch::Tensor(), options_.tanhClip);
  }
  bool hasRowPath() const override { return ownGlimpse_ || options_.attention != Attention::Area; }

 private:
  GlimpseKeys glimpseKeys(const torch::Tensor& nodes, const InstanceBatch& batch) {
    if (!ownGlimpse_) return glimpse_->precompute(nodes, batch);
    GlimpseKeys keys;
    keys.keys = glimpseKey_(nodes);
    keys.values = glimpseValue_(nodes);
    if (options_.glimpse.esf) keys.scale = batch.logitScale;
    return keys;
  }

  /// h_s(t) = [h_sa ; h_last ; C_t/C_max ; E_t/E_max]: graph, last (R, T, d), shares (R, T) → (R, T, 2d + 2).
  static torch::Tensor decoderState(const torch::Tensor& graph, const torch::Tensor& last, const torch::Tensor& storage,
                                    const torch::Tensor& battery) {
    return torch::cat({graph.expand_as(last), last, storage.unsqueeze(-1).to(last.dtype()), battery.unsqueeze(-1).to(last.dtype())}, -1);
  }

  /// Log-probabilities (R, T, n) for states (R, T, 2d + 2) under masks (R, T, n); `work`
  /// (R, T, 4) float64 with return_context.
  torch::Tensor scores(const GlimpseKeys& keys, const torch::Tensor& pointerKeys, const torch::Tensor& states,
                       const torch::Tensor& mask, const torch::Tensor& localBias, const torch::Tensor& work) {
    const torch::Tensor context = ownGlimpse_ ? ownGlimpse(keys, states, mask) : glimpse_->forward(keys, states, mask);  // (R, T, d)
    const auto d = pointerKeys.size(2);
    torch::Tensor query = pointerQuery_(torch::cat({context, states}, 2));  // (R, T, d)
    if (returnContext_) {
      if (!work.defined()) throw std::logic_error("a return_context decoder was stepped without the work shares");
      query = query + returnContext_(work.to(query.dtype()));
    }
    const torch::Tensor logits = torch::matmul(query, pointerKeys.transpose(1, 2)) / std::sqrt(static_cast<double>(d));  // (R, T, n)
    return finish(options_.tanhClip * torch::tanh(logits), mask, localBias);
  }

  torch::Tensor ownGlimpse(const GlimpseKeys& keys, const torch::Tensor& states, const torch::Tensor& mask) {
    const torch::Tensor context = dotProductContext(glimpseQuery_(states), keys, mask, options_.glimpse.heads);  // (R, T, d)
    return options_.glimpse.heads > 1 ? glimpseOut_(context) : context;
  }

  TrajectoryDecoderOptions options_;
  bool ownGlimpse_ = true;
  nn::Linear glimpseQuery_{nullptr}, glimpseKey_{nullptr}, glimpseValue_{nullptr}, glimpseOut_{nullptr};
  Glimpse glimpse_{nullptr};
  nn::Linear pointerQuery_{nullptr}, pointerKey_{nullptr};
  nn::Linear returnContext_{nullptr};  ///< W_r with return_context
};

}  // namespace

TrajectoryDecoderOptions TrajectoryDecoderOptions::of(const ModelConfig& config) {
  TrajectoryDecoderOptions o;
  o.dim = config.embeddingDim;
  o.ownGlimpse = config.designer == Designer::Atom || config.attention == Attention::Msa;
  o.attention = config.attention;
  o.glimpse = GlimpseOptions::of(2 * config.embeddingDim + 2, config);
  o.tanhClip = config.tanhClip;
  o.returnContext = config.returnContext;
  o.local = {config.localTerm != LocalTerm::None, config.localWeight};
  return o;
}

Decoder makeTrajectoryDecoder(const TrajectoryDecoderOptions& options) { return holderOf<Decoder, TrajectoryDecoderImpl>(options); }

}  // namespace autowpt::neural
