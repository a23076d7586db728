// Entry point of libautowpt_neural_plugin.so, loaded by the CLI with dlopen on demand.

#include <iostream>

#include "neural/Device.h"
#include "neural/NeuralPlanner.h"
#include "neural/experiments/Experiment.h"

namespace {
void experimentToStdout(const autowpt::neural::ExperimentOptions& options) { autowpt::neural::runExperiment(options, std::cout); }
}  // namespace

extern "C" const autowpt::neural::NeuralApi* autowpt_neural_api() {
  autowpt::neural::quietBetaNotices();
  static const autowpt::neural::NeuralApi api{&autowpt::neural::prepareModelPlanner, &autowpt::neural::writeInitialModel,
                                              &autowpt::neural::trainModel, &autowpt::neural::evaluateModelFile,
                                              &autowpt::neural::averageModelFiles, &autowpt::neural::reconfigureModelFile,
                                              &experimentToStdout};
  return &api;
}
