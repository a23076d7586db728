#include "neural/training/Baselines.h"

#include <fmt/format.h>

#include "system/InputError.h"

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {

/// `model` with `layers` encoder layers.
ModelConfig withLayers(ModelConfig model, int layers) {
  model.layers = layers;
  return model;
}

/// V_φ(instance): its own encoder, the pooled embedding (width dim), a two-layer MLP.
class InstanceCriticImpl : public nn::Module {
 public:
  InstanceCriticImpl(Encoder encoder, int dim) {
    encoder_ = register_module("encoder", std::move(encoder));
    hidden_ = register_module("hidden", nn::Linear(dim, dim));
    out_ = register_module("out", nn::Linear(dim, 1));
  }
  /// (B,) value of each instance.
  torch::Tensor forward(const InstanceBatch& batch) {
    return out_(torch::relu(hidden_(encoder_->forward(batch).graph))).squeeze(1);
  }

 private:
  Encoder encoder_{nullptr};
  nn::Linear hidden_{nullptr}, out_{nullptr};
};
TORCH_MODULE(InstanceCritic);

/// V(s_t): a two-layer MLP (hidden width d) on the decoder state (width stateDim, the designer's).
class StateCriticImpl : public nn::Module {
 public:
  StateCriticImpl(int d, std::int64_t stateDim) {
    hidden_ = register_module("hidden", nn::Linear(stateDim, d));
    out_ = register_module("out", nn::Linear(d, 1));
  }
  torch::Tensor forward(const torch::Tensor& state) { return out_(torch::relu(hidden_(state))).squeeze(-1); }

 private:
  nn::Linear hidden_{nullptr}, out_{nullptr};
};
TORCH_MODULE(StateCritic);

/// Q_φ(instance) of tenma: a two-layer MLP on the actor's own encoding, detached — the graph
/// embedding and the mean embedding of the real nodes, (B, 2d). It only has to learn the small
/// residual R − R_greedy, so it needs no encoder of its own (which would double the encoder
/// work of every training step).
class ResidualCriticImpl : public nn::Module {
 public:
  /// d: the actor's embedding width.
  explicit ResidualCriticImpl(int d) {
    hidden_ = register_module("hidden", nn::Linear(2 * d, d));
    out_ = register_module("out", nn::Linear(d, 1));
    // Start at Q = 0, i.e. at the paper's baseline b = R_greedy. A random first guess biases
    // every advantage alike until the critic has caught up, and when training continues from a
    // trained actor (init_model) that bias pushed the whole policy towards randomness.
    torch::NoGradGuard noGrad;
    out_->weight.zero_();
    out_->bias.zero_();
  }
  /// (B,) residual value; nodes (B, n, d), graph (B, d), padding (B, n) true where no node.
  torch::Tensor forward(const torch::Tensor& nodes, const torch::Tensor& graph, const torch::Tensor& padding) {
    const torch::Tensor real = padding.logical_not().unsqueeze(2).to(nodes.dtype());  // (B, n, 1)
    const torch::Tensor mean = (nodes * real).sum(1) / real.sum(1).clamp_min(1.0);      // (B, d)
    return out_(torch::relu(hidden_(torch::cat({graph, mean}, 1)))).squeeze(1);
  }

 private:
  nn::Linear hidden_{nullptr}, out_{nullptr};
};
TORCH_MODULE(ResidualCritic);

/// A baseline with a learned critic: its parameters get their own optimizer, and it is saved
/// in the checkpoint under "critic".
template <typename Critic>
class WithCritic : public Baseline {
 public:
  std::vector<torch::Tensor> parameters() override { return critic_->parameters(); }
  void save(torch::serialize::OutputArchive& archive) const override {
    torch::serialize::OutputArchive sub;
    critic_->save(sub);
    archive.write("critic", sub);
  }
  void load(torch::serialize::InputArchive& archive) override {
    torch::serialize::InputArchive sub;
    archive.read("critic", sub);
    critic_->load(sub);
  }

 protected:
  WithCritic(Critic critic, torch::Device device) : critic_(std::move(critic)) { critic_->to(device); }
  Critic critic_;
};

torch::Tensor policyGradientLoss(const torch::Tensor& advantage, const torch::Tensor& logProbability) {
  return -(advantage.detach() * logProbability).mean();
}

/// reinforce: b = exponential moving average of the batch mean reward (β = ema_beta).
class ReinforceBaseline : public Baseline {
 public:
  explicit ReinforceBaseline(double beta) : beta_(beta) {}
  BaselineOutput evaluate(const BaselineInput& in) override {
    const double mean = in.batchMeanReward;
    if (!initialised_) {
      average_ = mean;
      initialised_ = true;
    }
    BaselineOutput out;
    out.baselineMean = average_;
    out.actorLoss = policyGradientLoss(in.reward - average_, in.logProbability);
    average_ = beta_ * average_ + (1.0 - beta_) * mean;
    return out;
  }
  void save(torch::serialize::OutputArchive& a) const override {
    a.write("baseline.average", torch::tensor({average_}, torch::kFloat64));
    a.write("baseline.initialised", torch::tensor({initialised_ ? 1 : 0}, torch::kInt64));
  }
  void load(torch::serialize::InputArchive& a) override {
    torch::Tensor average, initialised;
    a.read("baseline.average", average);
    a.read("baseline.initialised", initialised);
    average_ = average.item<double>();
    initialised_ = initialised.item<std::int64_t>() != 0;
  }

 private:
  double beta_;
  double average_ = 0.0;
  bool initialised_ = false;
};

/// ac: advantage R − V_φ(instance), critic by MSE to R (Bello et al.).
class CriticBaseline : public WithCritic<InstanceCritic> {
 public:
  // The critic's encoder is the actor's designer's kind, critic_layers deep.
  CriticBaseline(const TrainingConfig& config, torch::Device device)
      : WithCritic(InstanceCritic(makeEncoder(withLayers(config.model, config.criticLayers)), config.model.embeddingDim), device) {}
  BaselineOutput evaluate(const BaselineInput& in) override {
    const torch::Tensor value = critic_->forward(in.batch).repeat_interleave(in.samples);  // (B·K,)
    BaselineOutput out;
    out.baselineMean = value.mean().item<double>();
    out.actorLoss = policyGradientLoss(in.reward - value, in.logProbability);
    out.criticLoss = torch::mse_loss(value, in.reward);
    return out;
  }
};

/// tenma: b = R_greedy + Q_φ(instance), Q_φ learns the residual R − R_greedy by MSE.
class RealRewardBaseline : public WithCritic<ResidualCritic> {
 public:
  RealRewardBaseline(const TrainingConfig& config, torch::Device device) : WithCritic(ResidualCritic(config.model.embeddingDim), device) {}
  BaselineOutput evaluate(const BaselineInput& in) override {
    // The real reward of the system: the current actor's greedy plan, no gradient, decoded
    // from the same encoding as the sampled plan (the instance is not encoded twice).
    const Encoding fixed{in.encoding.nodes.detach(), in.encoding.graph.detach()};
    torch::Tensor reference;
    {
      torch::NoGradGuard noGrad;
      // Multi-start: each sample's greedy reference starts where the sample was forced to.
      const std::int64_t K = in.starts ? in.samples : 1;
      const Rollout greedy = in.decodes.decode({.samples = K, .forcedFirst = in.starts});
      reference = planReward(in.batch, greedy.flightMetres, K).to(in.reward.dtype());  // (B·K,) or (B,)
      if (!in.starts) reference = reference.repeat_interleave(in.samples);
    }
    const torch::Tensor residual = critic_->forward(fixed.nodes, fixed.graph, in.batch.padding).repeat_interleave(in.samples);
    const torch::Tensor baseline = reference + residual.detach();
    BaselineOutput out;
    out.baselineMean = baseline.mean().item<double>();
    out.actorLoss = policyGradientLoss(in.reward - baseline, in.logProbability);
    out.criticLoss = torch::mse_loss(residual, in.reward - reference);
    return out;
  }
};

/// pomo (Kwon et al. 2020): the K rollouts of an instance start at K different IoTDs, and its
/// baseline is their mean reward, shared by the K — no critic, no extra decode.
class SharedBaseline : public Baseline {
 public:
  BaselineOutput evaluate(const BaselineInput& in) override {
    const torch::Tensor perInstance = in.reward.view({-1, in.samples}).mean(1, /*keepdim=*/true);  // (B, 1)
    const torch::Tensor baseline = perInstance.expand({-1, in.samples}).reshape({-1});               // (B·K,)
    BaselineOutput out;
    out.baselineMean = baseline.mean().item<double>();
    out.actorLoss = policyGradientLoss(in.reward - baseline, in.logProbability);
    return out;
  }
  void save(torch::serialize::OutputArchive&) const override {}
  void load(torch::serialize::InputArchive&) override {}
};

/// imitation has no baseline: its loss is the teacher's cross-entropy (Imitation.h).
class NoBaseline : public Baseline {
 public:
  BaselineOutput evaluate(const BaselineInput&) override { throw std::logic_error("imitation has no baseline"); }
  void save(torch::serialize::OutputArchive&) const override {}
  void load(torch::serialize::InputArchive&) override {}
};

/// a2c: a value per step V(h_s(t)) trained by MSE to the final R; advantage_t = R − V(s_t)
/// weights log p(π_t); entropy bonus.
class StepCriticBaseline : public WithCritic<StateCritic> {
 public:
  StepCriticBaseline(const TrainingConfig& config, std::int64_t stateDim, torch::Device device)
      : WithCritic(StateCritic(config.model.embeddingDim, stateDim), device), entropyBonus_(config.entropyBonus) {}
  BaselineOutput evaluate(const BaselineInput& in) override {
    const Replay& steps = in.steps;  // (B, T) each; log-probabilities and entropies are 0 once finished
    const torch::Tensor value = critic_->forward(steps.state.detach());  // (B, T); the critic does not train the actor
    const torch::Tensor reward = in.reward.unsqueeze(1);                  // (B, 1)
    const double rows = static_cast<double>(in.reward.size(0));
    const torch::Tensor count = steps.active.sum().clamp_min(1.0);
    BaselineOutput out;
    out.actorLoss = -((reward - value.detach()) * steps.logProbability).sum() / rows - entropyBonus_ * steps.entropy().sum() / rows;
    out.criticLoss = ((value - reward).square() * steps.active).sum() / count;
    out.baselineMean = ((value.detach() * steps.active).sum() / count).item<double>();
    return out;
  }

 private:
  double entropyBonus_;
};

}  // namespace

namespace {

using BaselineFactory = std::unique_ptr<Baseline> (*)(const TrainingConfig&, std::int64_t stateDim, torch::Device);

/// The trainers by the names configs and --help use, in that order: each name's baseline.
const std::vector<std::pair<std::string, BaselineFactory>>& trainerRegistry() {
  static const std::vector<std::pair<std::string, BaselineFactory>> registry = {
      {"reinforce", [](const TrainingConfig& c, std::int64_t, torch::Device) -> std::unique_ptr<Baseline> { return std::make_unique<ReinforceBaseline>(c.emaBeta); }},
      {"ac", [](const TrainingConfig& c, std::int64_t, torch::Device d) -> std::unique_ptr<Baseline> { return std::make_unique<CriticBaseline>(c, d); }},
      {"a2c", [](const TrainingConfig& c, std::int64_t stateDim, torch::Device d) -> std::unique_ptr<Baseline> { return std::make_unique<StepCriticBaseline>(c, stateDim, d); }},
      {"tenma", [](const TrainingConfig& c, std::int64_t, torch::Device d) -> std::unique_ptr<Baseline> { return std::make_unique<RealRewardBaseline>(c, d); }},
      {"pomo", [](const TrainingConfig&, std::int64_t, torch::Device) -> std::unique_ptr<Baseline> { return std::make_unique<SharedBaseline>(); }},
      {"imitation", [](const TrainingConfig&, std::int64_t, torch::Device) -> std::unique_ptr<Baseline> { return std::make_unique<NoBaseline>(); }},
  };
  return registry;
}

}  // namespace

std::vector<std::string> trainerNames() {
  std::vector<std::string> names;
  for (const auto& [name, make] : trainerRegistry()) names.push_back(name);
  return names;
}

std::unique_ptr<Baseline> makeBaseline(const TrainingConfig& config, std::int64_t stateDim, torch::Device device) {
  for (const auto& [name, make] : trainerRegistry())
    if (name == config.trainer) return make(config, stateDim, device);
  throw InputError("trainer", "", config.trainer,
                   fmt::format("is not a known trainer (known: {})", fmt::join(trainerNames(), ", ")));
}

}  // namespace autowpt::neural
