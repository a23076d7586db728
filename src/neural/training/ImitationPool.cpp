#include "neural/training/ImitationPool.h"

#include <fmt/format.h>

#include <algorithm>

#include "generate/Generator.h"
#include "system/InputError.h"

namespace autowpt::neural {

ImitationPool::ImitationPool(const TrainingConfig& config, std::string outDir, Policy& actor, torch::Device device, Rng& rng)
    : config_(config), outDir_(std::move(outDir)), actor_(actor), device_(device), rng_(rng) {}

void ImitationPool::drawEpochOrder(std::ostream& progress) {
  if (labels_.empty()) {
    RunLabels run = loadRunLabels(config_, outDir_, progress);
    labels_ = std::move(run.labels);
    trainable_ = run.trainable;
  }
  // This epoch's pool: pool_size labels in an order drawn from the run's generator (never the
  // held-out ones at the end).
  order_.resize(trainable_);
  for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
  for (std::size_t i = 0; i + 1 < order_.size(); ++i)
    std::swap(order_[i], order_[i + static_cast<std::size_t>(rng_.below(order_.size() - i))]);
  if (static_cast<int>(order_.size()) < config_.poolSize)
    throw InputError("pool_size", "", std::to_string(config_.poolSize),
                     fmt::format("is larger than the {} training labels: imitation draws each epoch from them", trainable_));
  if (config_.batchBySize)
    groupBatchesBySize(order_, static_cast<std::size_t>(config_.poolSize), labels_, static_cast<std::size_t>(config_.batchSize), rng_);
}

TourLikelihood ImitationPool::likelihood(const std::vector<const Label*>& labels, bool augment) {
  std::vector<Scenario> scenarios;
  for (const Label* label : labels)
    scenarios.push_back(generate::generateScenario(presetAt(config_.preset, config_.overrides, label->n), label->seed));
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  for (const auto& p : problems) pointers.push_back(&p);
  std::vector<SquareTransform> views;
  if (augment && config_.labelSymmetries)
    for (std::size_t b = 0; b < labels.size(); ++b) views.push_back(SquareTransform::fromIndex(static_cast<int>(rng_.below(8))));
  // The expert along the policy's own decodes in training only: the held-out loss stays the teacher's.
  return tourLikelihood(actor_, pointers, labels, config_.labelOrders, config_.labelStart == "likeliest",
                        /*rollouts=*/augment && config_.daggerWeight > 0.0, views, device_,
                        config_.labelReturns == "teacher" ? std::optional<double>(config_.returnWeight) : std::nullopt);
}

BaselineOutput ImitationPool::batchLoss(int batchIndex, int first, int last, torch::Tensor& reward) {
  // The labelled instances of this batch, in the epoch's shuffled order.
  std::vector<const Label*> labels;
  for (int b = first; b < last; ++b) labels.push_back(&labels_[order_[static_cast<std::size_t>(batchIndex * config_.batchSize + b)]]);
  const TourLikelihood l = likelihood(labels, /*augment=*/true);
  const torch::Tensor teacher = l.teacher.sum() / std::max(1.0, l.teacherSteps);  // per IoTD step
  reward = teacher.detach().reshape({1});  // mean_reward in the log: the teacher's tours, as without DAgger
  BaselineOutput out;
  out.actorLoss = -teacher;
  if (l.rollout.defined())
    out.actorLoss = -(1.0 - config_.daggerWeight) * teacher - config_.daggerWeight * l.rollout.sum() / std::max(1.0, l.rolloutSteps);
  return out;
}

double ImitationPool::heldOutLoss() {
  torch::NoGradGuard noGrad;
  actor_->eval();
  double sum = 0.0, steps = 0.0;
  for (std::size_t k = trainable_; k < labels_.size();) {
    std::vector<const Label*> batch;
    for (; k < labels_.size() && batch.size() < static_cast<std::size_t>(config_.batchSize); ++k) batch.push_back(&labels_[k]);
    const TourLikelihood part = likelihood(batch, /*augment=*/false);
    sum += part.teacher.sum().item<double>();
    steps += part.teacherSteps;
  }
  return -sum / std::max(1.0, steps);
}

}  // namespace autowpt::neural
