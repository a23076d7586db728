#include "cli/Commands.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "cli/NeuralLoader.h"
#include "cli/ProgressLine.h"
#include "cli/StopOnSignal.h"
#include "generate/Generator.h"
#include "planning/Pipeline.h"
#include "io/Csv.h"
#include "io/FileText.h"
#include "io/GeoJson.h"
#include "io/PlanJson.h"
#include "io/QgcPlan.h"
#include "io/Timeline.h"
#include "io/ScenarioJson.h"
#include "io/ScenarioLoader.h"
#include "render/MapRenderer.h"
#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt::cli {

namespace {

/// -o PATH, with no -o meaning stdout.
std::string outputOrStdout(const std::string& path) { return path.empty() ? "-" : path; }

/// A mission file an export may touch: DIR/uav-K.plan.
struct MissionFile {
  std::string path;
  std::size_t uav = 0;  ///< K
};

/// The mission files an export into `folder` may touch: every uav-K.plan there (K a number
/// without leading zeros, regular files only). Each is written or, when this plan has fewer
/// UAVs than K, removed, so each counts as an output from the start.
std::vector<MissionFile> missionFilesIn(const std::string& folder) {
  std::vector<MissionFile> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 10 || name.size() > 20 || name.rfind("uav-", 0) != 0 || !name.ends_with(".plan")) continue;
    const std::string digits = name.substr(4, name.size() - 9);
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::size_t uav = std::stoull(digits);
    if (name != fmt::format("uav-{}.plan", uav)) continue;
    if (entry.is_symlink(ec) || !entry.is_regular_file(ec)) continue;
    files.push_back({entry.path().string(), uav});
  }
  std::sort(files.begin(), files.end(), [](const MissionFile& a, const MissionFile& b) { return a.path < b.path; });
  return files;
}

/// A folder of missions describes one plan: the uav-K.plan files of an earlier plan with more
/// UAVs than this one (K > count) are removed, and each removal is said. `existing` comes from
/// missionFilesIn, checked against every input and output before planning.
void removeStaleMissions(const std::vector<MissionFile>& existing, std::size_t count) {
  std::error_code ec;
  for (const MissionFile& file : existing)
    if (file.uav > count && std::filesystem::remove(file.path, ec))
      std::cerr << fmt::format("{}: removed (left from an earlier plan with more UAVs)\n", file.path);
}

}  // namespace

int runModelInit(const ModelInitArgs& args) {
  io::checkOutputPath(args.output, "-o");
  const std::string designer = neuralApi().writeInitialModel(args.config, args.seed, args.output);
  std::cout << fmt::format("{}: untrained {} model written\n", args.output, designer);
  return 0;
}

int runModelAverage(const ModelAverageArgs& args) {
  io::checkOutputPath(args.output, "-o");
  neuralApi().averageModelFiles(args.inputs, args.output);
  std::cout << fmt::format("{}: mean of the weights of {} models written\n", args.output, args.inputs.size());
  return 0;
}

int runModelSet(const ModelSetArgs& args) {
  io::checkOutputPath(args.output, "-o");
  neuralApi().reconfigureModelFile(args.input, args.assignments, args.output);
  std::cout << fmt::format("{}: {} with {} written\n", args.output, args.input, fmt::join(args.assignments, ", "));
  return 0;
}

int runTrain(const neural::TrainOptions& args) {
  if (!args.resume && args.configPath.empty()) throw InputError("--config", "", "", "is required (unless --resume)");
  neuralApi().trainModel(args);
  return 0;
}

int runEval(const neural::EvalOptions& args) {
  neural::EvalOptions options = args;
  if (options.modelPath.empty()) options.modelPath = defaultModelPath();
  neuralApi().evaluateModelFile(options);
  return 0;
}

int runExperiment(const neural::ExperimentOptions& args) {
  neuralApi().runExperiment(args);
  return 0;
}

int runGenerate(const GenerateArgs& args) {
  generate::GeneratorSettings settings = generate::presetByName(args.preset);
  if (args.n) settings.n = *args.n;
  generate::applyOverrides(settings, args.overrides, "--set", args.n ? "--n" : "");
  io::checkOutputPath(outputOrStdout(args.output), "-o");
  const Scenario scenario = generate::generateScenario(settings, args.seed);
  io::writeTextFile(outputOrStdout(args.output), io::writeScenarioJson(scenario));
  return 0;
}

int runEnergy(const EnergyArgs& args) {
  const Scenario scenario = io::loadScenario(args.scenario);
  const EnergyModel energy(scenario.uav, scenario.radio);
  std::string out = "id,data_mb,t_wpt_s,t_collect_s,energy_j\n";
  for (const Iotd& iotd : scenario.iotds) {
    const ServiceTimes s = energy.service(iotd.dataBits());
    out += fmt::format("{},{},{:.9g},{:.9g},{:.9g}\n", io::csvField(iotd.id), iotd.dataMb, s.wptSeconds, s.collectSeconds, s.energyJ);
  }
  std::cout << out << std::flush;
  return 0;
}

int runPlan(const PlanArgs& args) {
  installNeuralBackend();
  planning::PlanRequest request;
  request.solver = args.solver;
  request.options.seed = args.seed;
  request.options.model = args.model;
  request.options.decode = args.decode;
  request.options.device = args.device;
  request.options.threads = args.threads;
  request.improveSeconds = args.improveSeconds;
  request.improveIterations = args.improveIterations;
  request.timeLimitSeconds = args.timeLimitSeconds;
  planning::checkPlanRequest(request);
  // The solver and its options are checked before anything loads or plans.
  planning::checkSolveOptions(args.solver, request.options, args.neuralOptionsGiven);
  resolveModel(args.solver, request.options, shippedModels());
  // Every output is checked before any planning, so a bad path costs nothing.
  const std::string output = outputOrStdout(args.output);
  io::checkOutputPath(output, "-o");
  if (!args.map.empty()) {
    render::checkMapPath(args.map);
    io::checkOutputPath(args.map, "--map");
  }
  if (!args.geojson.empty()) io::checkOutputPath(args.geojson, "--geojson");
  if (!args.timeline.empty()) io::checkOutputPath(args.timeline, "--timeline");
  if (!args.qgcFolder.empty()) io::checkOutputFolder(args.qgcFolder, "--qgc");
  io::DistinctPaths paths;
  paths.input("scenario", args.scenario);
  paths.output("-o", output);
  if (!args.map.empty()) paths.output("--map", args.map);
  if (!args.geojson.empty()) paths.output("--geojson", args.geojson);
  if (!args.timeline.empty()) paths.output("--timeline", args.timeline);
  const std::optional<GeoPoint> origin = args.origin.empty() ? std::nullopt : std::optional(io::parseLatLon(args.origin, "--origin"));
  // The solver (a neural model) is loaded first; the time limit counts from reading the
  // scenario on (round no-fly zones its validation and preparation are a share of it at large N).
  const planning::Planner planner(request);
  const auto started = std::chrono::steady_clock::now();
  const Scenario scenario = io::loadScenario(args.scenario);
  if (!args.geojson.empty() && !scenario.isGeodetic())
    throw InputError("--geojson", "", args.geojson, "needs a scenario with lat/lon positions");
  // Where the missions fly is settled before planning, so a missing --origin costs nothing.
  std::optional<io::MissionGeometry> missionGeometry;
  if (!args.qgcFolder.empty()) missionGeometry = io::missionGeometry(scenario, origin);
  // Missions already in the folder are written over or removed: none may be an input or
  // another output (the scenario itself may be q/uav-9.plan).
  std::vector<MissionFile> existingMissions;
  if (missionGeometry) {
    existingMissions = missionFilesIn(args.qgcFolder);
    for (const MissionFile& file : existingMissions) paths.output("--qgc", file.path);
  }
  const ProblemData problem(scenario);
  // solve → improve → verify, in the library. Ctrl-C or SIGTERM meanwhile ends the search with
  // the best plan so far, which is verified and written (a second one ends the process).
  Plan plan;
  {
    const ProgressLine progress(fmt::format("autowpt: {}{} planning {} IoTDs", args.solver,
                                            request.improveSeconds || request.improveIterations ? " + improve" : "", problem.size()));
    const StopOnSignal stopOnSignal;
    plan = planner.plan(problem, args.seed, &stopOnSignal.flag(), started);
  }
  const PlanReport report = evaluatePlan(problem, plan);

  // All outputs are made in memory first and then written together: all or nothing.
  io::OutputSet outputs;
  outputs.add(output, io::writePlanJson(scenario, report));
  if (!args.map.empty()) outputs.add(args.map, render::renderMapBytes(scenario, report, args.map));
  if (!args.geojson.empty()) outputs.add(args.geojson, io::writePlanGeoJson(scenario, report));
  if (!args.timeline.empty()) outputs.add(args.timeline, io::writeTimelineCsv(problem, report));
  std::vector<io::QgcPlanFile> missions;
  if (missionGeometry) {
    missions = io::writeQgcPlans(scenario, report, *missionGeometry);
    io::makeOutputFolder(args.qgcFolder, "--qgc");
    for (const io::QgcPlanFile& mission : missions) {
      const std::string path = (std::filesystem::path(args.qgcFolder) / mission.name).string();
      io::checkOutputPath(path, "--qgc");
      const bool registered = std::any_of(existingMissions.begin(), existingMissions.end(), [&](const MissionFile& existing) {
        return std::filesystem::path(existing.path).filename() == mission.name;
      });
      if (!registered) paths.output("--qgc", path);
      outputs.add(path, mission.content);
    }
  }
  outputs.commit();
  if (missionGeometry) removeStaleMissions(existingMissions, missions.size());
  const bool toStdout = output == "-";
  std::ostream& out = toStdout ? std::cerr : std::cout;
  out << fmt::format("{}: {} UAV{}, total energy {:.3f} J (flight {:.3f} J + hover {:.3f} J), {:.1f} m, {:.1f} ms{}\n",
                     plan.solver, report.uavCount, report.uavCount == 1 ? "" : "s", report.totalEnergyJ,
                     report.flightEnergyJ, report.hoverEnergyJ, report.totalDistanceM, report.computeMs,
                     plan.timeLimitS ? fmt::format(" of a {:g} s limit", *plan.timeLimitS) : "");
  if (plan.interrupted) out << "autowpt: interrupted: this is the best plan found so far, verified\n";
  if (plan.timeLimitS && report.computeMs > 1000.0 * *plan.timeLimitS * 1.05)
    out << fmt::format("autowpt: over the time limit by {:.3f} s: {} alone takes longer than {:g} s at N = {}\n",
                       report.computeMs / 1000.0 - *plan.timeLimitS, args.solver == "auto" ? "the fastest start" : args.solver,
                       *plan.timeLimitS, problem.size());
  return 0;
}

int runVerify(const VerifyArgs& args) {
  const Scenario scenario = io::loadScenario(args.scenario);
  PlanReport claimed;
  try {
    claimed = io::readPlanJson(io::readTextFile(args.plan), args.plan, scenario);
  } catch (const io::PlanMismatch& mismatch) {  // a plan, but not one of this scenario: rejected
    std::string why = mismatch.what();
    if (why.rfind(args.plan + ": ", 0) == 0) why = why.substr(args.plan.size() + 2);
    std::cerr << fmt::format("{}: rejected: {}\n", args.plan, why);
    return 1;
  }
  const Verification verification = verifyPlan(scenario, claimed);
  if (verification.ok()) {
    std::cout << fmt::format("{}: feasible, {} UAV{}, total energy {:.3f} J; every figure checks\n", args.plan,
                             claimed.uavCount, claimed.uavCount == 1 ? "" : "s", claimed.totalEnergyJ);
    return 0;
  }
  std::cerr << fmt::format("{}: rejected: {}\n", args.plan, verification.violations.front());
  for (std::size_t k = 1; k < verification.violations.size() && k < 20; ++k)
    std::cerr << "  also: " << verification.violations[k] << "\n";
  return 1;
}

}  // namespace autowpt::cli
