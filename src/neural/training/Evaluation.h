#pragma once
// A model's figures on a set of instances (the paper's Min./Ave./Std.), as training validates
// and `eval` and the experiments report: every plan verified.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "neural/decoding/Decoding.h"

namespace autowpt::neural {

/// The paper's Min./Ave./Std. of total energy, mean UAV count and mean time per instance.
struct EvaluationSummary {
  double minEnergyJ = 0.0, meanEnergyJ = 0.0, stdEnergyJ = 0.0, meanUavs = 0.0, meanMs = 0.0;
  int instances = 0;
};
/// With a time limit, each decode is followed by local search until the limit (the decode's own
/// time counted), as `plan --time-limit`.
EvaluationSummary evaluateModel(Policy& model, const std::vector<Scenario>& scenarios, const DecodeOptions& decode,
                                torch::Device device, std::optional<double> timeLimitSeconds = std::nullopt);
/// The same over `instances` generated instances of `preset` with seeds seed, seed + 1, ….
EvaluationSummary evaluateModel(Policy& model, const std::string& preset, int n, int instances, std::uint64_t seed,
                                const DecodeOptions& decode, torch::Device device,
                                std::optional<double> timeLimitSeconds = std::nullopt);

}  // namespace autowpt::neural
