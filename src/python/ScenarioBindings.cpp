// autowpt.Scenario and autowpt.generate.

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstddef>

#include "generate/Generator.h"
#include "generate/Presets.h"
#include "io/FileText.h"
#include "io/ScenarioJson.h"
#include "io/ScenarioLoader.h"
#include "python/Bindings.h"
#include "system/InputError.h"

namespace autowpt::python {

ScenarioPtr makeScenario(Scenario scenario, const std::string& source) {
  validateScenario(scenario, source);
  return std::make_shared<ScenarioHandle>(std::move(scenario));
}

namespace {

/// A read-only NumPy view of `count` doubles `stride` bytes apart, kept alive by `owner`.
py::array_t<double> view(const double* first, std::size_t count, std::size_t stride, const py::object& owner) {
  py::array_t<double> out({count}, {stride}, first, owner);
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

py::array_t<double> view2(const double* first, std::size_t rows, std::size_t rowStride, const py::object& owner) {
  py::array_t<double> out({rows, std::size_t{2}}, {rowStride, sizeof(double)}, first, owner);
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

}  // namespace

void bindScenarios(py::module_& m) {
  py::class_<ScenarioHandle, std::shared_ptr<ScenarioHandle>>(m, "Scenario", R"(A validated scenario (immutable).

Load one with Scenario.load(path) (autowpt JSON, GeoJSON or CVRPLIB), build one with
Scenario.from_dict(d) or autowpt.generate(...). Positions, data sizes and energy() are NumPy
arrays that view the scenario's own memory (read-only).)")
      .def_static(
          "load", [](const std::string& path) { return makeScenario(io::loadScenario(path), path); },
          py::arg("path"), "Reads a scenario file (autowpt JSON, GeoJSON or CVRPLIB .vrp); raises InputError.")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& source) {
            return makeScenario(io::parseScenario(text, source), source);
          },
          py::arg("text"), py::arg("source") = "scenario.json", "Parses scenario text; `source` names it in errors (and its extension the format).")
      .def("to_json", [](const ScenarioHandle& s) { return io::writeScenarioJson(s.scenario); }, "The scenario as autowpt JSON text.")
      .def(
          "save", [](const ScenarioHandle& s, const std::string& path) { io::writeTextFile(path, io::writeScenarioJson(s.scenario)); },
          py::arg("path"), "Writes the scenario as autowpt JSON (a symlink is written through, a device or FIFO directly).")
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
      .def_property_readonly("battery_j", [](const ScenarioHandle& s) { return s.problem.batteryJ(); }, "E_max (inf: no limit).")
      .def_property_readonly("storage_mb", [](const ScenarioHandle& s) { return s.scenario.uav.storageMb; }, "C_max, MB.")
      .def_property_readonly(
          "positions",
          [](py::object self) {
            const auto& s = self.cast<const ScenarioHandle&>();
            if (s.scenario.iotds.empty()) return py::array_t<double>(std::vector<std::size_t>{0, 2});
            return view2(&s.scenario.iotds[0].position.x, s.scenario.iotds.size(), sizeof(Iotd), self);
          },
          "(N, 2) IoTD positions, metres in the scenario frame (a view, no copy).")
      .def_property_readonly(
          "data_mb",
          [](py::object self) {
            const auto& s = self.cast<const ScenarioHandle&>();
            if (s.scenario.iotds.empty()) return py::array_t<double>(0);
            return view(&s.scenario.iotds[0].dataMb, s.scenario.iotds.size(), sizeof(Iotd), self);
          },
          "(N,) data each IoTD uploads, MB (a view, no copy).")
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
            out["t_wpt_s"] = view(&first->wptSeconds, n, sizeof(ServiceTimes), self);
            out["t_collect_s"] = view(&first->collectSeconds, n, sizeof(ServiceTimes), self);
            out["energy_j"] = view(&first->energyJ, n, sizeof(ServiceTimes), self);
            return out;
          },
          "Per IoTD, the closed-form hover times and energy (`autowpt energy`): a dict of (N,) views "
          "t_wpt_s, t_collect_s, energy_j.")
      .def("__repr__", [](const ScenarioHandle& s) {
        return "<autowpt.Scenario '" + s.scenario.name + "' with " + std::to_string(s.scenario.iotds.size()) + " IoTDs>";
      });

  m.def(
      "_generate",
      [](const std::string& preset, std::optional<std::size_t> n, std::uint64_t seed, const std::vector<std::string>& overrides) {
        generate::GeneratorSettings settings = generate::presetByName(preset);
        if (n) settings.n = *n;
        for (const std::string& o : overrides) generate::applyOverride(settings, o);
        Scenario s = generate::generateScenario(settings, seed);
        return makeScenario(std::move(s), "generate");
      },
      py::arg("preset"), py::arg("n"), py::arg("seed"), py::arg("overrides"));
  m.def("override_keys", &generate::overrideKeys, "The keys generate() takes (those of `autowpt generate --set`).");
  m.def("preset_names", &generate::presetNames);
}

}  // namespace autowpt::python
