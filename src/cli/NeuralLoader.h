#pragma once
// Finds and loads the neural plugin next to the executable, once, on first use.

#include <filesystem>

#include "neural/NeuralPlanner.h"

namespace autowpt::cli {

/// The plugin's functions; throws InputError if this build has no neural part or the plugin
/// cannot be loaded.
const neural::NeuralApi& neuralApi();

/// Makes the neural solvers (atom, pn, gnn, gpn) known to planning::solve, backed by the
/// plugin, which loads only when one of them plans. Does nothing in a build without them.
void installNeuralBackend();

/// The folder of the running executable (symlinks resolved).
std::filesystem::path executableDirectory();

}  // namespace autowpt::cli
