#include "cli/NeuralLoader.h"

#include <dlfcn.h>

#include <filesystem>
#include <string>

#include "system/InputError.h"

namespace autowpt::cli {

std::filesystem::path executableDirectory() {
  std::error_code ec;
  return std::filesystem::read_symlink("/proc/self/exe", ec).parent_path();
}

const neural::NeuralApi& neuralApi() {
#ifdef AUTOWPT_HAVE_TORCH
  static const neural::NeuralApi* api = [] {
    // Beside the executable (the build tree), else in ../lib/autowpt (an installed tree).
    const std::filesystem::path dir = executableDirectory();
    std::string path = (dir / "libautowpt_neural_plugin.so").string();
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) path = (dir / ".." / "lib" / "autowpt" / "libautowpt_neural_plugin.so").lexically_normal().string();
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

void installNeuralBackend() {
#ifdef AUTOWPT_HAVE_TORCH
  planning::setNeuralBackend([](const std::string& solver, const ProblemData& problem, const planning::SolveOptions& options) {
    return neuralApi().planWithModel(solver, problem, options);
  });
#endif
}

}  // namespace autowpt::cli
