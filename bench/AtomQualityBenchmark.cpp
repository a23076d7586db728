// Quality of an ATOM model on the evaluation set (bench/eval-set), beside the
// classical planners, against the set's reference plans.
//
//   bench_atom_quality [--model FILE] [--baseline FILE] [--decodes greedy,aug:16] [--solvers nearest,savings]
//                      [--sizes 100,500,1000] [--limit K] [--set DIR] [--csv FILE] [--threads T]
//
// Default model: the shipped models/atom-paper/model.pt. One row per N and planner: mean gap to the
// references ± its standard deviation over the instances (gap = energy / reference − 1), the
// mean UAV count against the references', and the mean seconds per instance (the model loaded
// once; the decode itself). --limit K takes the first K instances of each size; --csv writes
// one row per instance and planner, for paired comparisons. Every plan passes the verifier.
// --baseline FILE: every decode also with that model ("base:<decode>"), and a second table of
// the paired differences per N and decode: model gap − baseline gap, mean ± 95 % interval
// (1.96 standard errors), and the instances where the model plans less energy (wins) or the same.

#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

#include "BenchOptions.h"
#include "EvalSet.h"
#include "heuristics/SolverRegistry.h"
#include "neural/decoding/Decoding.h"
#include "neural/Memory.h"
#include "neural/ModelFile.h"

using namespace autowpt;

namespace {

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

struct Row {
  std::vector<double> gaps;
  double uavs = 0.0, referenceUavs = 0.0, seconds = 0.0;
};

}  // namespace

int run(int argc, char** argv) {
  std::string set = AUTOWPT_EVAL_SET, model = AUTOWPT_SHIPPED_MODEL, decodes = "greedy,aug:16", solvers = "nearest,savings";
  std::string sizes, csv, baseline;
  int threads = 1, limit = 0;
  bench::BenchOptions commandLine;
  commandLine.option("--set", set)
      .option("--model", model)
      .option("--baseline", baseline)
      .option("--decodes", decodes)
      .option("--solvers", solvers)
      .option("--sizes", sizes)
      .option("--limit", limit)
      .option("--csv", csv)
      .option("--threads", threads);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  torch::set_num_threads(threads);
  neural::keepFreedMemoryWarm();
  std::set<int> sizeSet;
  for (const std::string& s : splitList(sizes)) sizeSet.insert(bench::parseInt(s));
  const std::vector<bench::EvalInstance> instances = bench::loadEvalSet(set, sizeSet, limit);
  neural::Policy atom = neural::loadModel(model, torch::kCPU);
  atom->eval();
  neural::Policy base = baseline.empty() ? nullptr : neural::loadModel(baseline, torch::kCPU);
  if (base) base->eval();

  // Planner names: "atom:<decode>" or a classical solver's name.
  std::vector<std::string> planners;
  for (const std::string& d : splitList(decodes)) planners.push_back("atom:" + d);
  if (base)
    for (const std::string& d : splitList(decodes)) planners.push_back("base:" + d);
  for (const std::string& s : splitList(solvers)) planners.push_back(s);

  std::map<std::pair<int, std::string>, Row> rows;
  std::string perInstance = "instance,n,planner,energy_j,uavs,reference_energy_j,reference_uavs,gap,seconds\n";
  for (const bench::EvalInstance& instance : instances) {
    const ProblemData problem(instance.scenario);
    for (const std::string& planner : planners) {
      const auto start = std::chrono::steady_clock::now();
      Plan plan;
      if (planner.rfind("atom:", 0) == 0 || planner.rfind("base:", 0) == 0) {
        torch::NoGradGuard noGrad;
        plan = neural::decodeBest(planner[0] == 'a' ? atom : base, problem, neural::parseDecode(planner.substr(5)), torch::kCPU);
      } else {
        plan = heuristics::solveClassical(planner, problem, {});
      }
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const Verification verification = verifyPlan(instance.scenario, plan);
      if (!verification.ok()) {
        std::cerr << planner << " on " << instance.key << ": " << verification.violations.front() << "\n";
        return 1;
      }
      const PlanReport report = evaluatePlan(problem, plan);
      const double gap = report.totalEnergyJ / instance.referenceEnergyJ - 1.0;
      Row& row = rows[{instance.n, planner}];
      row.gaps.push_back(gap);
      row.uavs += report.uavCount;
      row.referenceUavs += instance.referenceUavs;
      row.seconds += seconds;
      perInstance += fmt::format("{},{},{},{:.3f},{},{:.3f},{},{:.6f},{:.4f}\n", instance.key, instance.n, planner,
                                 report.totalEnergyJ, report.uavCount, instance.referenceEnergyJ, instance.referenceUavs,
                                 gap, seconds);
    }
  }

  fmt::print("model {}\neval set {} ({} instances)\n\n", model, set, instances.size());
  fmt::print("| N | planner | instances | gap mean ± std | UAVs (reference) | s per instance |\n");
  fmt::print("|---|---|---|---|---|---|\n");
  for (const auto& [key, row] : rows) {
    const double count = static_cast<double>(row.gaps.size());
    double mean = 0.0, squares = 0.0;
    for (double g : row.gaps) mean += g / count;
    for (double g : row.gaps) squares += (g - mean) * (g - mean);
    const double std = row.gaps.size() > 1 ? std::sqrt(squares / (count - 1.0)) : 0.0;
    fmt::print("| {} | {} | {} | {:+.2f} ± {:.2f} % | {:.2f} ({:.2f}) | {:.3f} |\n", key.first, key.second, row.gaps.size(),
               100.0 * mean, 100.0 * std, row.uavs / count, row.referenceUavs / count, row.seconds / count);
  }
  if (base) {
    fmt::print("\nbaseline {}\n\n| N | decode | instances | model − baseline gap (95 % interval) | wins / ties |\n|---|---|---|---|---|\n", baseline);
    for (const auto& [key, row] : rows) {
      if (key.second.rfind("atom:", 0) != 0) continue;
      const Row& other = rows.at({key.first, "base:" + key.second.substr(5)});
      const double count = static_cast<double>(row.gaps.size());
      double mean = 0.0, squares = 0.0;
      int wins = 0, ties = 0;
      for (std::size_t i = 0; i < row.gaps.size(); ++i) {
        mean += (row.gaps[i] - other.gaps[i]) / count;
        wins += row.gaps[i] < other.gaps[i];
        ties += row.gaps[i] == other.gaps[i];
      }
      for (std::size_t i = 0; i < row.gaps.size(); ++i) squares += std::pow(row.gaps[i] - other.gaps[i] - mean, 2);
      const double half = row.gaps.size() > 1 ? 1.96 * std::sqrt(squares / (count - 1.0) / count) : 0.0;
      fmt::print("| {} | {} | {} | {:+.2f} % ({:+.2f} … {:+.2f}) | {} / {} |\n", key.first, key.second.substr(5), row.gaps.size(),
                 100.0 * mean, 100.0 * (mean - half), 100.0 * (mean + half), wins, ties);
    }
  }
  if (!csv.empty()) io::writeTextFile(csv, perInstance);
  return 0;
}

int main(int argc, char** argv) {
  // A bad option value (an unknown solver or decode, a missing model) is one line and exit 2.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_atom_quality: " << e.what() << "\n";
    return 2;
  }
}
