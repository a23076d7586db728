// Entry point of libautowpt_neural_plugin.so, loaded by the CLI with dlopen on demand.

#include "neural/NeuralPlanner.h"

extern "C" const autowpt::neural::NeuralApi* autowpt_neural_api() {
  static const autowpt::neural::NeuralApi api{&autowpt::neural::planWithModel, &autowpt::neural::writeInitialModel,
                                              &autowpt::neural::trainModel, &autowpt::neural::evaluateModelFile,
                                              &autowpt::neural::averageModelFiles, &autowpt::neural::reconfigureModelFile};
  return &api;
}
