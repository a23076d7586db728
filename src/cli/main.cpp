// autowpt: plans UAV missions for WPT-assisted IoT fields. A thin layer over the libraries:
// argument parsing here, the work in cli/Commands.cpp.

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <set>

#include "cli/Commands.h"
#include "cli/ProgressLine.h"
#include "generate/Presets.h"
#include "planning/DecodeOptions.h"
#include "system/InputError.h"
#include "system/Parallel.h"

namespace {

/// More compute threads than cores only slow LibTorch down (256 threads on 2 cores: 300×).
void capThreads(int& threads) {
  const int cores = autowpt::coreCount();
  if (threads <= cores) return;
  std::cerr << fmt::format("autowpt: --threads {}: this machine has {} cores; using {}\n", threads, cores, cores);
  threads = cores;
}

std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

/// A seed is a whole number 0 … 2^64 − 1 in decimal: CLI11 alone would wrap "-1" to 2^64 − 1,
/// saturate "1e23", and read "" as 0.
const CLI::Validator kSeed(
    [](std::string& text) -> std::string {
      const std::string why = "must be a whole number from 0 to 18446744073709551615";
      if (text.empty() || text.size() > 20 || text.find_first_not_of("0123456789") != std::string::npos)
        return fmt::format("{} {}", text.empty() ? "''" : text, why);
      if (text.size() == 20 && text > "18446744073709551615") return fmt::format("{} {}", text, why);
      return {};
    },
    "SEED");

/// "-1", "-inf" or "-.5" after an option that takes a number is that option's value, not a
/// cluster of short flags: joined as --option=value, so its range check speaks about it.
std::vector<std::string> joinNegativeValues(int argc, char** argv) {
  static const std::set<std::string> numeric = {"--improve", "--improve-iterations", "--seed", "--n", "--instances",
                                                "--threads", "--epochs", "--label-jobs", "--jobs", "--seeds", "--dist-timeout", "--world-size", "--rank"};
  std::vector<std::string> args;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (k + 1 < argc && numeric.count(arg)) {
      const std::string next = argv[k + 1];
      std::string lower = next;
      for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const bool negative = next.size() > 1 && next[0] == '-' &&
                            (std::isdigit(static_cast<unsigned char>(next[1])) || next[1] == '.' || lower == "-inf" ||
                             lower == "-infinity" || lower == "-nan");
      if (negative) {
        args.push_back(arg + "=" + next);
        ++k;
        continue;
      }
    }
    args.push_back(arg);
  }
  return args;
}

/// What reached stdout must all have reached it: a full disk, a closed descriptor or a closed
/// pipe is an error, not a silent success.
int checkStdout(int code) {
  std::cout.flush();
  if (std::cout.fail() || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::cerr << "autowpt: standard output: writing failed (" << std::strerror(errno != 0 ? errno : EIO) << ")\n";
    return 2;
  }
  return code;
}

/// What `experiment` takes first: an experiment's name, or render.
std::vector<std::string> experimentNamesAndRender() {
  std::vector<std::string> names = autowpt::neural::experimentNames();
  names.push_back("render");
  return names;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace autowpt::cli;
  // A closed pipe is a write error (EPIPE) that is reported and cleaned up after, not a signal
  // that kills the process with a temporary file left behind.
  std::signal(SIGPIPE, SIG_IGN);
  // A closed stdout or stderr would hand its number to the next file opened, and output meant
  // for it would land there: /dev/null takes the number instead, and a closed stdout fails
  // every write to it, so lost output is still reported.
  for (int fd : {STDOUT_FILENO, STDERR_FILENO})
    if (::fcntl(fd, F_GETFD) < 0 && errno == EBADF) {
      const int null = ::open("/dev/null", O_WRONLY);
      if (null >= 0 && null != fd) {
        ::dup2(null, fd);
        ::close(null);
      }
      if (fd == STDOUT_FILENO) std::cout.setstate(std::ios::badbit);
    }
  CLI::App app{"autowpt — UAV mission planning for wireless-power-transfer IoT fields"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("autowpt ") + AUTOWPT_VERSION);

  GenerateArgs generate;
  auto* gen = app.add_subcommand("generate", "Generate a random scenario from a preset");
  gen->add_option("--preset", generate.preset, "paper, field or cvrp-x (the CVRP classes of Uchoa et al. 2017)")->capture_default_str();
  gen->add_option("--n", generate.n, fmt::format("Number of IoTDs (at most {})", autowpt::generate::kMaxGeneratedIotds))
      ->check(CLI::Range(std::size_t{0}, autowpt::generate::kMaxGeneratedIotds));
  gen->add_option("--seed", generate.seed, "Random seed")->check(kSeed)->capture_default_str();
  gen->add_option("--set", generate.overrides, "Override a parameter: key=value (e.g. uav.battery_mah=1800)");
  gen->add_option("-o,--output", generate.output, "Scenario file to write (default: stdout)");

  EnergyArgs energy;
  auto* en = app.add_subcommand("energy", "Per-IoTD hover times and energy (CSV)");
  en->add_option("scenario", energy.scenario, "Scenario file")->required();

  PlanArgs plan;
  auto* pl = app.add_subcommand("plan", "Plan the UAV missions of a scenario");
  pl->add_option("scenario", plan.scenario, "Scenario file (.json, .geojson or .vrp)")->required();
  pl->add_option("--solver", plan.solver, "Planner: auto (nearest and savings starts, then local search until --time-limit), "
                                          "nearest, savings, or atom, pn, gnn, gpn (neural, with --model)")->capture_default_str();
  double timeLimit = 0.0;
  auto* timeLimitOption = pl->add_option("--time-limit", timeLimit,
                                         "Seconds of wall clock for the whole planning (construction, search, verification); "
                                         "what the solver leaves goes to the search. auto's default: N/400 s within [0.2, 5]");
  pl->add_option("--seed", plan.seed, "Random seed")->check(kSeed)->capture_default_str();
  pl->add_option("-o,--output", plan.output, "Plan file to write (default: stdout)");
  pl->add_option("--map", plan.map, "Draw the plan to FILE.svg or FILE.png");
  pl->add_option("--geojson", plan.geojson, "Also write the routes as GeoJSON (geodetic scenarios)");
  pl->add_option("--timeline", plan.timeline, "Also write each UAV's timeline as CSV: arrival, WPT, collection, departure, battery and storage left per stop");
  auto* qgc = pl->add_option("--qgc", plan.qgcFolder, "Also write one QGroundControl mission per UAV, DIR/uav-K.plan (takeoff, a waypoint per IoTD holding T^E + T^C, return to launch)");
  pl->add_option("--origin", plan.origin, "LAT,LON of the depot, to place a planar scenario's missions for --qgc")->needs(qgc);
  double improveSeconds = 0.0;
  auto* improve = pl->add_option("--improve", improveSeconds,
                                 "Improve the plan by local search; with SECONDS, keep perturbing and "
                                 "searching for that long")
                      ->expected(0, 1)
                      ->check(CLI::Validator(
                          [](std::string& text) -> std::string {
                            char* end = nullptr;
                            const double seconds = std::strtod(text.c_str(), &end);
                            if (text.empty() || end != text.c_str() + text.size())
                              return fmt::format("{} is not a number of seconds (--improve takes an optional "
                                                 "SECONDS from 0 to 86400: name the scenario before it, or write --improve=S)",
                                                 text);
                            if (!(seconds >= 0.0 && seconds <= 86400.0))
                              return fmt::format("{} must be a number of seconds from 0 to 86400", text);
                            return {};
                          },
                          "SECONDS"));
  pl->add_option("--model", plan.model, "Model file of the neural solver (its designer must match --solver; atom's default: $AUTOWPT_MODEL, else the shipped models/atom-paper/model.pt)");
  pl->add_option("--decode", plan.decode, std::string(autowpt::planning::kDecodeForms) + " (neural solvers)")->capture_default_str();
  pl->add_option("--device", plan.device, "cpu or cuda (neural solvers)")->capture_default_str();
  pl->add_option("--threads", plan.threads,
                 "Compute threads: LibTorch's, savings' shapes and, within a time limit of 2 s or more, searches side by side (0: every core)")->check(CLI::Range(0, 256));
  // Read signed and range-checked: a size_t option would take -1 as 2^64 − 1.
  long long improveIterations = 0;
  auto* iterations = pl->add_option("--improve-iterations", improveIterations,
                                    "Perturbation iterations after the local optimum (reproducible on any machine)")
                         ->check(CLI::Range(0LL, 1'000'000'000LL));

  VerifyArgs verify;
  auto* ve = app.add_subcommand("verify", "Check a plan: exit 0 iff feasible and all figures right");
  ve->add_option("scenario", verify.scenario, "Scenario file")->required();
  ve->add_option("plan", verify.plan, "Plan file")->required();

  ModelInitArgs modelInit;
  auto* model = app.add_subcommand("model", "Model files");
  model->require_subcommand(1);
  auto* init = model->add_subcommand("init", "Write a randomly initialised model (atom, or the designer of --config)");
  init->add_option("--config", modelInit.config, "Model config JSON (default: ATOM at the paper's sizes, docs/model.md)");
  init->add_option("--seed", modelInit.seed, "Random seed")->check(kSeed)->capture_default_str();
  init->add_option("-o,--output", modelInit.output, "Model file to write")->required();
  ModelAverageArgs modelAverage;
  auto* average = model->add_subcommand("average", "Write the mean of the weights of models with one config (a model soup)");
  average->add_option("models", modelAverage.inputs, "Two or more model files")->required()->expected(2, -1);
  average->add_option("-o,--output", modelAverage.output, "Model file to write")->required();

  ModelSetArgs modelSet;
  auto* set = model->add_subcommand("set", "Write a model with its decode-time options changed (local term, ESF, sparse "
                                           "attention, returns), weights kept");
  set->add_option("model", modelSet.input, "Model file")->required();
  std::vector<std::string> changeable;
  for (const autowpt::planning::ChangeableModelKey& k : autowpt::planning::kChangeableModelKeys) changeable.push_back(fmt::format("{}={}", k.key, k.values));
  set->add_option("assignments", modelSet.assignments, fmt::format("key=value, each key once: {}", fmt::join(changeable, "; ")))
      ->required()
      ->expected(1, -1);
  set->add_option("-o,--output", modelSet.output, "Model file to write")->required();

  autowpt::neural::TrainOptions train;
  auto* tr = app.add_subcommand("train", "Train a model of any designer (docs/training.md)");
  tr->add_option("--config", train.configPath, "Training config JSON (configs/)");
  tr->add_option("--out", train.outDir, "Output folder: checkpoint.pt, best.pt, model.pt, log.csv")->required();
  tr->add_flag("--resume", train.resume, "Continue from OUT/checkpoint.pt");
  tr->add_flag("--force", train.force, "Start a new run in an OUT that holds one (its run files are removed)");
  tr->add_option("--epochs", train.epochs, "Train to this many epochs (overrides the config; with --resume, extends the run)")
      ->check(CLI::Range(1, 10'000'000));
  tr->add_option("--device", train.device, "cpu or cuda")->capture_default_str();
  tr->add_option("--threads", train.threads, "Compute threads (0: LibTorch's default)")->check(CLI::Range(0, 256));
  tr->add_option("--world-size", train.worldSize, "Data-parallel: how many processes train together (default $WORLD_SIZE, else 1)")
      ->check(CLI::Range(1, 65536));
  tr->add_option("--rank", train.rank, "Data-parallel: this process's rank, 0 … W-1 (default $RANK)")->check(CLI::Range(0, 65535));
  tr->add_option("--master", train.master, "Data-parallel: ADDR:PORT where rank 0 serves the rendezvous (default $MASTER_ADDR:$MASTER_PORT)");
  tr->add_option("--backend", train.backend, "Data-parallel collectives: auto, gloo or nccl")->capture_default_str();
  tr->add_flag("--labels-only", train.labelsOnly, "imitation: build (or finish) the config's teacher labels, then stop");
  tr->add_option("--label-jobs", train.labelJobs, "imitation: teacher labels built side by side, one thread each")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  tr->add_option("--dist-timeout", train.distTimeoutSeconds, "Data-parallel: seconds a rank waits for the others before it stops")
      ->capture_default_str();

  autowpt::neural::EvalOptions eval;
  auto* ev = app.add_subcommand("eval", "Evaluate a model on generated instances (Min./Ave./Std.)");
  ev->add_option("--model", eval.modelPath, "Model file (default: $AUTOWPT_MODEL, else the shipped models/atom-paper/model.pt)");
  ev->add_option("--preset", eval.preset, "paper or field")->capture_default_str();
  ev->add_option("--n", eval.n, "IoTDs per instance")->check(CLI::Range(1, 100000))->capture_default_str();
  ev->add_option("--instances", eval.instances, "How many instances")->check(CLI::Range(1, 1000000))->capture_default_str();
  ev->add_option("--seed", eval.seed, "Seed of the first instance")->check(kSeed)->capture_default_str();
  ev->add_option("--decode", eval.decode, autowpt::planning::kDecodeForms)->capture_default_str();
  ev->add_option("--device", eval.device, "cpu or cuda")->capture_default_str();
  ev->add_option("--threads", eval.threads, "Compute threads")->check(CLI::Range(0, 256));
  double evalTimeLimit = 0.0;
  auto* evalTimeLimitOption = ev->add_option("--time-limit", evalTimeLimit,
                                             "Each plan's wall clock: the decode, then local search with what it leaves "
                                             "(with --compare also auto within it)");
  ev->add_flag("--compare", eval.compare, "Also plan the same instances with nearest and savings, and give the model's gap to each");

  autowpt::neural::ExperimentOptions experiment;
  auto* ex = app.add_subcommand("experiment", "Run one of the paper's experiments: train every cell, evaluate, write tables and plots");
  ex->add_option("experiment", experiment.experiment, "attention, trainers, battery or field; or render DIR (the tables and plots again, from DIR/results.csv)")
      ->required()
      ->check(CLI::IsMember(experimentNamesAndRender()));
  std::string renderDir;
  ex->add_option("dir", renderDir, "render: the experiment's folder");
  ex->add_option("--out", experiment.outDir, "Folder of the experiment");
  ex->add_option("--budget", experiment.budget, "smoke (seconds), cpu (this machine, ≤ ~10 h), long (cpu until validation stops falling, ≤ 600 epochs) or paper (GPU)")
      ->check(CLI::IsMember({"smoke", "cpu", "long", "paper"}))
      ->capture_default_str();
  ex->add_option("--config", experiment.configPath, "JSON: {\"models\": {\"CELL\": \"model.pt\"}, \"test_instances\": K, \"improve_seconds\": S}");
  ex->add_flag("--resume", experiment.resume, "Continue: finished cells are kept, a cell's training continues from its checkpoint");
  ex->add_option("--seeds", experiment.seeds, "Train every cell K times with training seeds 15, 16, … (default: 3 at cpu, 1 at smoke and paper)")
      ->check(CLI::Range(1, 100));
  ex->add_option("--cells", experiment.cells, "Only these cells, in this order (comma-separated labels, e.g. atom-tenma,gnn-tenma); a --resume may add cells")
      ->delimiter(',');
  ex->add_option("--device", experiment.device, "cpu or cuda")->check(CLI::IsMember({"cpu", "cuda"}))->capture_default_str();
  ex->add_option("--threads", experiment.threads, "Compute threads of each job (0: LibTorch's default, with --jobs K the cores / K)")
      ->check(CLI::Range(0, 256));
  ex->add_option("--jobs", experiment.jobs, "Seeds trained at once, each in a process of its own (the results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  ex->add_option("--worker-of", experiment.workerOf)->group("");  // set by --jobs for its worker processes

  try {
    std::vector<std::string> args = joinNegativeValues(argc, argv);
    std::reverse(args.begin(), args.end());  // CLI11 takes them last first
    app.parse(args);
  } catch (const CLI::CallForVersion&) {
    std::cout << app.version() << "\n";
    return checkStdout(0);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& error) {
    std::cerr << "autowpt: " << oneLine(error.what()) << " (see autowpt --help)\n";
    return 2;
  }

  try {
    ProgressLine::checkSetting();
    capThreads(plan.threads);
    capThreads(train.threads);
    capThreads(eval.threads);
    capThreads(experiment.threads);
    if (gen->parsed()) return checkStdout(runGenerate(generate));
    if (en->parsed()) return checkStdout(runEnergy(energy));
    if (pl->parsed()) {
      if (improve->count() > 0) {
        if (!std::isfinite(improveSeconds))  // CLI::Range lets NaN through
          throw autowpt::InputError("--improve", "", fmt::format("{}", improveSeconds), "must be a number of seconds from 0 to 86400");
        plan.improveSeconds = improveSeconds;
      }
      if (iterations->count() > 0) plan.improveIterations = static_cast<std::size_t>(improveIterations);
      if (timeLimitOption->count() > 0) plan.timeLimitSeconds = timeLimit;
      // Options of the neural planners mean nothing to a classical one: runPlan says so rather than ignore them.
      for (const char* option : {"--decode", "--model", "--device"}) plan.neuralOptionsGiven = plan.neuralOptionsGiven || pl->get_option(option)->count() > 0;
      return checkStdout(runPlan(plan));
    }
    if (ve->parsed()) return checkStdout(runVerify(verify));
    if (init->parsed()) return checkStdout(runModelInit(modelInit));
    if (average->parsed()) return checkStdout(runModelAverage(modelAverage));
    if (set->parsed()) return checkStdout(runModelSet(modelSet));
    if (tr->parsed()) return checkStdout(runTrain(train));
    if (ev->parsed()) {
      if (evalTimeLimitOption->count() > 0) eval.timeLimitSeconds = evalTimeLimit;
      return checkStdout(runEval(eval));
    }
    if (ex->parsed()) {
      if (experiment.experiment == "render") {
        if (renderDir.empty()) throw autowpt::InputError("experiment render", "", "", "needs the experiment's folder (experiment render DIR)");
        experiment.outDir = renderDir;
      } else if (!renderDir.empty()) {
        throw autowpt::InputError("experiment", "", renderDir, "takes one name; the folder is --out DIR");
      } else if (experiment.outDir.empty()) {
        throw autowpt::InputError("experiment", "--out", "", "is required: the folder of the experiment");
      }
      return checkStdout(runExperiment(experiment));
    }
  } catch (const autowpt::InputError& error) {
    std::cerr << oneLine(error.what()) << "\n";
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "autowpt: internal error: " << oneLine(error.what()) << "\n";
    return 3;
  }
  return 2;
}
