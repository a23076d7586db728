// Classical quality against time, as OR benchmarks report it: per instance
// class the mean gap of `savings --improve T` for T = 1, 2, 5, 10, 30, 60 s (one run per budget:
// the improver's acceptance schedule follows its budget), and the primal integral of the
// longest run's best-so-far curve, with the spread over improver seeds.
//
//   bench_anytime [--set test|tuning] [--instances K] [--seeds S] [--budgets 1,2,5,10,30,60]
//                 [--references FILE] [--build-references SECONDS] [--update-references]
//                 [--classes "R short,C long"] [--plot gap.png] [--runs runs.csv [--ledger-only]]
//                 [--ruin related|strings|mixed] [--threshold F] [--min-removed K] [--max-removed K]
//                 [--neighbours K] [--elimination RATE] [--elimination-effort SHARE]
//                 [--spread F] [--restart-after F] [--elite K]   (the improver's settings, to tune them on --set tuning)
//
// The classes: cvrp-x (Uchoa et al. 2017) with random, clustered and random-clustered customers,
// each with short (r = 5) and long (r = 15) routes, depot and demands drawn from the seed; and
// the paper preset as it is (about 170 IoTDs a route), with storage 15 MB (about 17 a route)
// and with battery and storage doubled (one or two routes). Instance k of class c has N = 100 + (k · 337) mod 901 and scenario seed
// base + 100·c + k, base 20000 for the test set and 10000 for the tuning set (the improver's
// settings are chosen on the tuning set, never on the one reported).
// The gap is on the flight energy (∝ distance: the CVRP objective; the hover energy is the same
// in every plan), against the reference: the best of long runs of this improver
// (--build-references SECONDS: best of the seeds, written to FILE, instances already there kept),
// as no published best known exists for generated instances. --update-references makes a run
// that beats its reference the new one (as a best known solution is updated), so that the
// tuning set's references grow stronger with every variant tried.
// --runs FILE is the ledger of every run (class, instance, seed, budget, flight energy, gap,
// iterations, the time-averaged best-so-far energy of the longest run, the processor seconds the
// improver had, the improver's settings), written after each run: a run already there is read,
// not run again (unless it had under 90 % of a core: other work beside it), so a table that takes
// hours continues where it stopped, and two processes given different --classes and files can
// share the work (join the files under one header and run once more to print the whole table).
// --ledger-only runs nothing: the table of the instances whose runs are all in the ledger (while
// a writer is still at work, or to print a finished table at once).

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "ImproverFlags.h"
#include "generate/Generator.h"
#include "heuristics/Savings.h"
#include "render/LineChart.h"
#include "os/FileLock.h"
#include "io/FileText.h"
#include "search/Improver.h"
#include "stats/Statistics.h"
#include "system/Verifier.h"

using namespace autowpt;

namespace {

struct InstanceClass {
  std::string name;
  bool paper;                          ///< the paper preset, else cvrp-x
  std::vector<std::string> overrides;  ///< cvrp-x class keys, or the paper preset's storage and battery
};

const std::vector<InstanceClass> kClasses = {
    {"R short", false, {"cvrp.customers=random", "cvrp.route_size=5"}},
    {"R long", false, {"cvrp.customers=random", "cvrp.route_size=15"}},
    {"C short", false, {"cvrp.customers=clustered", "cvrp.route_size=5"}},
    {"C long", false, {"cvrp.customers=clustered", "cvrp.route_size=15"}},
    {"RC short", false, {"cvrp.customers=random-clustered", "cvrp.route_size=5"}},
    {"RC long", false, {"cvrp.customers=random-clustered", "cvrp.route_size=15"}},
    {"paper", true, {}},  // about 170 IoTDs a route at N = 500 (3 UAVs)
    // Added after the first references: new classes go last, so that no instance's seed moves.
    {"paper short", true, {"uav.storage_mb=15"}},                         // storage binds: about 17 a route
    {"paper long", true, {"uav.battery_mah=11400", "uav.storage_mb=1000"}},  // both doubled: one or two routes
};

Scenario instance(std::size_t c, int k, std::uint64_t base) {
  const InstanceClass& cls = kClasses[c];
  generate::GeneratorSettings settings = cls.paper ? generate::paperPreset() : generate::cvrpXPreset();
  for (const std::string& o : cls.overrides) generate::applyOverride(settings, o, "bench_anytime");
  settings.n = static_cast<std::size_t>(100 + (k * 337) % 901);
  return generate::generateScenario(settings, base + 100 * c + static_cast<std::uint64_t>(k));
}

double hoverTotal(const ProblemData& p) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.hoverEnergy(i);
  return sum;
}

/// One run of the ledger (--runs): `meanFlightEnergyJ` (the time average of the best-so-far
/// flight energy, for the primal integral) only for the longest budget, else NaN.
struct RunRow {
  std::string className, instance;
  int seed = 0;
  double budgetSeconds = 0.0, flightEnergyJ = 0.0;
  std::size_t iterations = 0;
  double meanFlightEnergyJ = NAN;
  double cpuSeconds = 0.0;  ///< processor time the improver had in its wall-clock budget
  std::string improver;     ///< the improver's settings the run used
};

/// A run that had less of a core than this share of its budget (other work on the machine) is
/// not what --improve T does alone: the ledger drops it and it is run again.
constexpr double kMinCpuShare = 0.9;

double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

constexpr const char* kRunsHeader = "class,instance,seed,budget_s,flight_energy_j,gap,iterations,mean_flight_energy_j,cpu_s,improver";

std::string runKey(const std::string& instance, int seed, double budget) { return fmt::format("{}|{}|{:g}", instance, seed, budget); }

std::string formatRun(const RunRow& r, const nlohmann::json& references) {
  const double gap = references.contains(r.instance) ? r.flightEnergyJ / references[r.instance]["flight_energy_j"].get<double>() - 1.0 : NAN;
  return fmt::format("{},{},{},{:g},{:.3f},{:.6f},{},{},{:.3f},{}\n", r.className, r.instance, r.seed, r.budgetSeconds, r.flightEnergyJ, gap,
                     r.iterations, std::isnan(r.meanFlightEnergyJ) ? std::string() : fmt::format("{:.3f}", r.meanFlightEnergyJ),
                     r.cpuSeconds, r.improver);
}

/// Locks FILE.lock into `lock`, or exits 2 with the line that names the process holding it.
void lockOrExit(const std::string& file, std::optional<os::FileLock>& lock) {
  try {
    lock.emplace(file + ".lock", file);
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}\n", e.what());
    std::exit(2);
  }
}

[[noreturn]] void badLedger(const std::string& file, std::size_t line, const std::string& why) {
  fmt::print(stderr, "{}:{}: {}\n", file, line, why);
  std::exit(2);
}

/// The rows of a ledger this program wrote, less those that had under kMinCpuShare of a core
/// (counted in `contended`); a row of other improver settings is an error (the table would mix
/// two improvers).
std::map<std::string, RunRow> readRuns(const std::string& file, const std::string& improver, std::vector<std::string>& order,
                                       int& contended) {
  std::map<std::string, RunRow> rows;
  std::istringstream in(io::readTextFile(file));
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1) {
      if (line != kRunsHeader) badLedger(file, number, fmt::format("header is not '{}' (a runs file of an older bench_anytime?)", kRunsHeader));
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) f.push_back(cell);
    if (f.size() != 10) badLedger(file, number, fmt::format("{} fields, expected 10", f.size()));
    if (f[9] != improver) badLedger(file, number, fmt::format("improver '{}', this run's is '{}'", f[9], improver));
    try {
      RunRow r{f[0], f[1], std::stoi(f[2]), std::stod(f[3]), std::stod(f[4]), std::stoul(f[6]), f[7].empty() ? NAN : std::stod(f[7]),
               std::stod(f[8]), f[9]};
      if (r.cpuSeconds < kMinCpuShare * r.budgetSeconds) {
        ++contended;
        continue;
      }
      const std::string key = runKey(r.instance, r.seed, r.budgetSeconds);
      if (rows.emplace(key, r).second) order.push_back(key);
    } catch (const std::exception&) {
      badLedger(file, number, "a number field does not parse");
    }
  }
  return rows;
}

/// The best plan of a run of `seconds` of the improver (with `settings`) from `start`: its flight
/// energy; `stats` gets the run's trace, `cpuSeconds` (optional) the processor time it had (its
/// budget is wall-clock). A plan that does not verify ends the benchmark.
double improvedFlightEnergy(const search::ImproveOptions& settings, const ProblemData& problem, const Plan& start, double seconds, int seed,
                            search::ImproveStats& stats, double* cpuSeconds = nullptr) {
  search::ImproveOptions options = settings;
  options.timeLimitSeconds = seconds;
  options.seed = static_cast<std::uint64_t>(seed);
  const double cpuBefore = threadCpuSeconds();
  const Plan plan = search::improvePlan(problem, start, options, &stats);
  if (cpuSeconds) *cpuSeconds = threadCpuSeconds() - cpuBefore;
  if (!verifyPlan(problem.scenario(), plan).ok()) {
    fmt::print(stderr, "{}: the improver's plan does not verify\n", problem.scenario().name);
    std::exit(1);
  }
  return evaluatePlan(problem, plan).flightEnergyJ;
}

/// The improver's settings as the ledger keys its runs. Settings added later join the key only
/// when set, so that older ledgers keep matching.
std::string improverKey(const search::ImproveOptions& settings) {
  std::string improver = fmt::format("{} threshold {:g} removed {}-{} neighbours {} elimination {:g} effort {:g}",
                                     settings.ruin == search::RuinKind::Strings ? "strings"
                                     : settings.ruin == search::RuinKind::Mixed ? "mixed"
                                                                                : "related",
                                     settings.initialThreshold, settings.minRemoved, settings.maxRemoved, settings.neighbours,
                                     settings.eliminationRate, settings.eliminationEffort);
  if (settings.spreadThreshold > 0.0) improver += fmt::format(" spread {:g}", settings.spreadThreshold);
  if (settings.restartAfter > 0.0) improver += fmt::format(" restart {:g} elite {}", settings.restartAfter, settings.eliteSize);
  return improver;
}

/// What a run of the benchmark measures, and where its figures go.
struct AnytimeRun {
  search::ImproveOptions settings;
  std::vector<double> budgets;
  int instances = 0, seeds = 0;
  std::uint64_t base = 0;
  std::string referencesFile;
  std::string runsFile;  ///< --runs: the ledger of every run's figures, for paired comparisons
  std::string improver;  ///< improverKey(settings)
  nlohmann::json references;
  bool updateReferences = false;
  bool ledgerOnly = false;  ///< --ledger-only: the table of the instances whose runs are all in the ledger, nothing run
  std::map<std::string, RunRow> ledger;  ///< every run, by runKey
  std::vector<std::string> ledgerOrder;

  double longest() const { return *std::max_element(budgets.begin(), budgets.end()); }
  void writeLedger() const {
    std::string csv = std::string(kRunsHeader) + "\n";
    for (const std::string& key : ledgerOrder) csv += formatRun(ledger.at(key), references);
    io::writeTextFile(runsFile, csv);
  }
};

/// --build-references SECONDS: per instance of the selected classes without one, the best of the
/// seeds' runs from savings, written after each (resumable).
void buildReferences(AnytimeRun& a, double seconds, const std::function<bool(std::size_t)>& selected) {
  std::optional<os::FileLock> referencesLock;  // one builder a file, as for the ledger
  lockOrExit(a.referencesFile, referencesLock);
  for (std::size_t c = 0; c < kClasses.size(); ++c)
    for (int k = 0; k < a.instances && selected(c); ++k) {
      const Scenario s = instance(c, k, a.base);
      if (a.references.contains(s.name)) continue;
      const ProblemData problem(s);
      const Plan start = heuristics::solveSavings(problem);
      double best = INFINITY;
      for (int seed = 1; seed <= a.seeds; ++seed) {
        search::ImproveStats stats;
        best = std::min(best, improvedFlightEnergy(a.settings, problem, start, seconds, 1000 + seed, stats));
      }
      a.references[s.name] = {{"flight_energy_j", best}, {"how", fmt::format("best of {} runs of savings --improve {}", a.seeds, seconds)}};
      io::writeTextFile(a.referencesFile, a.references.dump(1) + "\n");  // after each: resumable
      fmt::print("{}: {:.1f} J\n", s.name, best);
    }
}

/// One run of instance `s` (class c) at budget `budget` with `seed`, added to the ledger; the
/// longest budget's run also gets the time average of its best-so-far flight energy (the trace
/// is a step function; the primal integral is it over the reference, less one). A run that
/// beats its reference becomes it with --update-references.
void runOnce(AnytimeRun& a, std::size_t c, const Scenario& s, const ProblemData& problem, const Plan& start, double budget, int seed) {
  search::ImproveStats stats;
  RunRow row{kClasses[c].name, s.name, seed, budget, 0.0, 0, NAN, 0.0, a.improver};
  row.flightEnergyJ = improvedFlightEnergy(a.settings, problem, start, budget, seed, stats, &row.cpuSeconds);
  row.iterations = stats.iterations;
  const double longest = a.longest();
  if (budget == longest) {
    const double hover = hoverTotal(problem);
    double integral = 0.0;
    for (std::size_t p = 0; p < stats.trace.size(); ++p) {
      const double from = std::min(stats.trace[p].first, longest);
      const double to = p + 1 < stats.trace.size() ? std::min(stats.trace[p + 1].first, longest) : longest;
      integral += (stats.trace[p].second - hover) * (to - from);
    }
    row.meanFlightEnergyJ = integral / longest;
  }
  if (a.updateReferences && row.flightEnergyJ < a.references[s.name]["flight_energy_j"].get<double>() - 1e-6) {
    a.references[s.name]["flight_energy_j"] = row.flightEnergyJ;
    a.references[s.name]["how"] = "best seen in bench_anytime runs";
    io::writeTextFile(a.referencesFile, a.references.dump(1) + "\n");
  }
  const std::string key = runKey(s.name, seed, budget);
  a.ledger.emplace(key, row);
  a.ledgerOrder.push_back(key);
  if (!a.runsFile.empty()) a.writeLedger();  // after each run: resumable
}

/// Class c's row: per budget the mean gap over its instances (± over the seeds), and the mean
/// primal integral; its series joins `chart`. False when no instance of it counted (none has a
/// reference, or with --ledger-only none has all its runs).
bool measureClass(AnytimeRun& a, std::size_t c, render::LineChart& chart, bool& partial) {
  // Per seed, the class's mean gap at each budget and its mean primal integral.
  std::vector<std::vector<double>> gapBySeed(a.budgets.size(), std::vector<double>(static_cast<std::size_t>(a.seeds), 0.0));
  std::vector<double> integralBySeed(static_cast<std::size_t>(a.seeds), 0.0);
  const double longest = a.longest();
  int counted = 0;
  for (int k = 0; k < a.instances; ++k) {
    const Scenario s = instance(c, k, a.base);
    if (!a.references.contains(s.name)) {
      fmt::print(stderr, "{}: no reference (run --build-references first)\n", s.name);
      continue;
    }
    bool complete = true;
    for (int seed = 1; seed <= a.seeds; ++seed)
      for (double budget : a.budgets) complete = complete && a.ledger.contains(runKey(s.name, seed, budget));
    if (a.ledgerOnly && !complete) continue;
    ++counted;
    const double reference = a.references[s.name]["flight_energy_j"].get<double>();
    std::optional<ProblemData> problem;  // built only when a run is missing from the ledger
    Plan start;
    for (int seed = 1; seed <= a.seeds; ++seed)
      for (std::size_t b = 0; b < a.budgets.size(); ++b) {
        const std::string key = runKey(s.name, seed, a.budgets[b]);
        if (!a.ledger.contains(key)) {
          if (!problem) {
            problem.emplace(s);
            start = heuristics::solveSavings(*problem);
          }
          runOnce(a, c, s, *problem, start, a.budgets[b], seed);
        }
        const RunRow& row = a.ledger.at(key);
        gapBySeed[b][static_cast<std::size_t>(seed - 1)] += row.flightEnergyJ / reference - 1.0;
        if (a.budgets[b] == longest) integralBySeed[static_cast<std::size_t>(seed - 1)] += row.meanFlightEnergyJ / reference - 1.0;
      }
  }
  if (counted == 0) return false;
  fmt::print("{:<10}", kClasses[c].name);
  render::Series series{kClasses[c].name, {}, {}, {}};
  for (std::size_t b = 0; b < a.budgets.size(); ++b) {
    auto& bySeed = gapBySeed[b];
    for (double& g : bySeed) g /= counted;
    const auto sm = stats::summarize(bySeed);
    fmt::print(" {:>14}", fmt::format("{:.2f} ± {:.2f} %", 100 * sm.mean, 100 * sm.std));
    series.x.push_back(a.budgets[b]);
    series.y.push_back(100 * sm.mean);
    series.error.push_back(100 * sm.std);
  }
  chart.series.push_back(series);
  for (double& g : integralBySeed) g /= counted;
  const auto sm = stats::summarize(integralBySeed);
  fmt::print(" {:>16}{}\n", fmt::format("{:.2f} ± {:.2f} %", 100 * sm.mean, 100 * sm.std),
             counted < a.instances ? fmt::format("   ({} of {} instances)", counted, a.instances) : "");
  partial = partial || counted < a.instances;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each class's line as it is done, into a log too
  AnytimeRun a;
  std::string set = "test";
  a.referencesFile = std::string(AUTOWPT_BENCH_DIR) + "/anytime-references.json";
  a.instances = 4;
  a.seeds = 3;
  double buildSeconds = 0.0;
  a.budgets = {1, 2, 5, 10, 30, 60};
  search::ImproveOptions& settings = a.settings;  // the improver's settings under test; budget and seed set per run
  std::string plotFile, classFilter;
  bench::BenchOptions commandLine;
  commandLine.option("--set", set)
      .option("--instances", a.instances)
      .option("--seeds", a.seeds)
      .action("--budgets", [&](const std::string& v) { a.budgets = bench::parseList(v, &bench::parseReal); })
      .option("--references", a.referencesFile)
      .option("--build-references", buildSeconds)
      .flag("--update-references", a.updateReferences)
      .option("--plot", plotFile)
      .option("--runs", a.runsFile)
      .flag("--ledger-only", a.ledgerOnly)
      .action("--classes", [&](const std::string& v) { classFilter = "," + v + ","; })
      .option("--min-removed", settings.minRemoved)
      .option("--max-removed", settings.maxRemoved)
      .option("--elimination", settings.eliminationRate)
      .option("--elimination-effort", settings.eliminationEffort);
  bench::addImproverOptions(commandLine, settings);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  auto selected = [&](std::size_t c) { return classFilter.empty() || classFilter.find("," + kClasses[c].name + ",") != std::string::npos; };
  a.base = set == "tuning" ? 10000 : 20000;
  a.references = nlohmann::json::object();
  if (std::filesystem::exists(a.referencesFile)) a.references = nlohmann::json::parse(io::readTextFile(a.referencesFile));
  if (buildSeconds > 0.0) {
    buildReferences(a, buildSeconds, selected);
    return 0;
  }

  a.improver = improverKey(settings);
  // --runs FILE is the ledger of every run: rows already there (a run cut short, or the
  // classes split between two processes and the files joined) are read, not run again.
  // One writer a ledger: a second process on the same file would overwrite the first's rows.
  std::optional<os::FileLock> ledgerLock;
  if (a.ledgerOnly && a.runsFile.empty()) {
    fmt::print(stderr, "--ledger-only needs --runs FILE\n");
    return 2;
  }
  if (!a.runsFile.empty() && !a.ledgerOnly) {  // a reader may look while a writer runs
    lockOrExit(a.runsFile, ledgerLock);
  }
  if (!a.runsFile.empty() && std::filesystem::exists(a.runsFile)) {
    int contended = 0;
    a.ledger = readRuns(a.runsFile, a.improver, a.ledgerOrder, contended);
    fmt::print("{}: {} runs already there; {} that had under {:g} of a core are run again\n", a.runsFile, a.ledger.size(), contended, kMinCpuShare);
  }
  fmt::print("savings --improve T on the {} set ({} instances a class, improver seeds 1…{}); gap of the flight energy to the "
             "references in {}\n",
             set, a.instances, a.seeds, a.referencesFile);
  // --plot: the mean gap against the budget, one line per class, the seeds' spread as bars.
  render::LineChart chart{"savings --improve T: gap to the references against T", "budget T (s, logarithmic)", "mean gap of the flight energy (%)",
                          {}, {}, {}, fmt::format("{} set, {} instances a class, improver seeds 1…{}", set, a.instances, a.seeds), 0.0, 0.0};
  chart.logX = true;  // budgets of 1 … 60 s
  fmt::print("improver: {} (removed 0: from the plan)\n", a.improver);
  fmt::print("{:<10}", "class");
  for (double b : a.budgets) fmt::print(" {:>14}", fmt::format("{:g} s", b));
  fmt::print(" {:>16}\n", fmt::format("integral {:g} s", a.longest()));
  bool partial = false;  // some class's mean over fewer instances (no reference, or --ledger-only)
  for (std::size_t c = 0; c < kClasses.size(); ++c)
    if (selected(c)) measureClass(a, c, chart, partial);
  fmt::print("(± the standard deviation over the improver seeds of the class's mean)\n");
  if (!a.runsFile.empty() && !a.ledgerOnly) a.writeLedger();  // gaps against today's references
  if (!plotFile.empty()) {
    if (partial) chart.note += " (some classes over fewer: see the table)";
    render::renderLineChart(chart, plotFile);
    fmt::print("plot: {}\n", plotFile);
  }
  return 0;
}
