// autowpt.Plan, plan(), verify() and Planner: the CLI's planning pipeline (solve → improve →
// verify) with its solver loaded once.

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <future>
#include <optional>
#include <thread>

#include "cli/NeuralLoader.h"
#include "io/FileText.h"
#include "io/PlanJson.h"
#include "io/Timeline.h"
#include "planning/Pipeline.h"
#include "Bindings.h"
#include "system/InputError.h"
#include "render/MapRenderer.h"
#include "system/Verifier.h"
#include "system/Units.h"

namespace autowpt::python {

namespace {

struct VerificationResult {
  bool ok = false;
  std::vector<std::string> violations;
};

/// planning::Planner with what the Python side passed, the model resolved as the CLI does.
struct PlannerHandle {
  std::unique_ptr<planning::Planner> planner;
};

std::vector<std::filesystem::path> g_shippedModels;

std::unique_ptr<PlannerHandle> makePlanner(const std::string& solver, std::optional<std::string> model, const std::string& decode,
                                           std::optional<double> improve, std::optional<std::size_t> improveIterations,
                                           const std::string& device, int threads, std::optional<double> timeLimit) {
  // As the CLI's --threads: 0 … 256, and no more than the cores (more only slow LibTorch down).
  if (threads < 0 || threads > 256)
    throw InputError("Planner", "threads", std::to_string(threads), "must be from 0 to 256 (0: LibTorch's default)");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (threads > cores) {
    const std::string note = fmt::format("autowpt: threads {}: this machine has {} cores; using {}", threads, cores, cores);
    if (PyErr_WarnEx(PyExc_RuntimeWarning, note.c_str(), 1) != 0) throw py::error_already_set();
    threads = cores;
  }
  planning::PlanRequest request;
  request.solver = solver;
  request.options.decode = decode;
  request.options.device = device;
  request.options.threads = threads;
  if (model) request.options.model = *model;
  if (improve && !(*improve >= 0.0 && *improve <= 86400.0))
    throw InputError("improve", "", std::to_string(*improve), "must be a number of seconds from 0 to 86400");
  request.improveSeconds = improve;
  request.improveIterations = improveIterations;
  request.timeLimitSeconds = timeLimit;  // checked by Planner before anything loads
  const bool neuralOptionsGiven = model.has_value() || decode != "greedy" || device != "cpu";
  planning::checkSolveOptions(solver, request.options, neuralOptionsGiven);
  cli::resolveModel(solver, request.options, g_shippedModels);
  auto handle = std::make_unique<PlannerHandle>();
  py::gil_scoped_release release;  // a model may take a while to load
  handle->planner = std::make_unique<planning::Planner>(request);
  return handle;
}

/// Python delivers signals to its main thread only, the one that imported the module.
const unsigned long g_mainThread = PyThread_get_thread_ident();

/// Whether a plan may take long enough to be worth interrupting: one that searches, or decodes a
/// model. A plain construction is a few microseconds to a second and runs inline (a worker
/// thread would cost more than a small plan).
bool worthInterrupting(const planning::PlanRequest& request) {
  return request.solver == "auto" || request.timeLimitSeconds || request.improveSeconds || request.improveIterations ||
         planning::isNeuralSolver(request.solver);
}

/// Plans without the GIL. On the main thread, a plan worth interrupting runs on a worker while
/// this thread polls Python's signals: Ctrl-C ends the search, and the best plan so far comes
/// back verified, with `interrupted` true (the interrupt is taken, not raised), as the CLI
/// writes it.
PlanHandle planWith(const PlannerHandle& planner, const ScenarioPtr& scenario, std::uint64_t seed) {
  PlanHandle out;
  out.scenario = scenario;
  std::atomic<bool> stop{false};
  Plan plan;
  if (PyThread_get_thread_ident() != g_mainThread || !worthInterrupting(planner.planner->request())) {
    py::gil_scoped_release release;
    plan = planner.planner->plan(scenario->problem, seed);
  } else {
    py::gil_scoped_release release;
    auto planning = std::async(std::launch::async, [&] { return planner.planner->plan(scenario->problem, seed, &stop); });
    while (planning.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Clear();
        stop = true;
      }
    }
    plan = planning.get();
  }
  out.report = evaluatePlan(scenario->problem, plan);
  return out;
}

py::array_t<double> column(const std::vector<double>& values) { return py::array_t<double>(values.size(), values.data()); }

py::dict routeDict(const ScenarioHandle& s, const RouteReport& r) {
  py::dict d;
  d["uav"] = r.uav;
  std::vector<std::size_t> iotds;
  std::vector<std::string> ids;
  std::vector<double> wpt, collect, energy;
  for (const StopReport& stop : r.stops) {
    iotds.push_back(stop.iotd);
    ids.push_back(s.scenario.iotds[stop.iotd].id);
    wpt.push_back(stop.wptSeconds);
    collect.push_back(stop.collectSeconds);
    energy.push_back(stop.energyJ);
  }
  d["iotds"] = iotds;
  d["ids"] = ids;
  d["t_wpt_s"] = column(wpt);
  d["t_collect_s"] = column(collect);
  d["energy_j"] = column(energy);
  d["distance_m"] = r.distanceM;
  d["route_energy_j"] = r.energyJ;
  d["data_mb"] = r.dataMb;
  d["duration_s"] = r.durationS;
  // The flown polyline, depot to depot, with each detour's waypoints round no-fly zones.
  std::vector<double> path{s.scenario.depot.x, s.scenario.depot.y};
  auto detour = [&](std::size_t leg) {
    for (const Point& p : r.viaOf(leg)) path.insert(path.end(), {p.x, p.y});
  };
  for (std::size_t k = 0; k < r.stops.size(); ++k) {
    detour(k);
    const Point at = s.scenario.iotds[r.stops[k].iotd].position;
    path.insert(path.end(), {at.x, at.y});
  }
  detour(r.stops.size());
  path.insert(path.end(), {s.scenario.depot.x, s.scenario.depot.y});
  py::array_t<double> polyline({path.size() / 2, std::size_t{2}});
  std::copy(path.begin(), path.end(), polyline.mutable_data());
  d["path"] = polyline;
  return d;
}

}  // namespace

void setShippedModels(std::vector<std::filesystem::path> candidates) { g_shippedModels = std::move(candidates); }

namespace {

/// The mission timeline (`plan --timeline`) as NumPy arrays, one entry per stop; return_s per UAV.
py::dict timelineOf(const PlanHandle& p) {
  const auto timelines = io::routeTimelines(p.scenario->problem, p.report);
  std::vector<double> uav, stop, iotd, arrival, wpt, collect, departure, battery, storage, returns;
  for (const io::RouteTimeline& t : timelines) {
    for (std::size_t k = 0; k < t.stops.size(); ++k) {
      const io::TimelineStop& s = t.stops[k];
      const ServiceTimes& service = p.scenario->problem.service(s.iotd);
      uav.push_back(t.uav);
      stop.push_back(static_cast<double>(k + 1));
      iotd.push_back(static_cast<double>(s.iotd));
      arrival.push_back(s.arrivalS);
      wpt.push_back(service.wptSeconds);
      collect.push_back(service.collectSeconds);
      departure.push_back(s.departureS);
      battery.push_back(s.batteryLeftJ);
      storage.push_back(units::bitsToMb(s.storageLeftBits));
    }
    returns.push_back(t.returnS);
  }
  py::dict d;
  d["uav"] = column(uav).attr("astype")("int64");
  d["stop"] = column(stop).attr("astype")("int64");
  d["iotd"] = column(iotd).attr("astype")("int64");
  d["arrival_s"] = column(arrival);
  d["wpt_s"] = column(wpt);
  d["collect_s"] = column(collect);
  d["departure_s"] = column(departure);
  d["battery_left_j"] = column(battery);
  d["storage_left_mb"] = column(storage);
  d["return_s"] = column(returns);
  return d;
}

using PlanClass = py::class_<PlanHandle>;

void bindVerification(py::module_& m) {
  py::class_<VerificationResult>(m, "Verification", "The verifier's verdict: ok, and the reasons when not.")
      .def_readonly("ok", &VerificationResult::ok)
      .def_readonly("violations", &VerificationResult::violations, "One sentence per violation; empty iff ok.")
      .def_property_readonly("reason", [](const VerificationResult& v) { return v.violations.empty() ? std::string() : v.violations.front(); })
      .def("__bool__", [](const VerificationResult& v) { return v.ok; })
      .def("__repr__", [](const VerificationResult& v) {
        return v.ok ? std::string("<autowpt.Verification ok>") : "<autowpt.Verification rejected: " + v.violations.front() + ">";
      });
}

/// Plan: pickling and copies, its routes and every figure.
PlanClass bindPlanFigures(py::module_& m) {
  PlanClass plan(m, "Plan", "A plan and every figure of its plan file (immutable; pickles and copies).");
  plan
      .def(py::pickle(
          [](const PlanHandle& p) { return py::make_tuple(p.scenario, io::writePlanJson(p.scenario->scenario, p.report)); },
          [](const py::tuple& state) {
            if (state.size() != 2) throw InputError("Plan", "__setstate__", "", "is not a pickled Plan");
            PlanHandle p;
            p.scenario = state[0].cast<ScenarioPtr>();
            p.report = io::readPlanJson(state[1].cast<std::string>(), "plan.json", p.scenario->scenario);
            return p;
          }))
      .def("__copy__", [](const PlanHandle& p) { return p; })
      .def("__deepcopy__", [](const PlanHandle& p, const py::object&) { return p; }, py::arg("memo"))
      .def_property_readonly("scenario", [](const PlanHandle& p) { return p.scenario; })
      .def_property_readonly("routes", [](const PlanHandle& p) {
        std::vector<std::vector<std::size_t>> routes;
        for (const RouteReport& r : p.report.routes) {
          routes.emplace_back();
          for (const StopReport& stop : r.stops) routes.back().push_back(stop.iotd);
        }
        return routes;
      }, "Per UAV, the IoTD indices (into Scenario.ids) in visiting order.")
      .def_property_readonly("route_ids", [](const PlanHandle& p) {
        std::vector<std::vector<std::string>> routes;
        for (const RouteReport& r : p.report.routes) {
          routes.emplace_back();
          for (const StopReport& stop : r.stops) routes.back().push_back(p.scenario->scenario.iotds[stop.iotd].id);
        }
        return routes;
      }, "Per UAV, the IoTD ids in visiting order.")
      .def_property_readonly("route_reports", [](const PlanHandle& p) {
        py::list out;
        for (const RouteReport& r : p.report.routes) out.append(routeDict(*p.scenario, r));
        return out;
      }, "Per UAV: its stops (indices, ids, t_wpt_s, t_collect_s, energy_j) and its distance, energy, data and duration.")
      .def_property_readonly("uav_count", [](const PlanHandle& p) { return p.report.uavCount; })
      .def_property_readonly("total_energy_j", [](const PlanHandle& p) { return p.report.totalEnergyJ; })
      .def_property_readonly("flight_energy_j", [](const PlanHandle& p) { return p.report.flightEnergyJ; })
      .def_property_readonly("hover_energy_j", [](const PlanHandle& p) { return p.report.hoverEnergyJ; })
      .def_property_readonly("total_distance_m", [](const PlanHandle& p) { return p.report.totalDistanceM; })
      .def_property_readonly("compute_ms", [](const PlanHandle& p) { return p.report.computeMs; })
      .def_property_readonly("makespan_s", [](const PlanHandle& p) { return p.report.makespanS; })
      .def_property_readonly("time_limit_s", [](const PlanHandle& p) { return p.report.timeLimitS; },
                             "The planning's wall-clock limit, or None.")
      .def_property_readonly("interrupted", [](const PlanHandle& p) { return p.report.interrupted; },
                             "Whether Ctrl-C ended the search: the best plan found so far, verified.")
      .def_property_readonly("solver", [](const PlanHandle& p) { return p.report.solver; })
      .def_property_readonly("model", [](const PlanHandle& p) { return p.report.model; });
  return plan;
}

/// Plan's outputs: its file, map and timeline (the CLI's output rules).
void bindPlanOutputs(PlanClass& plan) {
  plan.def("to_json", [](const PlanHandle& p) { return io::writePlanJson(p.scenario->scenario, p.report); }, "The plan file's text (docs/file-formats.md).")
      .def(
          "save",
          [](const PlanHandle& p, const py::object& given, bool allowInfeasible) {
            const std::string path = pathArgument(given);
            checkOutput(path, "Plan.save", {p.scenario->sourcePath, p.sourcePath});
            // The CLI writes verified plans only; an evaluate() plan of your own may not be one.
            const auto violations = verifyPlan(p.scenario->scenario, p.report).violations;
            if (!violations.empty() && !allowInfeasible)
              throw InputError("Plan.save", "", path,
                               fmt::format("this plan fails the verifier ({} violation{}, the first: {}): pass "
                                           "allow_infeasible=True to write it anyway",
                                           violations.size(), violations.size() == 1 ? "" : "s", violations.front()));
            io::writeTextFile(path, io::writePlanJson(p.scenario->scenario, p.report));
          },
          py::arg("path"), py::arg("allow_infeasible") = false,
          "Writes the plan file (as `plan -o`, with its output rules: never onto the scenario's or the plan's "
          "own file). A plan the verifier rejects raises InputError unless allow_infeasible=True.")
      .def(
          "map",
          [](const PlanHandle& p, const py::object& given) {
            const std::string path = pathArgument(given);
            render::checkMapPath(path);
            checkOutput(path, "Plan.map", {p.scenario->sourcePath, p.sourcePath});
            io::writeTextFile(path, render::renderMapBytes(p.scenario->scenario, p.report, path));
          },
          py::arg("path"), "Draws the map `plan --map` draws (.svg or .png; the CLI's output rules).")
      .def("timeline", &timelineOf, "The mission timeline (`plan --timeline`) as arrays, one entry per stop; return_s per UAV.")
      .def("__repr__", [](const PlanHandle& p) {
        return "<autowpt.Plan " + p.report.solver + ": " + std::to_string(p.report.uavCount) + " UAVs, " +
               std::to_string(p.report.totalEnergyJ) + " J>";
      });
}

/// evaluate, verify and the package's plan readers.
void bindPlanFunctions(py::module_& m) {
  m.def(
      "evaluate",
      [](const ScenarioPtr& scenario, const std::vector<std::vector<std::size_t>>& routes, const std::string& solver) {
        Plan plan;
        plan.solver = solver;
        const std::size_t n = scenario->scenario.iotds.size();
        for (std::size_t r = 0; r < routes.size(); ++r) {
          for (std::size_t i : routes[r])
            if (i >= n)
              throw InputError("evaluate", "routes[" + std::to_string(r) + "]", std::to_string(i),
                               "is not an IoTD index (0 … " + std::to_string(n - 1) + ")");
          plan.routes.push_back(Route{routes[r]});
        }
        PlanHandle p;
        p.scenario = scenario;
        p.report = evaluatePlan(scenario->problem, plan);
        return p;
      },
      py::arg("scenario"), py::arg("routes"), py::arg("solver") = "custom",
      "A Plan of your own routes (IoTD indices per UAV) with every figure computed; whether it is "
      "feasible is verify()'s business.");
  m.def(
      "_load_plan",
      [](const std::string& text, const std::string& source, const ScenarioPtr& scenario) {
        PlanHandle p;
        p.scenario = scenario;
        p.report = io::readPlanJson(text, source, scenario->scenario);
        std::error_code ec;
        if (std::filesystem::exists(source, ec)) p.sourcePath = std::filesystem::absolute(source, ec).string();
        return p;
      },
      py::arg("text"), py::arg("source"), py::arg("scenario"));
  m.def(
      "verify",
      [](const ScenarioPtr& scenario, const PlanHandle& plan) {
        VerificationResult v;
        v.violations = verifyPlan(scenario->scenario, plan.report).violations;
        v.ok = v.violations.empty();
        return v;
      },
      py::arg("scenario"), py::arg("plan"),
      "The independent verifier (`autowpt verify`): every IoTD once, storage and battery, every stated figure.");
  m.def(
      "_verify_text",
      [](const ScenarioPtr& scenario, const std::string& text, const std::string& source) {
        VerificationResult v;
        try {
          v.violations = verifyPlan(scenario->scenario, io::readPlanJson(text, source, scenario->scenario)).violations;
        } catch (const io::PlanMismatch& mismatch) {  // a plan of another scenario: rejected, as `verify` does
          v.violations = {mismatch.what()};
        }
        v.ok = v.violations.empty();
        return v;
      },
      py::arg("scenario"), py::arg("text"), py::arg("source"));
}

void bindPlanner(py::module_& m) {
  py::class_<PlannerHandle>(m, "Planner", R"(A planner with its solver loaded once (a neural model is read here).

plan(scenario, seed=1) runs the CLI's pipeline (solve, optional local search, verify) and
releases the GIL, so several threads may plan with one Planner at once.)")
      .def(py::init(&makePlanner), py::arg("solver") = "auto", py::arg("model") = py::none(), py::arg("decode") = "greedy",
           py::arg("improve") = py::none(), py::arg("improve_iterations") = py::none(), py::arg("device") = "cpu",
           py::arg("threads") = 1, py::arg("time_limit") = py::none())
      .def_property_readonly("solver", [](const PlannerHandle& p) { return p.planner->request().solver; })
      .def_property_readonly("model", [](const PlannerHandle& p) { return p.planner->request().options.model; })
      .def("plan", &planWith, py::arg("scenario"), py::arg("seed") = 1, "The verified plan of `scenario`.");
}

}  // namespace

void bindPlanning(py::module_& m) {
  bindVerification(m);
  PlanClass plan = bindPlanFigures(m);
  bindPlanOutputs(plan);
  bindPlanFunctions(m);
  bindPlanner(m);
}

}  // namespace autowpt::python
