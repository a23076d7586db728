#include "neural/training/Baselines.h"

#include <fmt/format.h>

#include "system/InputError.h"

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {

/// V_φ(instance): its own graph encoder, the pooled embedding, a two-layer MLP.
class InstanceCriticImpl : public nn::Module {
 public:
  explicit InstanceCriticImpl(const TrainingConfig& config) {
    ModelConfig encoderConfig = config.model;
    encoderConfig.layers = config.criticLayers;
    encoder_ = register_module("encoder", GraphEncoder(encoderConfig));
    hidden_ = register_module("hidden", nn::Linear(config.model.embeddingDim, config.model.embeddingDim));
    out_ = register_module("out", nn::Linear(config.model.embeddingDim, 1));
  }
  /// (B,) value of each instance.
  torch::Tensor forward(const InstanceBatch& batch) {
    return out_(torch::relu(hidden_(encoder_->forward(batch).graph))).squeeze(1);
  }

 private:
  GraphEncoder encoder_{nullptr};
  nn::Linear hidden_{nullptr}, out_{nullptr};
};
TORCH_MODULE(InstanceCritic);

/// V(h_s(t)): a two-layer MLP on the decoder state.
class StateCriticImpl : public nn::Module {
 public:
  explicit StateCriticImpl(const ModelConfig& model) {
    const int d = model.embeddingDim;
    hidden_ = register_module("hidden", nn::Linear(2 * d + 2, d));
    out_ = register_module("out", nn::Linear(d, 1));
  }
  torch::Tensor forward(const torch::Tensor& state) { return out_(torch::relu(hidden_(state))).squeeze(-1); }

 private:
  nn::Linear hidden_{nullptr}, out_{nullptr};
};
TORCH_MODULE(StateCritic);

void saveCritic(const nn::Module& critic, torch::serialize::OutputArchive& archive) {
  torch::serialize::OutputArchive sub;
  critic.save(sub);
  archive.write("critic", sub);
}

void loadCritic(nn::Module& critic, torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive sub;
  archive.read("critic", sub);
  critic.load(sub);
}

torch::Tensor policyGradientLoss(const torch::Tensor& advantage, const torch::Tensor& logProbability) {
  return -(advantage.detach() * logProbability).mean();
}

/// reinforce: b = exponential moving average of the batch mean reward (β = ema_beta).
class ReinforceBaseline : public Baseline {
 public:
  explicit ReinforceBaseline(double beta) : beta_(beta) {}
  BaselineOutput evaluate(const BaselineInput& in) override {
    const double mean = in.reward.mean().item<double>();
    if (!initialised_) {
      average_ = mean;
      initialised_ = true;
    }
    BaselineOutput out;
    out.baselineMean = average_;
    out.actorLoss = policyGradientLoss(in.reward - average_, in.sampled.logProbability);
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
/// tenma: b = R_greedy + Q_φ(instance), Q_φ learns the residual R − R_greedy by MSE.
class CriticBaseline : public Baseline {
 public:
  CriticBaseline(const TrainingConfig& config, torch::Device device, bool greedyReference)
      : critic_(config), greedyReference_(greedyReference) {
    critic_->to(device);
  }
  BaselineOutput evaluate(const BaselineInput& in) override {
    torch::Tensor reference = torch::zeros_like(in.reward);
    if (greedyReference_) {
      // The real reward of the system: the current actor's greedy plan, no gradient.
      torch::NoGradGuard noGrad;
      // The same encoding as the sampled rollout, detached: the instance is not encoded twice.
      const Rollout greedy = rollout(in.actor, in.batch, {in.encoding.nodes.detach(), in.encoding.graph.detach()}, nullptr);
      reference = (-greedy.flightMetres / in.batch.scale).to(in.reward.dtype());
    }
    const torch::Tensor value = critic_->forward(in.batch);  // V (ac) or Q (tenma)
    const torch::Tensor baseline = reference + value.detach();
    BaselineOutput out;
    out.baselineMean = baseline.mean().item<double>();
    out.actorLoss = policyGradientLoss(in.reward - baseline, in.sampled.logProbability);
    out.criticLoss = torch::mse_loss(value, in.reward - reference);
    return out;
  }
  std::vector<torch::Tensor> parameters() override { return critic_->parameters(); }
  void save(torch::serialize::OutputArchive& a) const override { saveCritic(*critic_, a); }
  void load(torch::serialize::InputArchive& a) override { loadCritic(*critic_, a); }

 private:
  InstanceCritic critic_;
  bool greedyReference_;
};

/// a2c: a value per step V(h_s(t)) trained by MSE to the final R; advantage_t = R − V(s_t)
/// weights log p(π_t); entropy bonus.
class StepCriticBaseline : public Baseline {
 public:
  StepCriticBaseline(const TrainingConfig& config, torch::Device device)
      : critic_(config.model), entropyBonus_(config.entropyBonus) {
    critic_->to(device);
  }
  bool needsTrace() const override { return true; }
  BaselineOutput evaluate(const BaselineInput& in) override {
    torch::Tensor actor = torch::zeros({}, in.reward.options()), critic = torch::zeros({}, in.reward.options());
    torch::Tensor valueSum = torch::zeros({}, in.reward.options()), count = torch::zeros({}, in.reward.options());
    const double rows = static_cast<double>(in.reward.size(0));
    for (const RolloutStep& step : in.sampled.steps) {
      const torch::Tensor active = step.active.to(in.reward.dtype());
      const torch::Tensor value = critic_->forward(step.state.detach());  // the critic does not train the actor
      actor = actor - ((in.reward - value.detach()) * step.logProbability * active).sum() / rows -
              entropyBonus_ * (step.entropy * active).sum() / rows;
      critic = critic + ((value - in.reward).square() * active).sum();
      valueSum = valueSum + (value.detach() * active).sum();
      count = count + active.sum();
    }
    BaselineOutput out;
    out.actorLoss = actor;
    out.criticLoss = critic / count.clamp_min(1.0);
    out.baselineMean = (valueSum / count.clamp_min(1.0)).item<double>();
    return out;
  }
  std::vector<torch::Tensor> parameters() override { return critic_->parameters(); }
  void save(torch::serialize::OutputArchive& a) const override { saveCritic(*critic_, a); }
  void load(torch::serialize::InputArchive& a) override { loadCritic(*critic_, a); }

 private:
  StateCritic critic_;
  double entropyBonus_;
};

}  // namespace

std::vector<std::string> trainerNames() { return {"reinforce", "ac", "a2c", "tenma"}; }

std::unique_ptr<Baseline> makeBaseline(const TrainingConfig& config, torch::Device device) {
  if (config.trainer == "reinforce") return std::make_unique<ReinforceBaseline>(config.emaBeta);
  if (config.trainer == "ac") return std::make_unique<CriticBaseline>(config, device, false);
  if (config.trainer == "tenma") return std::make_unique<CriticBaseline>(config, device, true);
  if (config.trainer == "a2c") return std::make_unique<StepCriticBaseline>(config, device);
  throw InputError("trainer", "", config.trainer,
                   fmt::format("is not a known trainer (known: {})", fmt::join(trainerNames(), ", ")));
}

}  // namespace autowpt::neural
