#pragma once
// imitation's side of the training loop: the run's labels, built (or loaded) once, drawn in a
// fresh order from the run's generator each epoch, each batch's cross-entropy of the teacher's
// tours (with DAgger, along the policy's own decodes too), and the held-out labels' loss.

#include <torch/torch.h>

#include <iosfwd>
#include <string>
#include <vector>

#include "neural/training/Baselines.h"
#include "neural/training/Imitation.h"

namespace autowpt::neural {

class ImitationPool {
 public:
  /// The trainer's own config, actor and generator (which draws the labels' order and
  /// symmetries): they must outlive the pool.
  ImitationPool(const TrainingConfig& config, std::string outDir, Policy& actor, torch::Device device, Rng& rng);

  /// The labels (built or loaded on the first call), and this epoch's order of them.
  void drawEpochOrder(std::ostream& progress);
  /// Instances [first, last) of batch `batchIndex` of the epoch's order: the loss to minimise
  /// (actorLoss); `reward` gets the teacher tours' log-likelihood per IoTD step, for the log.
  BaselineOutput batchLoss(int batchIndex, int first, int last, torch::Tensor& reward);
  /// Whether some labels are held out (heldout_labels), once the labels are there.
  bool hasHeldOut() const { return trainable_ != labels_.size(); }
  /// The held-out labels' cross-entropy per IoTD step, the loss the run trains (no symmetry).
  double heldOutLoss();

 private:
  /// The labels' log-likelihood under the actor, each label's likeliest equivalent tour
  /// (label_orders), seen through a random symmetry when `augment` (label_symmetries).
  TourLikelihood likelihood(const std::vector<const Label*>& labels, bool augment);

  const TrainingConfig& config_;
  std::string outDir_;
  Policy& actor_;
  torch::Device device_;
  Rng& rng_;
  std::vector<Label> labels_;      ///< the labelled pool, held-out labels last
  std::size_t trainable_ = 0;      ///< labels_[0, trainable_) are trained on
  std::vector<std::size_t> order_; ///< this epoch's order of labels_
};

}  // namespace autowpt::neural
