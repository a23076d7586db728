#pragma once
// The ATOM model configuration (SPEC §3), read from and written to JSON. Torch-free, so the CLI
// and the model file share it without LibTorch in their headers.

#include <cstdint>
#include <string>
#include <vector>

namespace autowpt::neural {

enum class Pooling { Mean, Sum, Max };
enum class FeatureSet {
  Paper,  ///< [x/S, y/S, D/C_max] as in the paper
  Full    ///< plus e_i/E_max (the default: the battery constraint depends on it)
};

/// A size-invariant local term added to the pointer logits (issue 13; ELG/DAR-style):
/// u_j = C·tanh(c_j) + w·b_j with d_j the distance from the current node to candidate j (depot
/// included) and d_(k) the distance to the k-th nearest allowed candidate (the farthest allowed
/// one when fewer are allowed), so b_j has no unit and no N.
enum class LocalTerm {
  None,
  Linear,  ///< b_j = −d_j / d_(k) for the k nearest allowed, −1 beyond them
  Log      ///< b_j = −ln(max(d_j / d_(k), 10⁻³)) for the k nearest allowed, 0 beyond them
};

struct ModelConfig {
  int embeddingDim = 128;      ///< d
  int layers = 3;              ///< L self-attention layers
  int heads = 8;               ///< encoder attention heads
  int feedForwardDim = 512;    ///< FF width (ReLU)
  double commRangeM = 100.0;   ///< graph edges join IoTDs within this range …
  int nearestK = 0;            ///< … or, when > 0, each IoTD's k nearest (symmetrised)
  Pooling pooling = Pooling::Mean;
  FeatureSet features = FeatureSet::Full;
  int glimpseHeads = 1;        ///< decoder glimpse: 1 as in the paper, or multi-head
  double tanhClip = 10.0;      ///< pointer logits C·tanh(·)
  LocalTerm localTerm = LocalTerm::None;
  int localK = 50;             ///< k of the local term
  double localWeight = 0.0;    ///< w's initial value (w is learned); 0 plans exactly as without the term
  /// ESF (entropy-stable scaling): > 0 multiplies the encoder's attention logits, and with
  /// esfDecoder the decoder glimpse's, by max(1, ln(N + 1) / ln(esfTrainN + 1)) for an instance
  /// of N IoTDs; 1 at and below the trained size, so nothing changes there.
  int esfTrainN = 0;
  bool esfDecoder = true;

  int featureCount() const { return features == FeatureSet::Full ? 4 : 3; }
  /// The ESF factor for an instance of `iotds` IoTDs (1 when ESF is off).
  double esfFactor(std::int64_t iotds) const;
  bool operator==(const ModelConfig&) const = default;
};

/// Parses a config document; unknown keys, wrong types and invalid values throw InputError
/// naming `source` and the field. Missing keys keep their defaults.
ModelConfig readModelConfig(const std::string& json, const std::string& source);
std::string writeModelConfig(const ModelConfig& config);

/// The config with `key=value` assignments applied (keys and values as in the JSON; numbers,
/// strings and booleans written plainly): `autowpt model set`. Throws InputError as
/// readModelConfig does, naming `source`.
ModelConfig withAssignments(const ModelConfig& config, const std::vector<std::string>& assignments,
                            const std::string& source);

}  // namespace autowpt::neural
