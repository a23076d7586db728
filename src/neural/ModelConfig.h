#pragma once
// The ATOM model configuration (SPEC §3), read from and written to JSON. Torch-free, so the CLI
// and the model file share it without LibTorch in their headers.

#include <string>

namespace autowpt::neural {

enum class Pooling { Mean, Sum, Max };
enum class FeatureSet {
  Paper,  ///< [x/S, y/S, D/C_max] as in the paper
  Full    ///< plus e_i/E_max (the default: the battery constraint depends on it)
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

  int featureCount() const { return features == FeatureSet::Full ? 4 : 3; }
  bool operator==(const ModelConfig&) const = default;
};

/// Parses a config document; unknown keys, wrong types and invalid values throw InputError
/// naming `source` and the field. Missing keys keep their defaults.
ModelConfig readModelConfig(const std::string& json, const std::string& source);
std::string writeModelConfig(const ModelConfig& config);

}  // namespace autowpt::neural
