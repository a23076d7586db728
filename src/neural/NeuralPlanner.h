#pragma once
// The neural planners as the CLI sees them: a torch-free interface, so the command line does
// not compile LibTorch headers.

#include <cstdint>
#include <string>

#include "system/Plan.h"

namespace autowpt::neural {

struct AtomPlanOptions {
  std::string modelPath;
  std::string decode = "greedy";  ///< greedy | sample:K | aug | aug:K
  std::string device = "cpu";     ///< cpu | cuda
  int threads = 0;                ///< 0: LibTorch's default
  std::uint64_t seed = 1;
};

/// Plans with an ATOM model file. Throws InputError for a bad model file or option.
Plan planWithAtom(const ProblemData& problem, const AtomPlanOptions& options);

/// Writes a randomly initialised model (config from `configPath`, or the SPEC §3 defaults).
void writeInitialModel(const std::string& configPath, std::uint64_t seed, const std::string& output);

/// What the neural plugin (libautowpt_neural_plugin.so) offers the CLI. The CLI loads it only
/// when a command needs it, so that the torch-free commands start in milliseconds instead of
/// waiting for LibTorch to load.
struct NeuralApi {
  Plan (*planWithAtom)(const ProblemData&, const AtomPlanOptions&);
  void (*writeInitialModel)(const std::string&, std::uint64_t, const std::string&);
};

}  // namespace autowpt::neural

/// The plugin's one entry point.
extern "C" const autowpt::neural::NeuralApi* autowpt_neural_api();

namespace autowpt::neural {

}  // namespace autowpt::neural
