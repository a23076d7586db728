// autowpt.Scenario and autowpt.generate.

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <cstddef>
#include <filesystem>

#include "generate/Generator.h"
#include "generate/Presets.h"
#include "io/FileText.h"
#include "io/ScenarioJson.h"
#include "io/ScenarioLoader.h"
#include "Bindings.h"
#include "system/InputError.h"

namespace autowpt::python {

ScenarioPtr makeScenario(Scenario scenario, const std::string& source) {
  validateScenario(scenario, source);
  return std::make_shared<ScenarioHandle>(std::move(scenario));
}

std::string pathArgument(const py::object& path) {
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

void checkOutput(const std::string& path, const std::string& what, const std::vector<std::string>& inputs) {
  io::checkOutputPath(path, what);
  io::DistinctPaths paths;
  for (const std::string& input : inputs)
    if (!input.empty()) paths.input("the file it was loaded from", input);
  paths.output(what, path);
}

namespace {

/// A fresh read-only NumPy array of `count` doubles read `stride` bytes apart. A copy, never a
/// view: torch.from_numpy ignores the read-only flag, and an in-place op on a view would
/// change the immutable scenario under its precomputed problem data.
py::array_t<double> copyOut(const double* first, std::size_t count, std::size_t stride) {
  py::array_t<double> out(count);
  double* to = out.mutable_data();
  for (std::size_t k = 0; k < count; ++k) to[k] = *reinterpret_cast<const double*>(reinterpret_cast<const char*>(first) + k * stride);
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

py::array_t<double> copyOut2(const double* first, std::size_t rows, std::size_t rowStride) {
  py::array_t<double> out(std::vector<std::size_t>{rows, 2});
  double* to = out.mutable_data();
  for (std::size_t k = 0; k < rows; ++k) {
    const double* row = reinterpret_cast<const double*>(reinterpret_cast<const char*>(first) + k * rowStride);
    to[2 * k] = row[0];
    to[2 * k + 1] = row[1];
  }
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

void bindScenarioClass(py::module_& m) {
  py::class_<ScenarioHandle, std::shared_ptr<ScenarioHandle>>(m, "Scenario", R"(A validated scenario (immutable).

Load one with Scenario.load(path) (autowpt JSON, GeoJSON or CVRPLIB), build one with
Scenario.from_dict(d) or autowpt.generate(...). Positions, data sizes and energy() are
read-only NumPy copies, a fresh one at each access (changing one, even through torch.from_numpy,
never changes the scenario). Scenarios pickle and copy (multiprocessing, DataLoader workers).)")
      .def_static(
          "load",
          [](const py::object& given) {
            const std::string path = pathArgument(given);
            ScenarioPtr s = makeScenario(io::loadScenario(path), path);
            std::error_code ec;
            s->sourcePath = std::filesystem::absolute(path, ec).string();
            return s;
          },
          py::arg("path"), "Reads a scenario file (autowpt JSON, GeoJSON or CVRPLIB .vrp; a str or os.PathLike); raises InputError.")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& source) {
            return makeScenario(io::parseScenario(text, source), source);
          },
          py::arg("text"), py::arg("source") = "scenario.json", "Parses scenario text; `source` names it in errors (and its extension the format).")
      .def("to_json", [](const ScenarioHandle& s) { return io::writeScenarioJson(s.scenario); }, "The scenario as autowpt JSON text.")
      .def(
          "save",
          [](const ScenarioHandle& s, const py::object& given) {
            const std::string path = pathArgument(given);
            checkOutput(path, "Scenario.save", {s.sourcePath});
            io::writeTextFile(path, io::writeScenarioJson(s.scenario));
          },
          py::arg("path"),
          "Writes the scenario as autowpt JSON, with the CLI's output rules: never onto the file it was "
          "loaded from (nor through a symlink onto it); a device or FIFO is written directly.")
      .def_property_readonly("name", [](const ScenarioHandle& s) { return s.scenario.name; })
      .def_property_readonly("n", [](const ScenarioHandle& s) { return s.scenario.iotds.size(); }, "Number of IoTDs.")
      .def("__len__", [](const ScenarioHandle& s) { return s.scenario.iotds.size(); })
      .def_property_readonly("ids", [](const ScenarioHandle& s) {
        std::vector<std::string> ids;
        for (const Iotd& i : s.scenario.iotds) ids.push_back(i.id);
        return ids;
      })
      .def_property_readonly("depot", [](const ScenarioHandle& s) { return py::make_tuple(s.scenario.depot.x, s.scenario.depot.y); },
                             "(x, y) of the data center, metres.")
      .def_property_readonly("scale_m", [](const ScenarioHandle& s) { return s.scenario.scaleM(); }, "S of docs/model.md.")
      .def_property_readonly(
          "no_fly_zones",
          [](const ScenarioHandle& s) {
            auto ring = [](const Ring& corners) {
              py::array_t<double> out({corners.size(), std::size_t{2}});
              for (std::size_t k = 0; k < corners.size(); ++k) out.mutable_at(k, 0) = corners[k].x, out.mutable_at(k, 1) = corners[k].y;
              return out;
            };
            py::list zones;
            for (const NoFlyZone& zone : s.scenario.noFlyZones) {
              py::dict z;
              z["name"] = zone.name;
              z["polygon"] = ring(zone.outer);
              py::list holes;
              for (const Ring& hole : zone.holes) holes.append(ring(hole));
              z["holes"] = holes;
              zones.append(z);
            }
            return zones;
          },
          "The no-fly zones: dicts of name, polygon ((K, 2) corners, metres in the scenario frame) and holes.")
      .def_property_readonly("clearance_m", [](const ScenarioHandle& s) { return s.scenario.clearanceM; },
                             "The distance a UAV keeps from every no-fly zone, metres.")
      .def(
          "distance",
          [](const ScenarioHandle& s, std::size_t from, std::size_t to) {
            const std::size_t n = s.problem.size();
            if (from > n || to > n) throw py::index_error("Scenario.distance: nodes are 0 (the depot) … N");
            if (from == to) return 0.0;
            if (from == 0) return s.problem.distanceToDepot(to - 1);
            if (to == 0) return s.problem.distanceToDepot(from - 1);
            return s.problem.distance(from - 1, to - 1);
          },
          py::arg("a"), py::arg("b"),
          "The flown distance between nodes a and b (0 the depot, i + 1 IoTD i), metres: round the no-fly zones where there are any.")
      .def_property_readonly("battery_j", [](const ScenarioHandle& s) { return s.problem.batteryJ(); }, "E_max (inf: no limit).")
      .def_property_readonly("storage_mb", [](const ScenarioHandle& s) { return s.scenario.uav.storageMb; }, "C_max, MB.")
      .def_property_readonly(
          "positions",
          [](py::object self) {
            const auto& s = self.cast<const ScenarioHandle&>();
            if (s.scenario.iotds.empty()) return py::array_t<double>(std::vector<std::size_t>{0, 2});
            return copyOut2(&s.scenario.iotds[0].position.x, s.scenario.iotds.size(), sizeof(Iotd));
          },
          "(N, 2) IoTD positions, metres in the scenario frame (a read-only copy).")
      .def_property_readonly(
          "data_mb",
          [](py::object self) {
            const auto& s = self.cast<const ScenarioHandle&>();
            if (s.scenario.iotds.empty()) return py::array_t<double>(0);
            return copyOut(&s.scenario.iotds[0].dataMb, s.scenario.iotds.size(), sizeof(Iotd));
          },
          "(N,) data each IoTD uploads, MB (a read-only copy).")
      .def(
          "energy",
          [](py::object self) {
            const auto& s = self.cast<const ScenarioHandle&>();
            py::dict out;
            const std::size_t n = s.problem.size();
            if (n == 0) {
              for (const char* key : {"t_wpt_s", "t_collect_s", "energy_j"}) out[key] = py::array_t<double>(0);
              return out;
            }
            const ServiceTimes* first = &s.problem.service(0);
            out["t_wpt_s"] = copyOut(&first->wptSeconds, n, sizeof(ServiceTimes));
            out["t_collect_s"] = copyOut(&first->collectSeconds, n, sizeof(ServiceTimes));
            out["energy_j"] = copyOut(&first->energyJ, n, sizeof(ServiceTimes));
            return out;
          },
          "Per IoTD, the closed-form hover times and energy (`autowpt energy`): a dict of (N,) read-only "
          "copies t_wpt_s, t_collect_s, energy_j.")
      .def(py::pickle(
          [](const ScenarioHandle& s) { return py::make_tuple(io::writeScenarioJson(s.scenario)); },
          [](const py::tuple& state) {
            if (state.size() != 1) throw InputError("Scenario", "__setstate__", "", "is not a pickled Scenario");
            return makeScenario(io::parseScenario(state[0].cast<std::string>(), "scenario.json"), "pickle");
          }))
      .def("__copy__", [](const ScenarioPtr& s) { return s; }, "The scenario itself: it is immutable.")
      .def("__deepcopy__", [](const ScenarioPtr& s, const py::object&) { return s; }, py::arg("memo"),
           "The scenario itself: it is immutable.")
      .def("__repr__", [](const ScenarioHandle& s) {
        return "<autowpt.Scenario '" + s.scenario.name + "' with " + std::to_string(s.scenario.iotds.size()) + " IoTDs>";
      });
}

/// The generator: scenarios of a preset, its override keys, the presets.
void bindGenerator(py::module_& m) {
  m.def(
      "_generate",
      [](const std::string& preset, std::optional<std::size_t> n, std::uint64_t seed, const std::vector<std::string>& overrides) {
        generate::GeneratorSettings settings = generate::presetByName(preset);
        if (n && *n > generate::kMaxGeneratedIotds)
          throw InputError("generate", "n", std::to_string(*n), fmt::format("must be at most {}", generate::kMaxGeneratedIotds));
        if (n) settings.n = *n;
        generate::applyOverrides(settings, overrides, "generate");
        Scenario s = generate::generateScenario(settings, seed);
        return makeScenario(std::move(s), "generate");
      },
      py::arg("preset"), py::arg("n"), py::arg("seed"), py::arg("overrides"));
  m.def("override_keys", &generate::overrideKeys, "The keys generate() takes (those of `autowpt generate --set`).");
  m.def("preset_names", &generate::presetNames);
}

}  // namespace

void bindScenarios(py::module_& m) {
  bindScenarioClass(m);
  bindGenerator(m);
}

}  // namespace autowpt::python
