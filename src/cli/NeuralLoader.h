#pragma once
// Finds and loads the neural plugin, once, on first use: the CLI looks beside its executable,
// the Python module beside itself (both in the build tree and in an installed tree).

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "neural/NeuralPlanner.h"

namespace autowpt::cli {

/// The plugin's functions, loaded from the first of `candidates` that exists (the last one is
/// named in the error when none does); later calls return the API loaded first. Throws
/// InputError if this build has no neural part or the plugin cannot be loaded.
const neural::NeuralApi& neuralApiFrom(const std::vector<std::filesystem::path>& candidates);

/// The CLI's plugin: beside the executable (the build tree), else in ../lib/autowpt (installed).
const neural::NeuralApi& neuralApi();

/// Makes the neural solvers (atom, pn, gnn, gpn) known to planning::prepareSolver, backed by
/// the plugin `api` returns, which loads only when one of them plans. Does nothing in a build
/// without them.
void installNeuralBackend(std::function<const neural::NeuralApi&()> api = neuralApi);

/// The model `--solver atom` uses without --model: $AUTOWPT_MODEL if set, else the first of
/// `shipped` that is a file. Throws InputError (naming the last candidate) when there is none.
std::string defaultModelPath(std::vector<std::filesystem::path> shipped);

/// A neural solver given no model file gets the shipped one (atom only: an InputError names the
/// other designers, which ship none). Does nothing for a classical solver or a given model.
void resolveModel(const std::string& solver, planning::SolveOptions& options, const std::vector<std::filesystem::path>& shipped);

/// The CLI's shipped model: ../share/autowpt/models/atom-paper.pt from the executable, where
/// both the build tree and `make install` put it (a copied binary never loads another tree's).
std::vector<std::filesystem::path> shippedModels();
std::string defaultModelPath();

/// The folder of the running executable (symlinks resolved).
std::filesystem::path executableDirectory();

}  // namespace autowpt::cli
