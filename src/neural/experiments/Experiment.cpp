#include "neural/experiments/Experiment.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <cstdio>
#include <sstream>
#include <thread>
#include <tuple>
#include <torch/version.h>
#include <unistd.h>

#include "generate/Generator.h"
#include "os/ChildProcess.h"
#include "os/FileLock.h"
#include "io/FileText.h"
#include "io/JsonFields.h"
#include "neural/Device.h"
#include "neural/ModelFile.h"
#include "neural/decoding/Decoding.h"
#include "neural/experiments/ExperimentReport.h"
#include "neural/training/Trainer.h"
#include "planning/Pipeline.h"
#include "render/MapRenderer.h"
#include "stats/Statistics.h"
#include "system/InputError.h"
#include "system/Parallel.h"
#include "system/Verifier.h"

namespace autowpt::neural {

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

/// What one budget gives every cell: the model's sizes, the training run, the test set.
struct Budget {
  ModelConfig model;
  TrainingConfig training;
  int testN = 100;
  int testInstances = 50;
  std::uint64_t testSeed = 800000;
  /// The yardstick savings + local search: a fixed number of iterations, so its figures are the
  /// same on the same instances in every experiment and on every machine (a time limit moved
  /// them: 67 599 J in one experiment, 67 635 J in another); or, with 0 iterations, SECONDS.
  double improveSeconds = 0.0;
  int improveIterations = 5000;  ///< 0.8 s at N = 100 here, where --improve 10 found the same plans
  /// Each neural cell is trained this many times, training seeds training.seed, + 1, …, so that
  /// a comparison is between recipes rather than between two training runs.
  int seeds = 1;
};

const std::vector<double> kBatteryLevels = {1700, 1870, 2040, 2210, 2380, 2550};

Budget budgetFor(const std::string& name, const std::string& experiment) {
  Budget b;
  TrainingConfig& t = b.training;
  t.preset = experiment == "field" ? "field" : "paper";
  t.lrWarmupSteps = 0;
  if (name == "smoke") {
    b.model.embeddingDim = 16;
    b.model.layers = 1;
    b.model.heads = 2;
    b.model.feedForwardDim = 32;
    b.model.lstmHidden = 16;
    t.minN = 5, t.maxN = 12, t.poolSize = 16, t.batchSize = 8, t.epochs = 2;
    t.actorLr = 1e-3, t.criticLr = 1e-3, t.criticLayers = 1;
    t.validationSize = 4, t.validationN = 10;
    b.testN = 12, b.testInstances = 4, b.improveIterations = 20;
  } else if (name == "cpu" || name == "long") {
    // Every cell sees 60 × 512 = 30 720 training instances at N 50–100 (the paper's 5 × 10⁶ at
    // N = 500 is a GPU's work), about 15 s an epoch here; the model is the paper's size.
    t.minN = 50, t.maxN = 100, t.poolSize = 512, t.batchSize = 32, t.epochs = 60;
    t.actorLr = 1e-4, t.criticLr = 1e-3, t.lrDecay = 0.98, t.lrWarmupSteps = 16;
    t.validationSize = 20, t.validationN = 100;
    b.testN = 100, b.testInstances = 100, b.seeds = 3;
    // long: the same cells trained until validation stops falling (no new best for a fifth of
    // the epochs done), never fewer than cpu's 60 epochs, at most 600: what cpu's 60 measure is
    // the learning speed at 30 720 instances, while every curve still falls. (From epoch 10 on,
    // a plateau of 2 epochs on the 20 validation instances ended runs at 94–110 kJ.)
    if (name == "long") t.epochs = 600, t.stopWhenFlat = 0.2, t.stopWhenFlatFrom = 60;
  } else if (name == "paper") {
    t.minN = 500, t.maxN = 500, t.poolSize = 10000, t.batchSize = 100, t.epochs = 500;
    t.actorLr = 1e-4, t.criticLr = 1e-3, t.lrDecay = 0.98;
    t.validationSize = 100, t.validationN = 500;
    b.testN = 500, b.testInstances = 100;
  } else {
    throw InputError("--budget", "", name, "must be smoke, cpu, long or paper");
  }
  if (experiment == "field") {  // the field case is 125 IoTDs (docs/system-model.md, "Presets")
    b.testN = 125;
    if (name != "smoke") t.minN = std::min(t.minN, 60), t.maxN = 125, t.validationN = 125;
  }
  t.seed = 15;
  t.validationSeed = 5000;  // validation, training and test seeds never meet
  if (experiment == "battery") t.batteryMinMah = kBatteryLevels.front(), t.batteryMaxMah = kBatteryLevels.back();
  return b;
}

/// The training seeds of every neural cell.
std::vector<std::uint64_t> trainingSeeds(const Budget& b) {
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < b.seeds; ++k) seeds.push_back(b.training.seed + static_cast<std::uint64_t>(k));
  return seeds;
}

ExperimentCell cell(const std::string& label, Designer designer, Attention attention, Pooling pooling, const std::string& trainer) {
  return {label, designer, attention, pooling, trainer};
}

std::vector<ExperimentCell> cellsOf(const std::string& experiment) {
  const std::vector<std::pair<Designer, std::string>> designers = {
      {Designer::PointerNetwork, "pn"}, {Designer::Gnn, "gnn"}, {Designer::GraphPointerNetwork, "gpn"}, {Designer::Atom, "atom"}};
  auto ownAttention = [](Designer d) { return d == Designer::PointerNetwork || d == Designer::GraphPointerNetwork ? Attention::Additive : Attention::Msa; };
  const std::vector<std::pair<Attention, std::string>> kinds = {{Attention::Msa, "msa"}, {Attention::Luong, "luong"}, {Attention::Area, "area"}};
  std::vector<ExperimentCell> cells;
  if (experiment == "attention") {
    for (const auto& [a, an] : kinds)
      for (const auto& [p, pn] : std::vector<std::pair<Pooling, std::string>>{{Pooling::Mean, "mean"}, {Pooling::Sum, "sum"}, {Pooling::Max, "max"}})
        cells.push_back(cell("atom-" + an + "-" + pn, Designer::Atom, a, p, "tenma"));
  } else if (experiment == "trainers") {
    for (const auto& [d, dn] : designers)
      for (const std::string trainer : {"reinforce", "ac", "a2c", "tenma"})
        cells.push_back(cell(dn + "-" + trainer, d, ownAttention(d), Pooling::Mean, trainer));
  } else if (experiment == "battery") {
    for (const auto& [d, dn] : designers) cells.push_back(cell(dn, d, ownAttention(d), Pooling::Mean, "tenma"));
  } else if (experiment == "field") {
    for (const auto& [d, dn] : designers)
      for (const auto& [a, an] : kinds) cells.push_back(cell(dn + "-" + an, d, a, Pooling::Mean, "tenma"));
  } else {
    throw InputError("experiment", "", experiment, fmt::format("is not a known experiment (known: {})", fmt::join(experimentNames(), ", ")));
  }
  return cells;
}

/// The test instances of one condition (a battery level, or the preset's own UAV).
std::vector<Scenario> testSet(const std::string& experiment, const Budget& budget, double batteryMah) {
  generate::GeneratorSettings settings = generate::presetByName(budget.training.preset);
  settings.n = static_cast<std::size_t>(budget.testN);
  if (batteryMah > 0) settings.uav.batteryMah = batteryMah;
  std::vector<Scenario> set;
  for (int k = 0; k < budget.testInstances; ++k) {
    set.push_back(generate::generateScenario(settings, budget.testSeed + static_cast<std::uint64_t>(k)));
    set.back().name = fmt::format("{}-{}", experiment, budget.testSeed + static_cast<std::uint64_t>(k));
  }
  return set;
}

std::vector<double> conditionsOf(const std::string& experiment) { return experiment == "battery" ? kBatteryLevels : std::vector<double>{0.0}; }

/// Plans every instance of every condition with `plan` and returns the cell's rows.
template <typename PlanFn>
std::vector<ResultRow> evaluateCell(const ExperimentCell& c, const std::string& experiment, const Budget& budget, std::uint64_t trainingSeed,
                                    PlanFn&& plan) {
  std::vector<ResultRow> rows;
  for (double battery : conditionsOf(experiment)) {
    const std::vector<Scenario> scenarios = testSet(experiment, budget, battery);
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
      const ProblemData problem(scenarios[k]);
      const auto start = Clock::now();
      const Plan p = plan(problem);
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      const Verification v = verifyPlan(scenarios[k], p);
      if (!v.ok()) throw std::logic_error(fmt::format("cell {} produced a plan the verifier rejects: {}", c.label, v.violations.front()));
      const PlanReport report = evaluatePlan(problem, p);
      rows.push_back({c, battery, static_cast<int>(k), budget.testSeed + k, trainingSeed, budget.testN, report.totalEnergyJ,
                      report.uavCount, report.totalDistanceM, seconds});
    }
  }
  return rows;
}

std::string describe(const ExperimentOptions& o, const Budget& b, const std::vector<ExperimentCell>& cells) {
  io::OrderedJson j;
  j["experiment"] = o.experiment;
  j["budget"] = o.budget;
  j["test"] = {{"preset", b.training.preset}, {"n", b.testN}, {"instances", b.testInstances}, {"first_seed", b.testSeed},
               {"batteries_mah", conditionsOf(o.experiment)}, {"classical_improve_seconds", b.improveSeconds},
               {"classical_improve_iterations", b.improveIterations}};
  j["training"] = io::OrderedJson::parse(writeTrainingConfig(b.training));
  if (b.seeds > 1) j["training_seeds"] = trainingSeeds(b);
  std::vector<std::string> labels;
  for (const auto& c : cells) labels.push_back(c.label);
  j["cells"] = labels;
  return io::dumpReadable(j) + "\n";
}

}  // namespace

std::vector<std::string> experimentCellLabels(const std::string& experiment) {
  std::vector<std::string> labels;
  for (const ExperimentCell& c : cellsOf(experiment)) labels.push_back(c.label);
  return labels;
}

namespace {

/// The output of a command line (its first line), or "" when it cannot run.
std::string firstLineOf(const std::string& command) {
  std::FILE* pipe = ::popen((command + " 2>/dev/null").c_str(), "r");
  if (!pipe) return "";
  char buffer[512] = {};
  std::string out = std::fgets(buffer, sizeof buffer, pipe) ? buffer : "";
  ::pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

/// What made this run of the experiment, one entry per run (a new one and each --resume) in
/// DIR/provenance.json: the source's commit and whether its tree was dirty (from the source
/// folder this binary was built from, when it is still a git checkout), the LibTorch and
/// compiler versions, the machine and the seeds. Apart from experiment.json, so that --resume
/// still compares the options alone.
void recordProvenance(const std::string& dir, const ExperimentOptions& options, const Budget& budget) {
  const std::string source = AUTOWPT_SOURCE_DIR;
  const std::string commit = firstLineOf("git -C '" + source + "' rev-parse HEAD");
  const std::string dirty = commit.empty() ? "" : firstLineOf("git -C '" + source + "' status --porcelain --untracked-files=no");
  io::OrderedJson run;
  run["started"] = firstLineOf("date -u +%Y-%m-%dT%H:%M:%SZ");
  run["resume"] = options.resume;
  run["commit"] = commit.empty() ? "unknown (not built from a git checkout)" : commit;
  run["dirty"] = !dirty.empty();
  run["libtorch"] = TORCH_VERSION;
  run["compiler"] = std::string("g++ ") + __VERSION__;
  run["machine"] = firstLineOf("uname -srm");
  run["cores"] = static_cast<int>(std::thread::hardware_concurrency());
  run["device"] = options.device;
  run["threads"] = options.threads;
  run["seeds"] = {{"training", trainingSeeds(budget)}, {"validation", budget.training.validationSeed}, {"test_first", budget.testSeed}};
  const std::string file = dir + "/provenance.json";
  io::OrderedJson runs = io::OrderedJson::array();
  std::error_code ec;
  if (fs::exists(file, ec)) {
    runs = io::OrderedJson::parse(io::readTextFile(file), nullptr, /*allow_exceptions=*/false);
    if (!runs.is_array()) runs = io::OrderedJson::array();
  }
  runs.push_back(run);
  io::writeTextFile(file, io::dumpReadable(runs) + "\n");
}

/// The folder's tables, summary and battery plot from the rows (every cell's results).
ExperimentReport writeReport(const std::string& dir, const std::string& experiment, const std::string& budget, const std::string& yardstick,
                 const std::vector<ResultRow>& all) {
  const ExperimentReport report = buildReport(experiment, budget, all, "savings+improve", yardstick);
  io::writeTextFile(dir + "/table.md", report.table);
  io::writeTextFile(dir + "/summary.json", report.summary);
  if (experiment == "battery") renderBatteryChart(all, "savings+improve", yardstick, dir + "/battery.png");
  return report;
}

std::string yardstickName(double seconds, int iterations) {
  return iterations > 0 ? fmt::format("savings --improve-iterations {}", iterations) : fmt::format("savings --improve {:g}", seconds);
}

/// A seed's training curve, cells/CELL[/seed-S]/training.png from its log.csv, titled with the
/// cell and seed. The trainer's validation.png is the same curve titled with the trainer alone,
/// which a reader of the folder cannot place: it goes.
/// The curve says what the seed was validated on and marks the epoch its best.pt holds (from
/// the seed's config.json), and draws `marks`' yardstick.
void drawTrainingCurve(const std::string& seedDir, const std::string& name, CurveMarks marks = {}) {
  std::error_code ec;
  if (fs::exists(seedDir + "/config.json", ec)) {
    const TrainingConfig config = readTrainingConfig(io::readTextFile(seedDir + "/config.json"), seedDir + "/config.json");
    marks.validation = validationDescription(config);
    marks.selection = config.selection;
  }
  renderValidationCurve(io::readTextFile(seedDir + "/log.csv"), fmt::format("{}: validation energy per epoch", name), seedDir + "/training.png",
                        marks);
  fs::remove(seedDir + "/validation.png", ec);
}

/// The name of a cell's training run k in titles and progress: "atom-tenma seed 16" (the label
/// alone when the cell has one seed).
std::string seedRunName(const std::string& label, const std::vector<std::uint64_t>& seeds, std::size_t k) {
  return seeds.size() > 1 ? fmt::format("{} seed {}", label, seeds[k]) : label;
}

/// A cell's training run k: its first training seed in OUT/cells/LABEL, each further one in
/// OUT/cells/LABEL/seed-S.
std::string seedFolder(const std::string& outDir, const std::string& label, const std::vector<std::uint64_t>& seeds, std::size_t k) {
  return k == 0 ? outDir + "/cells/" + label : fmt::format("{}/cells/{}/seed-{}", outDir, label, seeds[k]);
}

/// Refuses results that are not the experiment's whole grid: every cell of experiment.json (and
/// the classical ones) × training seed × battery condition × test instance exactly once, each
/// with the instance's seed and N. Tables of a damaged file would show 0 J cells as best.
void checkResultsAreTheGrid(const io::Json& definition, const std::vector<ResultRow>& rows, const std::string& definitionFile,
                            const std::string& resultsFile) {
  const io::Json& test = definition["test"];
  const auto number = [&](const io::Json& object, const char* key) {
    if (!object.contains(key) || !object[key].is_number())
      throw InputError(definitionFile, fmt::format("test.{}", key), "", "must be a number");
    return object[key].get<double>();
  };
  const int instances = static_cast<int>(number(test, "instances"));
  const std::uint64_t firstSeed = static_cast<std::uint64_t>(number(test, "first_seed"));
  const int n = static_cast<int>(number(test, "n"));
  std::vector<double> batteries;
  if (test.contains("batteries_mah") && test["batteries_mah"].is_array())
    for (const auto& b : test["batteries_mah"]) if (b.is_number()) batteries.push_back(b.get<double>());
  if (batteries.empty()) batteries.push_back(0.0);
  std::vector<std::uint64_t> trainingSeeds;
  if (definition.contains("training_seeds") && definition["training_seeds"].is_array())
    for (const auto& seed : definition["training_seeds"]) if (seed.is_number_unsigned()) trainingSeeds.push_back(seed.get<std::uint64_t>());
  // Cell → the training seeds its rows must carry (0 for a classical planner).
  std::map<std::string, std::vector<std::uint64_t>> cells = {{"nearest", {0}}, {"savings", {0}}, {"savings+improve", {0}}};
  if (definition.contains("cells") && definition["cells"].is_array())
    for (const auto& cell : definition["cells"]) {
      if (!cell.is_string()) continue;
      std::vector<std::uint64_t> seeds = trainingSeeds;
      if (seeds.empty()) {  // a folder from before seeds: one model, whatever its seed
        const auto first = std::find_if(rows.begin(), rows.end(), [&](const ResultRow& r) { return r.cell.label == cell.get<std::string>(); });
        seeds.push_back(first == rows.end() ? 0 : first->trainingSeed);
      }
      cells[cell.get<std::string>()] = seeds;
    }
  using Key = std::tuple<std::string, std::uint64_t, double, int>;
  std::map<Key, std::size_t> seen;  // → the row's line
  const auto describe = [](const Key& k) {
    return fmt::format("cell {}, training seed {}, battery {:g} mAh, instance {}", std::get<0>(k), std::get<1>(k), std::get<2>(k), std::get<3>(k));
  };
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const ResultRow& r = rows[k];
    const std::string line = fmt::format("line {}", k + 2);
    const Key key{r.cell.label, r.trainingSeed, r.batteryMah, r.instance};
    const auto cell = cells.find(r.cell.label);
    if (cell == cells.end())
      throw InputError(resultsFile, line, r.cell.label, fmt::format("is not a cell of {} (nor nearest, savings, savings+improve)", definitionFile));
    if (std::find(cell->second.begin(), cell->second.end(), r.trainingSeed) == cell->second.end() ||
        std::find(batteries.begin(), batteries.end(), r.batteryMah) == batteries.end() || r.instance < 0 || r.instance >= instances)
      throw InputError(resultsFile, line, describe(key), fmt::format("is not in the grid of {}", definitionFile));
    if (r.seed != firstSeed + static_cast<std::uint64_t>(r.instance) || r.n != n)
      throw InputError(resultsFile, line, fmt::format("seed {}, n {}", r.seed, r.n),
                       fmt::format("is not test instance {} of {} (seed {}, n {})", r.instance, definitionFile,
                                   firstSeed + static_cast<std::uint64_t>(r.instance), n));
    const auto [previous, fresh] = seen.emplace(key, k + 2);
    if (!fresh) throw InputError(resultsFile, line, describe(key), fmt::format("repeats line {}", previous->second));
  }
  const std::size_t expected = [&] {
    std::size_t total = 0;
    for (const auto& [label, seeds] : cells) total += seeds.size() * batteries.size() * static_cast<std::size_t>(instances);
    return total;
  }();
  if (seen.size() == expected) return;
  for (const auto& [label, seeds] : cells)
    for (const std::uint64_t seed : seeds)
      for (const double battery : batteries)
        for (int instance = 0; instance < instances; ++instance)
          if (!seen.count(Key{label, seed, battery, instance}))
            throw InputError(resultsFile, "", fmt::format("{} of {} rows", seen.size(), expected),
                             fmt::format("lacks rows of {}: the first missing is {}", definitionFile, describe(Key{label, seed, battery, instance})));
}

/// Every seed's training curve of the folder, each with the yardstick's mean energy on the
/// test set as a dashed line (a different set from the validation's, and said so); the count.
int drawTrainingCurves(const std::string& dir, const io::Json& definition, const std::vector<ResultRow>& rows, const std::string& yardstick) {
  std::vector<double> yardstickEnergies;
  for (const ResultRow& r : rows)
    if (r.cell.label == "savings+improve") yardstickEnergies.push_back(r.energyJ);
  CurveMarks marks;
  if (!yardstickEnergies.empty()) {
    marks.yardstickJ = stats::summarize(yardstickEnergies).mean;
    marks.yardstickLabel = fmt::format("{} on the test set: {:.0f} J", yardstick, marks.yardstickJ);
  }
  int curves = 0;
  std::vector<std::uint64_t> seeds;
  if (definition.contains("training_seeds") && definition["training_seeds"].is_array())
    for (const auto& seed : definition["training_seeds"])
      if (seed.is_number_unsigned()) seeds.push_back(seed.get<std::uint64_t>());
  if (definition.contains("cells") && definition["cells"].is_array())
    for (const auto& cell : definition["cells"]) {
      if (!cell.is_string()) continue;
      const std::string label = cell.get<std::string>();
      for (std::size_t k = 0; k < std::max<std::size_t>(1, seeds.size()); ++k) {
        const std::string seedDir = seedFolder(dir, label, seeds, k);
        if (!fs::exists(seedDir + "/log.csv")) continue;
        drawTrainingCurve(seedDir, seedRunName(label, seeds, k), marks);
        ++curves;
      }
    }
  return curves;
}

/// experiment render DIR: table.md, summary.json and battery.png again from DIR/results.csv and
/// DIR/experiment.json alone (no model, no planning), and each training curve present from its
/// log.csv; the field map needs the best cell's model and is left as it is.
void renderExperiment(const std::string& dir, std::ostream& progress) {
  const std::string definitionFile = dir + "/experiment.json", resultsFile = dir + "/results.csv";
  const io::Json definition = io::parseJson(io::readTextFile(definitionFile), definitionFile);
  if (!definition.is_object() || !definition.contains("experiment") || !definition["experiment"].is_string() ||
      !definition.contains("budget") || !definition.contains("test") || !definition["test"].is_object())
    throw InputError(definitionFile, "", "", "is not an experiment's definition (experiment, budget, test)");
  const std::string experiment = definition["experiment"].get<std::string>();
  const io::Json& test = definition["test"];
  const double seconds = test.value("classical_improve_seconds", 0.0);
  const int iterations = test.value("classical_improve_iterations", 0);
  const std::vector<ResultRow> rows = readResultRows(io::readTextFile(resultsFile), resultsFile);
  checkResultsAreTheGrid(definition, rows, definitionFile, resultsFile);
  writeReport(dir, experiment, definition["budget"].get<std::string>(), yardstickName(seconds, iterations), rows);
  const int curves = drawTrainingCurves(dir, definition, rows, yardstickName(seconds, iterations));
  progress << fmt::format("rendered: {}/table.md, summary.json{}, {} training curves\n", dir,
                          experiment == "battery" ? ", battery.png, battery-gap.png" : "",
                          curves)
           << std::flush;
}

/// The command line of a worker of this process (--jobs): the same experiment and folder, resumed.
std::vector<std::string> workerArguments(const ExperimentOptions& o, int threads) {
  std::vector<std::string> a = {"experiment", o.experiment, "--out", o.outDir, "--budget", o.budget, "--resume",
                                "--device", o.device, "--threads", std::to_string(threads), "--jobs", std::to_string(o.jobs),
                                "--worker-of", std::to_string(::getpid())};  // --jobs for its ETA
  if (o.seeds > 0) a.insert(a.end(), {"--seeds", std::to_string(o.seeds)});
  if (!o.cells.empty()) a.insert(a.end(), {"--cells", fmt::format("{}", fmt::join(o.cells, ","))});
  if (!o.configPath.empty()) a.insert(a.end(), {"--config", o.configPath});
  return a;
}

/// Whether experiment.json `after` is `before` with cells added (the others kept, in their order
/// first): a resume may grow a run that a budget could not afford at once.
bool addsCellsOnly(const std::string& before, const std::string& after) {
  io::Json a = io::Json::parse(before, nullptr, false), b = io::Json::parse(after, nullptr, false);
  if (a.is_discarded() || b.is_discarded() || !a.contains("cells") || !b.contains("cells")) return false;
  const std::vector<std::string> old = a["cells"].get<std::vector<std::string>>(), now = b["cells"].get<std::vector<std::string>>();
  if (now.size() <= old.size() || !std::equal(old.begin(), old.end(), now.begin())) return false;
  a.erase("cells"), b.erase("cells");
  return a == b;
}

/// The experiment's cells, or the ones `chosen` names in that order (each once, each a cell).
std::vector<ExperimentCell> chosenCells(const std::string& experiment, const std::vector<std::string>& chosen) {
  const std::vector<ExperimentCell> all = cellsOf(experiment);
  if (chosen.empty()) return all;
  std::vector<ExperimentCell> cells;
  for (const std::string& label : chosen) {
    const auto found = std::find_if(all.begin(), all.end(), [&](const ExperimentCell& c) { return c.label == label; });
    if (found == all.end()) {
      std::vector<std::string> known;
      for (const auto& c : all) known.push_back(c.label);
      throw InputError("--cells", "", label, fmt::format("is not a cell of {} (its cells: {})", experiment, fmt::join(known, ", ")));
    }
    if (std::any_of(cells.begin(), cells.end(), [&](const ExperimentCell& c) { return c.label == label; }))
      throw InputError("--cells", "", label, "is named twice");
    cells.push_back(*found);
  }
  return cells;
}

}  // namespace

namespace {

/// The experiment's --config file: the test set's size, the yardstick's local search, and models
/// given for cells (which then are not trained): cell label → model file.
std::map<std::string, std::string> readExperimentConfig(const ExperimentOptions& options, const std::vector<ExperimentCell>& cells, Budget& budget) {
  std::map<std::string, std::string> givenModels;
  if (options.configPath.empty()) return givenModels;
  const io::Json document = io::parseJson(io::readTextFile(options.configPath), options.configPath);
  const io::ObjectReader r(document, options.configPath, "");
  r.allowOnly({"models", "test_instances", "improve_seconds", "improve_iterations"});
  budget.testInstances = r.integerIn("test_instances", budget.testInstances, 1, 100000);
  if (auto s = r.optionalNumber("improve_seconds")) {
    if (!(*s >= 0.0 && *s <= 86400.0)) r.fail("improve_seconds", fmt::format("{}", *s), "must be from 0 to 86400");
    budget.improveSeconds = *s;
    if (!r.has("improve_iterations")) budget.improveIterations = 0;  // a time limit instead of the count
  }
  budget.improveIterations = r.integerIn("improve_iterations", budget.improveIterations, 0, 1000000);
  if (budget.improveIterations == 0 && budget.improveSeconds <= 0.0)
    r.fail("improve_iterations", "0", "needs improve_seconds above 0 (the yardstick's local search must stop)");
  if (r.has("models"))
    for (const auto& [label, path] : r.required("models").items()) {
      if (std::none_of(cells.begin(), cells.end(), [&](const ExperimentCell& c) { return c.label == label; }))
        throw InputError(options.configPath, "models." + label, "", "is not a cell of this experiment");
      if (!path.is_string()) throw InputError(options.configPath, "models." + label, path.dump(), "must be a model file name");
      givenModels[label] = path.get<std::string>();
    }
  return givenModels;
}

/// A new experiment's folder, or (with --resume) the same one continued: whether the resume adds
/// cells to the ones its folder runs.
bool openExperimentFolder(const ExperimentOptions& options, const std::string& definition, const std::string& definitionFile) {
  std::error_code ec;
  const bool exists = fs::exists(definitionFile, ec);
  bool addsCells = false;
  if (options.resume) {
    if (!exists) throw InputError(definitionFile, "", "", "does not exist: nothing to resume");
    const std::string before = io::readTextFile(definitionFile);
    addsCells = before != definition && addsCellsOnly(before, definition);
    if (before != definition && !addsCells)
      throw InputError(definitionFile, "", "", "describes another experiment or budget: --resume continues it only with the same options (or more --cells)");
  } else {
    if (exists) throw InputError(options.outDir, "", "", "holds an experiment: pass --resume to continue it, or choose another --out");
    fs::create_directories(options.outDir + "/cells", ec);
    if (ec) throw InputError(options.outDir, "", "", "cannot be created: " + ec.message());
  }
  return addsCells;
}

/// The classical yardsticks (nearest, savings, savings + local search), planned on the test set
/// unless their results are there already (or this process is a worker).
std::vector<ExperimentCell> planYardsticks(const ExperimentOptions& options, const Budget& budget, bool worker, std::ostream& progress) {
  std::error_code ec;
  const auto cellDir = [&](const std::string& label) { return options.outDir + "/cells/" + label; };
  const auto classicalFinished = [&](const std::string& label) { return fs::exists(cellDir(label) + "/results.csv", ec); };
  std::vector<ExperimentCell> classical = {cell("nearest", Designer::Atom, Attention::Msa, Pooling::Mean, ""),
                                           cell("savings", Designer::Atom, Attention::Msa, Pooling::Mean, ""),
                                           cell("savings+improve", Designer::Atom, Attention::Msa, Pooling::Mean, "")};
  for (ExperimentCell& c : classical) {
    c.classical = true;
    if (classicalFinished(c.label) || worker) continue;
    progress << fmt::format("[{}] planning the test set\n", c.label) << std::flush;
    planning::PlanRequest request;
    request.solver = c.label == "nearest" ? "nearest" : "savings";
    if (c.label == "savings+improve") {
      if (budget.improveIterations > 0) request.improveIterations = static_cast<std::size_t>(budget.improveIterations);
      else request.improveSeconds = budget.improveSeconds;
    }
    const auto rows = evaluateCell(c, options.experiment, budget, 0, [&](const ProblemData& p) { return planning::planProblem(p, request); });
    fs::create_directories(cellDir(c.label), ec);
    io::writeTextFile(cellDir(c.label) + "/results.csv", writeResultRows(rows, options.experiment));
  }
  return classical;
}

/// Every finished seed's rows together: results.csv, the tables, the summary, the training
/// curves, and for the field experiment the best cell's plan of the first field instance.
void reportExperiment(const ExperimentOptions& options, const Budget& budget, const std::vector<ExperimentCell>& cells,
                      const std::vector<ExperimentCell>& classical, const std::map<std::string, std::string>& givenModels,
                      const std::vector<std::uint64_t>& seeds, const std::string& definition, const std::string& definitionFile,
                      torch::Device device, std::ostream& progress) {
  std::error_code ec;
  const auto cellDir = [&](const std::string& label) { return options.outDir + "/cells/" + label; };
  const auto seedDir = [&](const std::string& label, std::size_t k) { return seedFolder(options.outDir, label, seeds, k); };
  std::vector<ResultRow> all;
  for (const ExperimentCell& c : classical) {
    auto rows = readResultRows(io::readTextFile(cellDir(c.label) + "/results.csv"), cellDir(c.label) + "/results.csv");
    all.insert(all.end(), rows.begin(), rows.end());
  }
  for (const ExperimentCell& c : cells)
    for (std::size_t k = 0; k < (givenModels.count(c.label) ? 1 : seeds.size()); ++k) {
      const std::string file = seedDir(c.label, k) + "/results.csv";
      auto rows = readResultRows(io::readTextFile(file), file);
      all.insert(all.end(), rows.begin(), rows.end());
    }
  io::writeTextFile(options.outDir + "/results.csv", writeResultRows(all, options.experiment));
  const ExperimentReport report =
      writeReport(options.outDir, options.experiment, options.budget, yardstickName(budget.improveSeconds, budget.improveIterations), all);
  drawTrainingCurves(options.outDir, io::parseJson(definition, definitionFile), all,
                     yardstickName(budget.improveSeconds, budget.improveIterations));
  if (options.experiment == "field" && !report.bestCell.empty()) {
    // The best cell's plan of the first field instance.
    const ExperimentCell& best = *std::find_if(cells.begin(), cells.end(), [&](const ExperimentCell& c) { return c.label == report.bestCell; });
    const std::string bestModel = givenModels.count(best.label) ? givenModels.at(best.label) : cellDir(best.label) + "/best.pt";
    if (!fs::exists(bestModel, ec)) {
      // A cell finished on another machine travels without its model (lab/experiments.sh).
      progress << fmt::format("field-map.png not drawn: {} is not on this machine\n", bestModel) << std::flush;
      progress << fmt::format("done: {}/table.md, results.csv, summary.json\n", options.outDir) << std::flush;
      return;
    }
    Policy policy = loadModel(bestModel, device);
    const Scenario scenario = testSet(options.experiment, budget, 0.0).front();
    const ProblemData problem(scenario);
    PlanReport planned = evaluatePlan(problem, decodeBest(policy, problem, DecodeOptions{}, device));
    planned.solver = best.label;
    render::renderMap(scenario, planned, options.outDir + "/field-map.png");
  }
  progress << fmt::format("done: {}/table.md, results.csv, summary.json\n", options.outDir) << std::flush;
}

/// The cells: each seed trained (or its training resumed), then its best.pt evaluated; a model
/// given in --config stands for every seed of its cell (it is evaluated once). A seed another
/// process of this run trains is left to it; a finished one is done.
void trainAndEvaluateCells(const ExperimentOptions& options, const Budget& budget, const std::vector<ExperimentCell>& cells,
                           const std::map<std::string, std::string>& givenModels, const std::vector<std::uint64_t>& seeds,
                           torch::Device device, std::ostream& progress) {
  std::error_code ec;
  const auto seedDir = [&](const std::string& label, std::size_t k) { return seedFolder(options.outDir, label, seeds, k); };
  const auto finishedSeed = [&](const std::string& label, std::size_t k) { return fs::exists(seedDir(label, k) + "/results.csv", ec); };
  const auto started = Clock::now();
  int epochsThisRun = 0, epochsLeft = 0;
  for (const ExperimentCell& c : cells)
    for (std::size_t k = 0; k < seeds.size(); ++k)
      if (!finishedSeed(c.label, k) && !givenModels.count(c.label)) epochsLeft += budget.training.epochs;
  for (std::size_t index = 0; index < cells.size(); ++index) {
    const ExperimentCell& c = cells[index];
    for (std::size_t k = 0; k < (givenModels.count(c.label) ? 1 : seeds.size()); ++k) {
      const std::string dir = seedDir(c.label, k);
      if (finishedSeed(c.label, k)) continue;
      // A seed another process of this run is training is left to it; a finished one is done.
      fs::create_directories(dir, ec);
      const std::unique_ptr<os::FileLock> seedLock = os::FileLock::tryLock(dir + "/.autowpt.lock", dir);
      if (!seedLock || finishedSeed(c.label, k)) continue;
      const std::string name = seedRunName(c.label, seeds, k);
      std::string modelPath;
      if (givenModels.count(c.label)) {
        modelPath = givenModels.at(c.label);
      } else {
        TrainingConfig config = budget.training;
        config.model = budget.model;
        config.model.designer = c.designer;
        config.model.attention = c.attention;
        config.model.pooling = c.pooling;
        config.trainer = c.trainer;
        config.seed = seeds[k];
        const bool resumeCell = fs::exists(dir + "/checkpoint.pt", ec);
        Trainer trainer(config, dir, device, resumeCell);
        std::ostringstream trainerLog;
        while (trainer.epochsDone() < trainer.config().epochs) {
          trainer.run(trainerLog, 1);
          ++epochsThisRun;
          epochsLeft = std::max(0, epochsLeft - options.jobs);  // the other jobs are taken to keep pace
          const double elapsed = std::chrono::duration<double>(Clock::now() - started).count();
          const double eta = elapsed / epochsThisRun * epochsLeft / options.jobs;
          progress << fmt::format("[cell {}/{} {}] epoch {}/{}, experiment ETA {:.0f} min\n", index + 1, cells.size(), name,
                                  trainer.epochsDone(), trainer.config().epochs, eta / 60.0)
                   << std::flush;
        }
        drawTrainingCurve(dir, name);
        modelPath = dir + "/best.pt";
      }
      Policy policy = loadModel(modelPath, device);
      progress << fmt::format("[cell {}/{} {}] evaluating {}\n", index + 1, cells.size(), name, modelPath) << std::flush;
      const std::uint64_t seed = givenModels.count(c.label) ? 0 : seeds[k];
      const auto rows = evaluateCell(c, options.experiment, budget, seed,
                                     [&](const ProblemData& p) { return decodeBest(policy, p, DecodeOptions{}, device); });
      io::writeTextFile(dir + "/results.csv", writeResultRows(rows, options.experiment));  // last: it marks the seed done
    }
  }

}

}  // namespace

void runExperiment(const ExperimentOptions& options, std::ostream& progress) {
  if (options.experiment == "render") return renderExperiment(options.outDir, progress);
  const std::vector<ExperimentCell> cells = chosenCells(options.experiment, options.cells);
  Budget budget = budgetFor(options.budget, options.experiment);
  const std::map<std::string, std::string> givenModels = readExperimentConfig(options, cells, budget);
  if (options.seeds < 0 || options.seeds > 100) throw InputError("--seeds", "", std::to_string(options.seeds), "must be from 1 to 100");
  if (options.seeds > 0) budget.seeds = options.seeds;
  if (options.jobs < 1 || options.jobs > 256) throw InputError("--jobs", "", std::to_string(options.jobs), "must be from 1 to 256");
  const bool worker = options.workerOf > 0;
  if (worker && !options.resume)
    throw InputError("--worker-of", "", std::to_string(options.workerOf), "is for the workers --jobs starts, which resume its folder");
  if (worker && !os::endWithParent(options.workerOf)) return;  // its parent has gone: nothing to do for it
  const torch::Device device = deviceByName(options.device);
  // Several jobs share the cores: with no --threads each process takes its share of them.
  const int cores = coreCount();
  const int threads = options.threads > 0 || options.jobs == 1 ? options.threads : std::max(1, cores / options.jobs);
  useComputeThreads(threads);
  // Every input is checked before any work: a bad model file is one line now, not after the
  // yardsticks have planned the test set.
  for (const auto& [label, path] : givenModels) loadModel(path, torch::kCPU);

  // The folder: a new experiment, or (with --resume) the same one continued.
  const std::string definition = describe(options, budget, cells), definitionFile = options.outDir + "/experiment.json";
  std::error_code ec;
  const bool addsCells = openExperimentFolder(options, definition, definitionFile);
  // One experiment process at a time in a folder (a second --resume would train the same cells);
  // its workers work under its lock, each seed under a lock of its own (below).
  std::optional<os::FileLock> lock;
  if (!worker) lock.emplace(options.outDir + "/.autowpt.lock", options.outDir);
  if (!options.resume || addsCells) io::writeTextFile(definitionFile, definition);
  const std::vector<std::uint64_t> seeds = trainingSeeds(budget);
  const auto seedDir = [&](const std::string& label, std::size_t k) { return seedFolder(options.outDir, label, seeds, k); };
  const auto finishedSeed = [&](const std::string& label, std::size_t k) { return fs::exists(seedDir(label, k) + "/results.csv", ec); };
  const auto finished = [&](const std::string& label) {
    for (std::size_t k = 0; k < (givenModels.count(label) ? 1 : seeds.size()); ++k)
      if (!finishedSeed(label, k)) return false;
    return true;
  };
  const auto classicalFinished = [&](const std::string& label) { return finishedSeed(label, 0); };
  // A run that has work to do says what made it; --resume on a finished folder changes nothing.
  const bool allFinished = std::all_of(cells.begin(), cells.end(), [&](const ExperimentCell& c) { return finished(c.label); }) &&
                           classicalFinished("nearest") && classicalFinished("savings") && classicalFinished("savings+improve");
  if (!allFinished && !worker) recordProvenance(options.outDir, options, budget);
  // The workers start first, so that they train while this process plans the yardsticks.
  std::vector<std::unique_ptr<os::ChildProcess>> workers;
  if (!allFinished && !worker)
    for (int j = 1; j < options.jobs; ++j) workers.push_back(std::make_unique<os::ChildProcess>(workerArguments(options, threads)));

  // The yardsticks on the same instances.
  const std::vector<ExperimentCell> classical = planYardsticks(options, budget, worker, progress);

  trainAndEvaluateCells(options, budget, cells, givenModels, seeds, device, progress);

  if (worker) return;
  // The workers' seeds, then everything together: the tables, the summary and the plots.
  for (const auto& w : workers)
    if (const int status = w->wait(); status != 0)
      throw std::runtime_error(fmt::format("a training worker (pid {}) stopped with status {}: the seeds finished are kept, "
                                           "--resume trains the rest",
                                           w->pid(), status));
  reportExperiment(options, budget, cells, classical, givenModels, seeds, definition, definitionFile, device, progress);
}

}  // namespace autowpt::neural
