#include "cli/NeuralLoader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "system/InputError.h"

namespace autowpt::cli {

namespace {
constexpr const char* kPluginFile = "libautowpt_neural_plugin.so";
}

std::filesystem::path executableDirectory() {
  std::error_code ec;
  return std::filesystem::read_symlink("/proc/self/exe", ec).parent_path();
}

const neural::NeuralApi& neuralApiFrom([[maybe_unused]] const std::vector<std::filesystem::path>& candidates) {
#ifdef AUTOWPT_HAVE_TORCH
  static const neural::NeuralApi* api = [&candidates] {
    std::string path = candidates.empty() ? std::string(kPluginFile) : candidates.back().lexically_normal().string();
    for (const auto& candidate : candidates) {
      std::error_code ec;
      if (std::filesystem::exists(candidate, ec)) {
        path = candidate.lexically_normal().string();
        break;
      }
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      throw InputError(path, "", "", std::string("cannot be loaded: ") + (why ? why : "unknown error"));
    }
    using Entry = const neural::NeuralApi* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "autowpt_neural_api"));
    if (!entry) throw InputError(path, "", "", "is not the autowpt neural plugin");
    return entry();
  }();
  return *api;
#else
  throw InputError("autowpt", "", "", "this build of autowpt has no neural part (configure with AUTOWPT_WITH_TORCH=ON)");
#endif
}

const neural::NeuralApi& neuralApi() {
  const std::filesystem::path dir = executableDirectory();
  return neuralApiFrom({dir / kPluginFile, dir / ".." / "lib" / "autowpt" / kPluginFile});
}

void installNeuralBackend([[maybe_unused]] std::function<const neural::NeuralApi&()> api) {
#ifdef AUTOWPT_HAVE_TORCH
  planning::setNeuralBackend([api = std::move(api)](const std::string& solver, const planning::SolveOptions& options) {
    return api().prepareModelPlanner(solver, options);
  });
#endif
}

std::string defaultModelPath(std::vector<std::filesystem::path> shipped) {
  const char* fromEnvironment = std::getenv("AUTOWPT_MODEL");
  if (fromEnvironment && *fromEnvironment) shipped = {fromEnvironment};
  for (const auto& candidate : shipped) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate.lexically_normal().string();
  }
  throw InputError("--model", "", shipped.empty() ? std::string() : shipped.back().lexically_normal().string(),
                   "was not given and the default model does not exist (pass --model FILE, set AUTOWPT_MODEL, "
                   "or use --solver savings)");
}

void resolveModel(const std::string& solver, planning::SolveOptions& options, const std::vector<std::filesystem::path>& shipped) {
  if (!planning::isNeuralSolver(solver) || !options.model.empty()) return;
  if (solver != "atom")
    throw InputError("--model", "", "",
                     "is required with --solver " + solver + ": autowpt ships a trained atom model only (train one with `autowpt train`)");
  options.model = defaultModelPath(shipped);
}

std::vector<std::filesystem::path> shippedModels() {
  return {executableDirectory() / ".." / "share" / "autowpt" / "models" / "atom-paper.pt"};
}

std::string defaultModelPath() { return defaultModelPath(shippedModels()); }

}  // namespace autowpt::cli
