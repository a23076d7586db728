#include "neural/training/Imitation.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "generate/Generator.h"
#include "heuristics/SolverRegistry.h"
#include "search/Improver.h"
#include "system/InputError.h"
#include "system/Random.h"

namespace autowpt::neural {

Plan teacherPlan(const ProblemData& problem, int iterations, std::uint64_t seed) {
  heuristics::SolveOptions solve;
  solve.seed = seed;
  const Plan start = heuristics::solveClassical("savings", problem, solve);
  search::ImproveOptions improve;
  improve.maxIterations = static_cast<std::size_t>(iterations);
  improve.seed = seed;
  return search::improvePlan(problem, start, improve);
}

std::vector<std::size_t> canonicalTour(const ProblemData& problem, const Plan& plan) {
  const Point depot = problem.depot();
  struct Ordered {
    double angle;
    std::vector<std::size_t> iotds;
  };
  std::vector<Ordered> routes;
  for (const Route& route : plan.routes) {
    if (route.iotds.empty()) continue;
    double cx = 0.0, cy = 0.0;
    for (std::size_t i : route.iotds) {
      cx += problem.position(i).x / static_cast<double>(route.iotds.size());
      cy += problem.position(i).y / static_cast<double>(route.iotds.size());
    }
    std::vector<std::size_t> iotds = route.iotds;
    auto fromDepot = [&](std::size_t i) { return std::hypot(problem.position(i).x - depot.x, problem.position(i).y - depot.y); };
    if (fromDepot(iotds.back()) < fromDepot(iotds.front())) std::reverse(iotds.begin(), iotds.end());
    routes.push_back({std::atan2(cy - depot.y, cx - depot.x), std::move(iotds)});
  }
  std::stable_sort(routes.begin(), routes.end(), [](const Ordered& a, const Ordered& b) { return a.angle < b.angle; });
  std::vector<std::size_t> tour;
  for (const Ordered& r : routes) tour.insert(tour.end(), r.iotds.begin(), r.iotds.end());
  return tour;
}

namespace {

generate::GeneratorSettings labelSettings(const TrainingConfig& c, int n) {
  generate::GeneratorSettings settings = generate::presetByName(c.preset);
  for (const std::string& o : c.overrides) generate::applyOverride(settings, o);
  settings.n = static_cast<std::size_t>(n);
  return settings;
}

/// The k-th label's seed and size: a stream of its own, fixed by the run's seed.
std::vector<std::pair<std::uint64_t, int>> labelInstances(const TrainingConfig& c) {
  Rng rng(c.seed * 0x9e3779b97f4a7c15ULL + 0x1abe1);
  std::vector<std::pair<std::uint64_t, int>> out;
  for (int k = 0; k < c.labelPool; ++k) {
    const int n = c.minN + static_cast<int>(rng.below(static_cast<std::uint64_t>(c.maxN - c.minN + 1)));
    out.emplace_back(rng.next(), n);
  }
  return out;
}

bool parseLabel(const std::string& line, Label& label, int& index) {
  std::istringstream in(line);
  std::string field;
  std::vector<std::string> fields;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (fields.size() != 5) return false;
  try {
    index = std::stoi(fields[0]);
    label.seed = std::stoull(fields[1]);
    label.n = std::stoi(fields[2]);
    label.teacherEnergyJ = std::stod(fields[3]);
  } catch (const std::exception&) {
    return false;
  }
  std::istringstream tour(fields[4]);
  for (std::size_t i; tour >> i;) label.tour.push_back(i);
  return static_cast<int>(label.tour.size()) == label.n;
}

}  // namespace

std::vector<Label> loadOrBuildLabels(const TrainingConfig& config, const std::string& outDir, std::ostream& progress) {
  const std::string path = outDir + "/labels.csv";
  const auto instances = labelInstances(config);
  std::vector<Label> labels;
  {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // header
    // Lines that match the expected instance in order are kept; a torn last line is dropped.
    for (int index; std::getline(in, line) && labels.size() < instances.size();) {
      Label label;
      const auto& [seed, n] = instances[labels.size()];
      if (!parseLabel(line, label, index) || index != static_cast<int>(labels.size()) || label.seed != seed || label.n != n) break;
      labels.push_back(std::move(label));
    }
  }
  if (labels.size() == instances.size()) return labels;
  {  // Rewrite what was kept (drops a torn line), then append the rest as it is built.
    std::ofstream out(path, std::ios::trunc);
    out << "index,seed,n,teacher_energy_j,tour\n";
    for (std::size_t k = 0; k < labels.size(); ++k) {
      out << fmt::format("{},{},{},{:.3f},", k, labels[k].seed, labels[k].n, labels[k].teacherEnergyJ);
      for (std::size_t i : labels[k].tour) out << i << ' ';
      out << '\n';
    }
    if (!out) throw InputError(path, "", "", "cannot be written");
  }
  std::ofstream out(path, std::ios::app);
  const bool terminal = ::isatty(STDOUT_FILENO) && &progress == &std::cout;
  const auto start = std::chrono::steady_clock::now();
  auto lastLine = start;
  const std::size_t already = labels.size();
  for (std::size_t k = labels.size(); k < instances.size(); ++k) {
    const auto& [seed, n] = instances[k];
    const Scenario scenario = generate::generateScenario(labelSettings(config, n), seed);
    const ProblemData problem(scenario);
    const Plan plan = teacherPlan(problem, config.teacherIterations, seed);
    Label label{seed, n, evaluatePlan(problem, plan).totalEnergyJ, canonicalTour(problem, plan)};
    out << fmt::format("{},{},{},{:.3f},", k, label.seed, label.n, label.teacherEnergyJ);
    for (std::size_t i : label.tour) out << i << ' ';
    out << '\n' << std::flush;  // each label on disk as soon as it exists
    labels.push_back(std::move(label));
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start).count();
    const double eta = elapsed / static_cast<double>(k + 1 - already) * static_cast<double>(instances.size() - k - 1);
    if (terminal) {
      const int width = 30, filled = static_cast<int>(width * (k + 1) / instances.size());
      progress << fmt::format("\rteacher labels [{}{}] {}/{} ETA {:.0f} s   ", std::string(static_cast<std::size_t>(filled), '#'),
                              std::string(static_cast<std::size_t>(width - filled), '.'), k + 1, instances.size(), eta)
               << std::flush;
    } else if (std::chrono::duration<double>(now - lastLine).count() >= 30.0 || k + 1 == instances.size()) {
      lastLine = now;
      progress << fmt::format("teacher labels {}/{}, ETA {:.0f} s\n", k + 1, instances.size(), eta) << std::flush;
    }
  }
  if (terminal) progress << "\n";
  return labels;
}

DecodeRecord tourRecord(const InstanceBatch& batch, const std::vector<const std::vector<std::size_t>*>& tours,
                        torch::Tensor* iotdStep) {
  DecodeState state(batch);
  const std::int64_t B = batch.batchSize;
  std::vector<std::size_t> next(static_cast<std::size_t>(B), 0);
  std::vector<torch::Tensor> currents, storages, batteries, masks, actions, actives, chosenIotd;
  while (!state.allDone()) {
    if (static_cast<std::int64_t>(actions.size()) > state.maxSteps()) throw std::logic_error("a teacher tour did not finish");
    const torch::Tensor mask = state.mask().to(torch::kCPU);
    const torch::Tensor current = state.current().to(torch::kCPU), done = state.done().to(torch::kCPU);
    auto m = mask.accessor<bool, 2>();
    torch::Tensor action = torch::zeros({B}, torch::kInt64), iotd = torch::zeros({B}, torch::kFloat32);
    for (std::int64_t b = 0; b < B; ++b) {
      const auto& tour = *tours[static_cast<std::size_t>(b)];
      std::size_t& k = next[static_cast<std::size_t>(b)];
      if (done[b].item<bool>() || k >= tour.size()) continue;  // back to the depot (or waiting there)
      const auto node = static_cast<std::int64_t>(tour[k]) + 1;
      if (m[b][node]) {
        action[b] = node;
        iotd[b] = 1.0f;
        ++k;
      } else if (current[b].item<std::int64_t>() == 0) {
        throw std::logic_error("a teacher tour's IoTD does not fit a fresh UAV");
      }
    }
    currents.push_back(state.current());
    storages.push_back(state.storageShare());
    batteries.push_back(state.batteryShare());
    masks.push_back(state.mask());
    actions.push_back(action.masked_fill(done, 0).to(mask.device()));
    actives.push_back(state.done().logical_not());
    chosenIotd.push_back(iotd);
    state.step(action.to(state.current().device()));
  }
  if (iotdStep) *iotdStep = torch::stack(chosenIotd, 1).to(batch.x.device());
  return {torch::stack(currents, 1), torch::stack(storages, 1), torch::stack(batteries, 1),
          torch::stack(masks, 1),    torch::stack(actions, 1),  torch::stack(actives, 1)};
}

}  // namespace autowpt::neural
