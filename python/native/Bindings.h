#pragma once
// The Python module autowpt._autowpt (pybind11): what its parts share. Scenarios and plans are
// immutable on the Python side, held by shared pointers, so NumPy views of their arrays stay
// valid as long as any Python object refers to them.

#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include "system/Plan.h"
#include "system/ProblemData.h"
#include "system/Scenario.h"

namespace autowpt::python {

namespace py = pybind11;

/// A validated scenario and its precomputed problem data (the ProblemData points into it).
struct ScenarioHandle {
  explicit ScenarioHandle(Scenario s) : scenario(std::move(s)), problem(scenario) {}
  ScenarioHandle(const ScenarioHandle&) = delete;
  ScenarioHandle& operator=(const ScenarioHandle&) = delete;
  Scenario scenario;
  ProblemData problem;
  std::string sourcePath;  ///< the file Scenario.load read (absolute), empty for one built in memory
};
using ScenarioPtr = std::shared_ptr<ScenarioHandle>;

/// A verified plan with every figure evaluatePlan computes, and its scenario.
struct PlanHandle {
  ScenarioPtr scenario;
  PlanReport report;
  std::string sourcePath;  ///< the plan file load_plan read (absolute), else empty
};

/// Validates `scenario` (InputError naming `source`) and wraps it.
ScenarioPtr makeScenario(Scenario scenario, const std::string& source);

/// A path argument as Python gives it: str or any os.PathLike (pathlib.Path).
std::string pathArgument(const py::object& path);

/// The CLI's output rules for a save from Python (`what`: "Plan.save", …): checkOutputPath,
/// and none of `inputs` (files the objects came from) may be written, not through a symlink
/// either. Throws InputError.
void checkOutput(const std::string& path, const std::string& what, const std::vector<std::string>& inputs);

void bindScenarios(py::module_& m);
void bindPlanning(py::module_& m);
void bindEnvironment(py::module_& m);

}  // namespace autowpt::python
