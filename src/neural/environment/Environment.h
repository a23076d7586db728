#pragma once
// The one translator between scenarios and tensors (docs/model.md): a batch of scenarios
// (different N padded, with a padding mask) becomes node features, the communication graph
// and the per-instance constants; DecodeState steps UAVs through it under the action mask of
// docs/system-model.md; decoded sequences become Plans. Node 0 of every instance is the depot, node i is
// IoTD i − 1. Environment tensors are float64 so that the mask decides exactly as the verifier.

#include <torch/torch.h>

#include <vector>

#include "environment/RowEnvironment.h"
#include "neural/ModelConfig.h"
#include "system/Plan.h"

namespace autowpt::neural {

/// One of the 8 symmetries of the unit square, applied to normalised coordinates.
struct SquareTransform {
  bool swapXY = false;
  bool flipX = false;
  bool flipY = false;
  static SquareTransform fromIndex(int k) { return {(k & 4) != 0, (k & 1) != 0, (k & 2) != 0}; }
};

struct InstanceBatch {
  std::int64_t batchSize = 0;
  std::int64_t nodes = 0;              ///< max N + 1 over the batch
  std::vector<std::int64_t> sizes;     ///< N of each instance
  // Model inputs (float32 on the model's device).
  torch::Tensor iotdFeatures;          ///< (B, nodes, F); row 0 (depot) and padding are zero
  torch::Tensor depotFeatures;         ///< (B, 2)
  torch::Tensor padding;               ///< (B, nodes) bool, true where no node exists
  torch::Tensor edgeSource, edgeTarget;///< (E,) flat node indices b·nodes + i, IoTDs only, both directions and self loops
  torch::Tensor edgeInstance;          ///< (E,) instance of each edge
  torch::Tensor edgeCount;             ///< (B,) float, edges per instance
  // Environment constants (float64).
  torch::Tensor x, y;                  ///< (B, nodes) metres in the scenario frame
  torch::Tensor dataShare;             ///< (B, nodes) D_i / C_max (0 for depot and padding)
  torch::Tensor hoverShare;            ///< (B, nodes) e_i / E_max
  torch::Tensor flightSharePerMetre;   ///< (B, 1) P^F / (v · E_max)
  torch::Tensor scale;                 ///< (B,) float64, S of each instance (reward = −flight/S)
  torch::Tensor logitScale;            ///< (B,) float32 ESF factor of each instance; undefined when ESF is off
  /// Area attention (ModelConfig::attention = area): the cells of 2×2, 4×4 and 8×8 grids over
  /// the instance's normalised square (as the model sees it, after any transform), A = 84.
  torch::Tensor areaMembers;           ///< (B, A, nodes) float32, 1 where the node lies in the cell; undefined otherwise
  /// Neighbour attention (ModelConfig::sparseEncoder of the largest instance): for every node
  /// the M = sparseK + 2 nodes it attends to (depot, itself, its sparseK nearest; padding rows
  /// point at the depot), and the encoder's ESF factor for M keys. Undefined otherwise.
  torch::Tensor attentionNeighbours;   ///< (B, nodes, M) int64
  torch::Tensor neighbourLogitScale;   ///< (B,) float32, or undefined when ESF is off
  bool roundedDistances = false;
  /// Each instance's constants for the row form of the environment (the fast decoder), from
  /// which the tensors above are filled: one source of the numbers both forms decide on.
  std::vector<environment::RowConstants> rows;
  /// ModelConfig::returns, read by both decoders' masks and steps.
  ReturnRule returns = ReturnRule::Chosen;
};

/// The grid sizes of area attention, and their cell count A.
inline constexpr int kAreaGrids[] = {2, 4, 8};
inline constexpr std::int64_t kAreaCells = 2 * 2 + 4 * 4 + 8 * 8;

/// The reward of each row's plan (docs/model.md): R = −flight length / S, float32; rows b·K + k
/// are instance b's (`rowsPerInstance` = K).
torch::Tensor planReward(const InstanceBatch& batch, const torch::Tensor& flightMetres, std::int64_t rowsPerInstance = 1);

/// Builds the batch. `transforms[b]` (optional) applies a square symmetry to instance b's
/// normalised coordinates (decoding augmentation); the environment keeps true positions.
InstanceBatch makeBatch(const std::vector<const ProblemData*>& problems, const ModelConfig& config,
                        torch::Device device, const std::vector<SquareTransform>& transforms = {});

/// b_j of the pointer's local term (ModelConfig::localTerm) for every candidate j: from the
/// node `current` (B,) or (B, T) among the allowed nodes `mask` (B, n) or (B, T, n); rows of
/// `batch` repeated `rowsPerInstance` times (row b·K + k is instance b). Returns float32 shaped
/// as `mask` (values at masked entries are irrelevant: they become −inf). Undefined when the
/// config has no local term. Plain Euclidean distances, whatever the distance rule.
torch::Tensor localTermBias(const InstanceBatch& batch, const ModelConfig& config, const torch::Tensor& current,
                            const torch::Tensor& mask, std::int64_t rowsPerInstance = 1);

/// `scores` with −inf where `blocked` (bool, broadcastable to scores) is true, for a softmax
/// to follow. Without gradients `scores` (a temporary) is filled in place. With them a 0 / −inf
/// bias is added instead of masked_fill: the softmax already sends a zero gradient there, and the
/// addition passes the gradient through where masked_fill's backward copies it whole (a copy of
/// the largest tensor of a training step: 16 % of an imitation step at N = 300).
torch::Tensor withBlockedOut(torch::Tensor scores, const torch::Tensor& blocked);

class DecodeState {
 public:
  explicit DecodeState(const InstanceBatch& batch);

  /// (B, nodes) bool: what may be chosen now (docs/system-model.md). IoTD i iff unserved, D_i ≤ C_t and
  /// E_t − P^F(|c − p_i| + |p_i − p_0|)/v − e_i ≥ 0; the depot iff not at the depot; the depot
  /// alone when nothing else is allowed or the instance is done. With forced returns the depot
  /// only when no IoTD fits; with implied returns every unserved IoTD a fresh UAV can serve,
  /// and the depot only when all are served.
  torch::Tensor mask() const;
  /// Applies one action per instance (ignored for finished instances). Under implied returns
  /// an IoTD that does not fit is reached through the depot: flown |c − p_0| + |p_0 − p_i|, and
  /// served by a fresh UAV.
  void step(const torch::Tensor& action);
  bool allDone() const { return done_.all().item<bool>(); }

  const torch::Tensor& current() const { return current_; }       ///< (B,) long
  const torch::Tensor& batteryShare() const { return battery_; }   ///< (B,) E_t / E_max
  const torch::Tensor& storageShare() const { return storage_; }   ///< (B,) C_t / C_max
  const torch::Tensor& done() const { return done_; }
  const torch::Tensor& flownMetres() const { return flown_; }     ///< (B,) flight distance so far
  /// Actions taken so far, one (B,) tensor per step.
  const std::vector<torch::Tensor>& actions() const { return actions_; }
  /// Per step, (B,) bool: whether that step's IoTD was reached through the depot (implied
  /// returns); empty under the other rules.
  const std::vector<torch::Tensor>& returnsBefore() const { return returnsBefore_; }
  /// (B, 4) float64, what a return depends on besides the route so far (ModelConfig::
  /// returnContext): unserved data / C_max, unserved hover energy / E_max, unserved IoTDs / N,
  /// and the distance from the current node to the depot / S.
  torch::Tensor workShares() const;
  /// Upper bound on steps for a complete decode: a guard against a stuck decoder.
  std::int64_t maxSteps() const { return maxSteps_; }

 private:
  torch::Tensor distanceFrom(const torch::Tensor& node) const;  ///< (B, nodes) metres

  const InstanceBatch& batch_;
  torch::Tensor current_, battery_, storage_, served_, done_, real_, depotDistance_, flown_;
  torch::Tensor hereDistance_;  ///< (B, nodes) from the current node, computed once per step
  torch::Tensor iotdCount_;     ///< (B,) float64 N of each instance (at least 1), for workShares
  torch::Tensor freshFits_;     ///< (B, nodes) bool: IoTDs a fresh UAV from the depot can serve
  std::vector<torch::Tensor> actions_, returnsBefore_;
  std::int64_t maxSteps_;
};

/// workShares before every step of a recorded decode: `current` (R, T) the node before step t,
/// `action` (R, T) the node chosen at step t; rows b·K + k are instance b's. Returns (R, T, 4).
torch::Tensor workSharesOfRecord(const InstanceBatch& batch, const torch::Tensor& current, const torch::Tensor& action,
                                 std::int64_t rowsPerInstance = 1);

/// Splits instance b's action sequence into routes (IoTD indices) at the depot and, when
/// `returnsBefore` is not empty (DecodeState::returnsBefore), before each implied return.
Plan sequenceToPlan(const std::vector<torch::Tensor>& actions, const std::vector<torch::Tensor>& returnsBefore, std::int64_t b);

}  // namespace autowpt::neural
