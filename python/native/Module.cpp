// The extension module autowpt._autowpt; python/autowpt/__init__.py is the package users import.

#include <dlfcn.h>

#include <filesystem>

#include "cli/NeuralLoader.h"
#include "Bindings.h"
#include "system/InputError.h"

namespace autowpt::python {
void setShippedModels(std::vector<std::filesystem::path> candidates);
}

namespace {

/// This module's folder: build/python/autowpt in the build tree, PREFIX/lib/python3/dist-packages/autowpt installed.
std::filesystem::path moduleDirectory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&moduleDirectory), &info) == 0 || !info.dli_fname) return {};
  std::error_code ec;
  const std::filesystem::path path = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? std::filesystem::path(info.dli_fname).parent_path() : path.parent_path();
}

}  // namespace

PYBIND11_MODULE(_autowpt, m) {
  namespace py = pybind11;
  using namespace autowpt;
  m.doc() = "autowpt: UAV mission planning for WPT-assisted IoT fields (C++ core).";
  m.attr("__version__") = AUTOWPT_VERSION;
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);

  // The neural plugin and the shipped model, where a pip install (inside the package), the build
  // tree and `make install` put them relative to this module (the CLI finds them relative to its
  // executable the same way).
  const std::filesystem::path here = moduleDirectory();
  const std::filesystem::path buildTree = here / ".." / "..";  // build/python/autowpt → build
  const std::filesystem::path prefix = here / ".." / ".." / ".." / "..";  // PREFIX/lib/python3/dist-packages/autowpt → PREFIX
  const std::vector<std::filesystem::path> plugins = {here / "libautowpt_neural_plugin.so",
                                                      buildTree / "src" / "cli" / "libautowpt_neural_plugin.so",
                                                      prefix / "lib" / "autowpt" / "libautowpt_neural_plugin.so"};
  cli::installNeuralBackend([plugins]() -> const neural::NeuralApi& { return cli::neuralApiFrom(plugins); });
  python::setShippedModels({here / "models" / "atom-paper.pt",
                            buildTree / "src" / "share" / "autowpt" / "models" / "atom-paper.pt",
                            prefix / "share" / "autowpt" / "models" / "atom-paper.pt"});

  python::bindScenarios(m);
  python::bindPlanning(m);
  python::bindEnvironment(m);
}
