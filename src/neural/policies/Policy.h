#pragma once
// The one policy interface (rl4co's shape: environment / policy = encoder + decoder / trainer +
// baseline). Every designer of docs/model.md is an Encoder and a Decoder behind it; decoding
// strategies, trainers, baselines, the model file and the plugin talk to Policy only.
//
//   encode   InstanceBatch → Encoding                      once per instance (and view)
//   start    Encoding → DecodeContext                      per-decode projections, LSTM state
//   step     DecodeContext + the environment's state → log p over the nodes   (one step)
//   replay   a recorded decode → every step's log p in one differentiable pass
//   rowScorer  the optional allocation-free CPU path for one row (decoding/FastDecoder.h)
//
// The environment (environment/Environment.h) owns the mask, the local term's b_j, the step and
// the reward; a decoder only turns what the environment shows it into scores.

#include <torch/torch.h>

#include <memory>

#include "neural/ModelConfig.h"
#include "neural/environment/Environment.h"

namespace autowpt::neural {

/// What every encoder gives: node embeddings and a pooled graph embedding (the critics use
/// both, whatever the designer).
struct Encoding {
  torch::Tensor nodes;  ///< (B, n, d) node embeddings (row 0: depot)
  torch::Tensor graph;  ///< (B, d) pooled graph embedding
};

/// A decoder's per-decode state: projections of the encoding computed once, and for recurrent
/// decoders the recurrent state, for B·K rows (row b·K + k decodes instance b).
class DecodeContext {
 public:
  virtual ~DecodeContext() = default;
  std::int64_t rowsPerInstance = 1;
};

/// What the environment shows the decoder before one step, for every row.
struct StepInput {
  torch::Tensor current;    ///< (R,) long, the node the UAV is at
  torch::Tensor storage;    ///< (R,) float64, C_t / C_max
  torch::Tensor battery;    ///< (R,) float64, E_t / E_max
  torch::Tensor mask;       ///< (R, n) bool, what may be chosen (docs/system-model.md)
  torch::Tensor localBias;  ///< (R, n) float, b_j of the local term; undefined without one
  /// (R, 4) float64, the remaining work and the way home (workShares); undefined unless the
  /// decoder's config has return_context.
  torch::Tensor work;
};

/// What a decode saw before each of its T steps, so that its log-probabilities can be
/// recomputed later in one batched pass with gradients (`replay`) instead of step by step.
struct DecodeRecord {
  torch::Tensor current;  ///< (R, T) long, the node before step t (0 at t = 0)
  torch::Tensor storage;  ///< (R, T) float64, C_t / C_max before step t
  torch::Tensor battery;  ///< (R, T) float64, E_t / E_max before step t
  torch::Tensor mask;     ///< (R, T, n) bool, the action mask at step t
  torch::Tensor action;   ///< (R, T) long, the node chosen at step t (0 once finished)
  torch::Tensor active;   ///< (R, T) bool, rows not finished before step t
};

/// A decoder's figures for all T recorded steps.
struct StepScores {
  torch::Tensor logProbability;  ///< (R, T, n) log p over the nodes, −inf where masked
  torch::Tensor state;           ///< (R, T, S) the decoder's state features (a2c's critic input)
};

/// The fast CPU path's view of a decoder for one row: scores over the rows still active
/// (unserved IoTDs and the depot; decoding/FastDecoder.cpp keeps them compact).
class RowScorer {
 public:
  virtual ~RowScorer() = default;
  /// The pointer logits u_j (before the local term) of the first `active` rows, row r holding
  /// node nodeAt[r]; `allowed` per row; `work` the 4 shares of workShares (null unless the
  /// config has return_context). A recurrent decoder advances its state here.
  virtual void score(std::int64_t current, double storage, double battery, const double* work, const char* allowed, int active,
                     float* logits) = 0;
  /// Row `to` takes row `from`'s data (the node of `to` was served and leaves the active set).
  virtual void moveRow(int from, int to) = 0;
};

class EncoderImpl : public torch::nn::Module {
 public:
  virtual Encoding forward(const InstanceBatch& batch) = 0;
};
TORCH_MODULE(Encoder);

class DecoderImpl : public torch::nn::Module {
 public:
  /// Starts decoding `encoding` (B instances), each instance `rowsPerInstance` times.
  virtual std::unique_ptr<DecodeContext> start(const InstanceBatch& batch, const Encoding& encoding,
                                               std::int64_t rowsPerInstance) = 0;
  /// Log-probabilities (R, n) of the next action, −inf where masked; advances a recurrent state.
  virtual torch::Tensor step(DecodeContext& context, const StepInput& input) = 0;
  /// The recorded steps (rows b·K + k of instance b) in one pass; `localBias` shaped as the
  /// record's mask, or undefined.
  virtual StepScores replay(const InstanceBatch& batch, const Encoding& encoding, const DecodeRecord& record,
                            std::int64_t rowsPerInstance, const torch::Tensor& localBias) = 0;
  /// S, the width of StepScores::state.
  virtual std::int64_t stateDim() const = 0;
  /// The fast CPU path for row `row` of a context started with one row per instance and
  /// `nodes` nodes (depot first); null when the decoder has none.
  virtual std::unique_ptr<RowScorer> rowScorer(const DecodeContext&, std::int64_t /*row*/, std::int64_t /*nodes*/) {
    return nullptr;
  }
  /// Whether rowScorer gives a fast path for this decoder's config.
  virtual bool hasRowPath() const { return false; }
  /// The learned weight w of the local term (1,), undefined without one.
  const torch::Tensor& localWeight() const { return localWeight_; }

 protected:
  /// Registers w when the model has a local term (every decoder's pointer may have one).
  void registerLocalWeight(bool learned, double initial);
  /// logits (…, n) + w·bias, masked −inf, log-softmaxed over the last dimension.
  torch::Tensor finish(torch::Tensor logits, const torch::Tensor& mask, const torch::Tensor& localBias) const;

 private:
  torch::Tensor localWeight_;
};
TORCH_MODULE(Decoder);

/// A designer: encoder + decoder, built by makePolicy from the model config.
class PolicyImpl : public torch::nn::Module {
 public:
  PolicyImpl(const ModelConfig& config, Encoder encoder, Decoder decoder);
  const ModelConfig& config() const { return config_; }
  Encoding encode(const InstanceBatch& batch) { return encoder->forward(batch); }
  Encoder encoder{nullptr};
  Decoder decoder{nullptr};

 private:
  ModelConfig config_;
};
TORCH_MODULE(Policy);

/// The registry: the designer and attention kind of `config` (ModelConfig.h lists them).
Policy makePolicy(const ModelConfig& config);
/// The encoder alone of config's designer (a critic's own encoder).
Encoder makeEncoder(const ModelConfig& config);

}  // namespace autowpt::neural
