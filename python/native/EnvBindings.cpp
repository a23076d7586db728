// autowpt.Env: environment::BatchEnvironment in the shape rl4co users know (reset() → a dict of
// arrays, step(actions) → (observation, reward, done)).

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <cstring>
#include <optional>

#include "environment/BatchEnvironment.h"
#include "generate/Generator.h"
#include "generate/Presets.h"
#include "Bindings.h"
#include "system/InputError.h"

namespace autowpt::python {

namespace {

using environment::BatchEnvironment;

/// The most nodes (B·(N + 1)) a generated Env holds: about 2 GB.
constexpr std::size_t kMaxEnvNodes = 10'000'000;

struct EnvHandle {
  std::vector<ScenarioPtr> scenarios;
  std::shared_ptr<BatchEnvironment> env;
  // A generator spec draws a fresh batch at each reset: seeds nextSeed, nextSeed + 1, …
  std::optional<generate::GeneratorSettings> generator;
  std::size_t batchSize = 0;
  std::uint64_t nextSeed = 1;
  // The constructor draws the first batch (seeds seed … seed + B − 1) so that batch_size and
  // num_nodes answer at once; the first reset() without a seed hands out that batch.
  bool firstBatchUnused = false;

  void build(std::vector<ScenarioPtr> batch) {
    std::vector<Scenario> copies;
    for (const ScenarioPtr& s : batch) copies.push_back(s->scenario);
    env = std::make_shared<BatchEnvironment>(std::move(copies));
    scenarios = std::move(batch);
  }
  void draw() {
    std::vector<ScenarioPtr> batch;
    for (std::size_t b = 0; b < batchSize; ++b) batch.push_back(makeScenario(generate::generateScenario(*generator, nextSeed++), "Env"));
    build(std::move(batch));
  }
};

/// A read-only view of the environment's constant array, which keeps the environment alive.
template <typename T>
py::array_t<T> constantView(const std::shared_ptr<BatchEnvironment>& env, const std::vector<T>& data, std::vector<std::size_t> shape) {
  std::vector<std::size_t> strides(shape.size(), sizeof(T));
  for (std::size_t k = shape.size() - 1; k > 0; --k) strides[k - 1] = strides[k] * shape[k];
  auto* keep = new std::shared_ptr<BatchEnvironment>(env);
  py::capsule owner(keep, [](void* p) { delete static_cast<std::shared_ptr<BatchEnvironment>*>(p); });
  py::array_t<T> out(shape, strides, data.data(), owner);
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

/// A copy of a state array (state changes at every step; the observation must not).
py::array_t<bool> boolCopy(const std::vector<std::uint8_t>& data, std::vector<std::size_t> shape) {
  py::array_t<bool> out(shape);
  std::memcpy(out.mutable_data(), data.data(), data.size());
  return out;
}

template <typename T>
py::array_t<T> copy(const std::vector<T>& data) { return py::array_t<T>(data.size(), data.data()); }

py::dict observation(const EnvHandle& h) {
  const BatchEnvironment& e = *h.env;
  const std::size_t batch = e.batchSize(), nodes = e.nodes();
  py::dict obs;
  py::array_t<double> locs = constantView(h.env, e.positions(), {batch, nodes, 2});
  obs["locs"] = locs;
  obs["depot"] = locs[py::make_tuple(py::slice(0, static_cast<py::ssize_t>(batch), 1), 0)];
  obs["node_features"] = constantView(h.env, e.features(), {batch, nodes, BatchEnvironment::kFeatures});
  obs["current_node"] = copy(e.current());
  obs["storage_left"] = copy(e.storageLeft());
  obs["battery_left"] = copy(e.batteryLeft());
  obs["visited"] = boolCopy(e.visited(), {batch, nodes});
  obs["action_mask"] = boolCopy(e.mask(), {batch, nodes});
  obs["done"] = boolCopy(e.done(), {batch});
  obs["i"] = copy(e.stepsTaken());
  return obs;
}

std::unique_ptr<EnvHandle> fromScenarios(const std::vector<ScenarioPtr>& scenarios) {
  auto h = std::make_unique<EnvHandle>();
  h->build(scenarios);
  return h;
}

std::unique_ptr<EnvHandle> fromGenerator(const std::string& preset, std::size_t n, std::size_t batchSize, std::uint64_t seed,
                                         const std::vector<std::string>& overrides) {
  if (batchSize == 0) throw InputError("Env", "batch_size", "0", "must be at least 1");
  if (n > generate::kMaxGeneratedIotds)
    throw InputError("Env", "n", std::to_string(n), fmt::format("must be at most {}", generate::kMaxGeneratedIotds));
  // About 200 bytes a node (the scenario, its problem data, state and mask): checked before
  // anything is allocated, so a typo in batch_size is one line, not a MemoryError.
  if (batchSize > kMaxEnvNodes / (n + 1))
    throw InputError("Env", "batch_size", std::to_string(batchSize),
                     fmt::format("times N + 1 ({}) must be at most {} nodes", n + 1, kMaxEnvNodes));
  auto h = std::make_unique<EnvHandle>();
  h->generator = generate::presetByName(preset);
  h->generator->n = n;
  generate::applyOverrides(*h->generator, overrides, "overrides");
  h->batchSize = batchSize;
  h->nextSeed = seed;
  h->draw();
  h->firstBatchUnused = true;
  return h;
}

}  // namespace

void bindEnvironment(py::module_& m) {
  py::class_<EnvHandle>(m, "_Env")
      .def(py::init(&fromScenarios), py::arg("scenarios"))
      .def(py::init(&fromGenerator), py::arg("preset"), py::arg("n"), py::arg("batch_size"), py::arg("seed"), py::arg("overrides"))
      .def(
          "reset",
          [](EnvHandle& h, std::optional<std::uint64_t> seed) {
            if (h.generator && !seed && h.firstBatchUnused) {
              h.env->reset();
            } else if (h.generator) {
              if (seed) h.nextSeed = *seed;
              h.draw();
            } else {
              h.env->reset();
            }
            h.firstBatchUnused = false;
            return observation(h);
          },
          py::arg("seed") = py::none())
      .def(
          "step",
          [](EnvHandle& h, const py::array& given) {
            // Node numbers only: 2.9 is not node 2, True is not node 1 (a cast would say so).
            const char kind = given.dtype().kind();
            if (kind != 'i' && kind != 'u')
              throw InputError("Env.step", "actions", fmt::format("dtype {}", std::string(py::str(given.dtype()))),
                               "must be integer node numbers");
            const auto actions = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(given);
            if (actions.ndim() != 1 || static_cast<std::size_t>(actions.shape(0)) != h.env->batchSize())
              throw InputError("Env.step", "actions", "shape " + std::to_string(actions.ndim() == 1 ? actions.shape(0) : -1),
                               "must hold one node per row (" + std::to_string(h.env->batchSize()) + ")");
            h.env->step(actions.data());  // with the GIL held: two threads never step one environment at once
            h.firstBatchUnused = false;     // stepped without a reset(): the next reset() draws the next batch
            return py::make_tuple(observation(h), copy(h.env->reward()), boolCopy(h.env->done(), {h.env->batchSize()}));
          },
          py::arg("actions"))
      .def_property_readonly("batch_size", [](const EnvHandle& h) { return h.env->batchSize(); })
      .def_property_readonly("num_nodes", [](const EnvHandle& h) { return h.env->nodes(); })
      .def_property_readonly("scenarios", [](const EnvHandle& h) { return h.scenarios; })
      .def_property_readonly("all_done", [](const EnvHandle& h) { return h.env->allDone(); })
      .def(
          "plan",
          [](const EnvHandle& h, std::size_t b) {
            if (b >= h.env->batchSize()) throw py::index_error("row " + std::to_string(b));
            if (!h.env->done()[b]) throw InputError("Env.plan", "row", std::to_string(b), "is not done: its plan is not complete");
            PlanHandle p;
            p.scenario = h.scenarios[b];
            p.report = evaluatePlan(p.scenario->problem, h.env->plan(b));
            return p;
          },
          py::arg("row"));
}

}  // namespace autowpt::python
