// The LSTM pointer decoder of pn and gpn (docs/model.md; Bello et al. 2016, Nazari et al. 2018): at
// each step an LSTM (hidden `lstm_hidden`; initial state h_0 = tanh(W_0 h_G) from the pooled
// graph embedding, c_0 = 0, so the decoder starts knowing the instance) is fed the embedding of the node
// the UAV is at and [C_t/C_max ; E_t/E_max]; its output h_t queries the glimpse (additive by
// default, or the attention kind named), and the glimpse's context g_t the additive pointer
// u_j = C·tanh(v·tanh(W_ref e_j + W_q g_t)) (+ w·b_j with a local term), masked −inf.

#include <cmath>
#include <vector>

#include "neural/Blas.h"
#include "neural/policies/attention/Attention.h"
#include "neural/policies/decoders/Decoders.h"

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {

struct PointerContext : DecodeContext {
  torch::Tensor nodes;       ///< (R, n, d)
  torch::Tensor pointerRef;  ///< (R, n, d) W_ref e_j
  GlimpseKeys glimpse;
  torch::Tensor hidden, cell;  ///< (R, H) the LSTM state
};

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

class PointerRowScorer : public RowScorer {
 public:
  PointerRowScorer(std::unique_ptr<RowGlimpse> glimpse, const torch::Tensor& nodes, const torch::Tensor& pointerRef,
                   const torch::Tensor& wih, const torch::Tensor& whh, const torch::Tensor& bias, const torch::Tensor& wq,
                   const torch::Tensor& v, const torch::Tensor& hidden, double clip)
      : glimpse_(std::move(glimpse)), d_(static_cast<int>(nodes.size(1))), hiddenSize_(static_cast<int>(whh.size(1))), nodes_(nodes),
        ref_(pointerRef.data_ptr<float>(), pointerRef.data_ptr<float>() + pointerRef.numel()), wih_(wih), whh_(whh), bias_(bias), wq_(wq),
        v_(v), clip_(static_cast<float>(clip)), input_(static_cast<std::size_t>(d_ + 2)), gates_(static_cast<std::size_t>(4 * hiddenSize_)),
        hidden_(hidden.data_ptr<float>(), hidden.data_ptr<float>() + hiddenSize_), cell_(static_cast<std::size_t>(hiddenSize_), 0.0f),
        context_(static_cast<std::size_t>(d_)), query_(static_cast<std::size_t>(d_)) {}

  void score(std::int64_t current, double storage, double battery, const double* /*work*/, const char* allowed, int active,
             float* logits) override {
    const float* last = nodes_.data_ptr<float>() + current * d_;
    std::copy(last, last + d_, input_.begin());
    input_[static_cast<std::size_t>(d_)] = static_cast<float>(storage);
    input_[static_cast<std::size_t>(d_ + 1)] = static_cast<float>(battery);
    // gates = W_ih x + W_hh h + b, in torch's order i, f, g, o.
    const int H = hiddenSize_;
    std::copy(bias_.data_ptr<float>(), bias_.data_ptr<float>() + 4 * H, gates_.begin());
    blas::matVecAdd(wih_.data_ptr<float>(), 4 * H, d_ + 2, d_ + 2, input_.data(), gates_.data());
    blas::matVecAdd(whh_.data_ptr<float>(), 4 * H, H, H, hidden_.data(), gates_.data());
    for (int k = 0; k < H; ++k) {
      const float i = sigmoid(gates_[k]), f = sigmoid(gates_[H + k]), g = std::tanh(gates_[2 * H + k]), o = sigmoid(gates_[3 * H + k]);
      cell_[k] = f * cell_[k] + i * g;
      hidden_[k] = o * std::tanh(cell_[k]);
    }
    glimpse_->context(hidden_.data(), allowed, active, context_.data());
    blas::matVec(wq_.data_ptr<float>(), d_, d_, d_, context_.data(), query_.data());
    additiveRowScores(ref_.data(), active, d_, query_.data(), v_.data_ptr<float>(), logits);
    for (int r = 0; r < active; ++r) logits[r] = clip_ * std::tanh(logits[r]);
  }
  void moveRow(int from, int to) override {
    glimpse_->moveRow(from, to);
    std::copy(ref_.begin() + from * d_, ref_.begin() + (from + 1) * d_, ref_.begin() + to * d_);
  }

 private:
  std::unique_ptr<RowGlimpse> glimpse_;
  int d_, hiddenSize_;
  torch::Tensor nodes_;
  std::vector<float> ref_;
  torch::Tensor wih_, whh_, bias_, wq_, v_;
  float clip_;
  std::vector<float> input_, gates_, hidden_, cell_, context_, query_;
};

class PointerDecoderImpl : public DecoderImpl {
 public:
  explicit PointerDecoderImpl(const PointerDecoderOptions& options) : options_(options) {
    const int d = options.dim, H = options.lstmHidden;
    // The LSTM's weights as torch's LSTM initialises them, U(−1/√H, 1/√H).
    const double bound = 1.0 / std::sqrt(static_cast<double>(H));
    auto uniform = [bound](std::vector<std::int64_t> shape) { return torch::empty(shape).uniform_(-bound, bound); };
    lstmInput_ = register_parameter("lstm_weight_ih", uniform({4 * H, d + 2}));
    lstmHidden_ = register_parameter("lstm_weight_hh", uniform({4 * H, H}));
    lstmBiasInput_ = register_parameter("lstm_bias_ih", uniform({4 * H}));
    lstmBiasHidden_ = register_parameter("lstm_bias_hh", uniform({4 * H}));
    lstmStart_ = register_module("lstm_start", nn::Linear(d, H));
    glimpse_ = register_module("glimpse", makeGlimpse(options.attention, options.glimpse));
    pointerRef_ = register_module("pointer_ref", nn::Linear(d, d));
    pointerQuery_ = register_module("pointer_query", nn::Linear(nn::LinearOptions(d, d).bias(false)));
    pointerV_ = register_parameter("pointer_v", torch::randn({d}) / std::sqrt(static_cast<double>(d)));
    registerLocalWeight(options.local.learned, options.local.initial);
  }

  std::unique_ptr<DecodeContext> start(const InstanceBatch& batch, const Encoding& encoding, std::int64_t K) override {
    auto context = std::make_unique<PointerContext>();
    context->rowsPerInstance = K;
    auto perRow = [K](const torch::Tensor& t) { return K == 1 ? t : t.repeat_interleave(K, 0); };
    context->glimpse = glimpse_->precompute(encoding.nodes, batch).perRow(K);
    context->pointerRef = perRow(pointerRef_(encoding.nodes));
    context->nodes = perRow(encoding.nodes);
    context->hidden = torch::tanh(lstmStart_(perRow(encoding.graph)));  // (R, H)
    context->cell = torch::zeros_like(context->hidden);
    return context;
  }

  torch::Tensor step(DecodeContext& base, const StepInput& in) override {
    auto& c = static_cast<PointerContext&>(base);
    const auto R = c.nodes.size(0), d = c.nodes.size(2);
    const torch::Tensor last = c.nodes.gather(1, in.current.view({R, 1, 1}).expand({R, 1, d})).squeeze(1);  // (R, d)
    const torch::Tensor input = lstmInput(last, in.storage, in.battery);                                      // (R, d + 2)
    std::tie(c.hidden, c.cell) = torch::lstm_cell(input, {c.hidden, c.cell}, lstmInput_, lstmHidden_, lstmBiasInput_, lstmBiasHidden_);
    return scores(c, c.hidden.unsqueeze(1), in.mask.unsqueeze(1), in.localBias.defined() ? in.localBias.unsqueeze(1) : in.localBias)
        .squeeze(1);
  }

  StepScores replay(const InstanceBatch& batch, const Encoding& encoding, const DecodeRecord& record, std::int64_t K,
                    const torch::Tensor& localBias) override {
    const auto started = start(batch, encoding, K);
    auto& c = static_cast<PointerContext&>(*started);
    const auto R = c.nodes.size(0), T = record.action.size(1), d = c.nodes.size(2);
    const torch::Tensor last = c.nodes.gather(1, record.current.unsqueeze(2).expand({R, T, d}));  // (R, T, d)
    // Teacher forcing: every step's input is known from the record, so the LSTM runs over the
    // whole sequence in one call.
    const torch::Tensor input = lstmInput(last, record.storage, record.battery);  // (R, T, d + 2)
    const auto output = torch::lstm(input, {c.hidden.unsqueeze(0), c.cell.unsqueeze(0)},
                                    {lstmInput_, lstmHidden_, lstmBiasInput_, lstmBiasHidden_}, /*has_biases=*/true,
                                    /*num_layers=*/1, /*dropout=*/0.0, /*train=*/is_training(), /*bidirectional=*/false,
                                    /*batch_first=*/true);
    StepScores out;
    out.state = std::get<0>(output);  // (R, T, H)
    out.logProbability = scores(c, out.state, record.mask, localBias);
    return out;
  }

  std::int64_t stateDim() const override { return options_.lstmHidden; }
  bool hasRowPath() const override { return options_.attention != Attention::Area; }

  std::unique_ptr<RowScorer> rowScorer(const DecodeContext& base, std::int64_t b, std::int64_t n) override {
    const auto& c = static_cast<const PointerContext&>(base);
    std::unique_ptr<RowGlimpse> glimpse = glimpse_->row(c.glimpse, b, n);
    if (!glimpse) return nullptr;
    auto rows = [&](const torch::Tensor& t) { return t[b].narrow(0, 0, n).contiguous(); };
    return std::make_unique<PointerRowScorer>(std::move(glimpse), rows(c.nodes), rows(c.pointerRef), lstmInput_.contiguous(),
                                              lstmHidden_.contiguous(), (lstmBiasInput_ + lstmBiasHidden_).contiguous(),
                                              pointerQuery_->weight.contiguous(), pointerV_.contiguous(),
                                              c.hidden[b].contiguous(), options_.tanhClip);
  }

 private:
  static torch::Tensor lstmInput(const torch::Tensor& last, const torch::Tensor& storage, const torch::Tensor& battery) {
    return torch::cat({last, storage.unsqueeze(-1).to(last.dtype()), battery.unsqueeze(-1).to(last.dtype())}, -1);
  }

  /// Log-probabilities (R, T, n) from the LSTM outputs (R, T, H) under masks (R, T, n).
  torch::Tensor scores(const PointerContext& c, const torch::Tensor& hidden, const torch::Tensor& mask, const torch::Tensor& localBias) {
    const torch::Tensor context = glimpse_->forward(c.glimpse, hidden, mask);                        // (R, T, d)
    const torch::Tensor logits = additiveScores(c.pointerRef, pointerQuery_(context), pointerV_);   // (R, T, n)
    return finish(options_.tanhClip * torch::tanh(logits), mask, localBias);
  }

  PointerDecoderOptions options_;
  torch::Tensor lstmInput_, lstmHidden_, lstmBiasInput_, lstmBiasHidden_;
  nn::Linear lstmStart_{nullptr};
  Glimpse glimpse_{nullptr};
  nn::Linear pointerRef_{nullptr}, pointerQuery_{nullptr};
  torch::Tensor pointerV_;
};

}  // namespace

PointerDecoderOptions PointerDecoderOptions::of(const ModelConfig& config) {
  PointerDecoderOptions o;
  o.dim = config.embeddingDim;
  o.lstmHidden = config.lstmHidden;
  o.attention = config.attention;
  o.glimpse = GlimpseOptions::of(config.lstmHidden, config);
  o.tanhClip = config.tanhClip;
  o.local = {config.localTerm != LocalTerm::None, config.localWeight};
  return o;
}

Decoder makePointerDecoder(const PointerDecoderOptions& options) { return holderOf<Decoder, PointerDecoderImpl>(options); }

}  // namespace autowpt::neural
