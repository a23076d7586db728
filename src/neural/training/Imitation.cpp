#include "neural/training/Imitation.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <atomic>
#include <exception>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "generate/Generator.h"
#include "heuristics/SolverRegistry.h"
#include "os/FileLock.h"
#include "io/FileText.h"
#include "neural/ModelFile.h"
#include "search/Improver.h"
#include "system/InputError.h"
#include "system/Random.h"

namespace autowpt::neural {

Plan teacherPlan(const ProblemData& problem, int iterations, std::uint64_t seed) {
  heuristics::SolveOptions solve;
  solve.seed = seed;
  solve.threads = 1;  // labels are built an instance per thread (--label-jobs)
  const Plan start = heuristics::solveClassical("savings", problem, solve);
  search::ImproveOptions improve;
  improve.maxIterations = static_cast<std::size_t>(iterations);
  improve.seed = seed;
  return search::improvePlan(problem, start, improve);
}

Plan modelTeacherPlan(Policy& teacher, const ProblemData& problem, const std::string& decode, int iterations, std::uint64_t seed) {
  DecodeOptions options = parseDecode(decode);
  options.seed = seed;
  const Plan decoded = decodeBest(teacher, problem, options, torch::kCPU);
  if (iterations == 0) return decoded;
  search::ImproveOptions improve;
  improve.maxIterations = static_cast<std::size_t>(iterations);
  improve.seed = seed;
  return search::improvePlan(problem, decoded, improve);
}

namespace {

/// The routes in the order of their centroids' polar angle about the depot, each starting at
/// its end nearer the depot.
std::vector<std::vector<std::size_t>> sweepRoutes(const ProblemData& problem, const std::vector<std::vector<std::size_t>>& routes) {
  const Point depot = problem.depot();
  struct Ordered {
    double angle;
    std::vector<std::size_t> iotds;
  };
  std::vector<Ordered> ordered;
  for (const std::vector<std::size_t>& route : routes) {
    if (route.empty()) continue;
    double cx = 0.0, cy = 0.0;
    for (std::size_t i : route) {
      cx += problem.position(i).x / static_cast<double>(route.size());
      cy += problem.position(i).y / static_cast<double>(route.size());
    }
    std::vector<std::size_t> iotds = route;
    auto fromDepot = [&](std::size_t i) { return std::hypot(problem.position(i).x - depot.x, problem.position(i).y - depot.y); };
    if (fromDepot(iotds.back()) < fromDepot(iotds.front())) std::reverse(iotds.begin(), iotds.end());
    ordered.push_back({std::atan2(cy - depot.y, cx - depot.x), std::move(iotds)});
  }
  std::stable_sort(ordered.begin(), ordered.end(), [](const Ordered& a, const Ordered& b) { return a.angle < b.angle; });
  std::vector<std::vector<std::size_t>> out;
  for (Ordered& r : ordered) out.push_back(std::move(r.iotds));
  return out;
}

std::vector<std::size_t> concatenated(const std::vector<std::vector<std::size_t>>& routes) {
  std::vector<std::size_t> tour;
  for (const auto& r : routes) tour.insert(tour.end(), r.begin(), r.end());
  return tour;
}

}  // namespace

std::vector<std::size_t> canonicalTour(const ProblemData& problem, const std::vector<std::vector<std::size_t>>& routes) {
  return concatenated(sweepRoutes(problem, routes));
}

std::vector<std::vector<std::size_t>> equivalentTours(const ProblemData& problem, const Label& label, int count, std::optional<std::size_t> first) {
  if (count != 1 && count != 2 && count != 4 && count != 8 && count != 16)
    throw std::logic_error("equivalentTours: count must be 1, 2, 4, 8 or 16");
  if (label.routes.empty() || (count == 1 && !first)) return {label.tour};
  std::vector<std::vector<std::size_t>> sweep = sweepRoutes(problem, label.routes);
  std::size_t given = 0;  // routes at the front whose place and direction are fixed
  if (first) {
    // The sweep from the route that ends at `first`, that route from there.
    const auto from = std::find_if(sweep.begin(), sweep.end(), [&](const auto& r) { return r.front() == *first || r.back() == *first; });
    if (from == sweep.end()) throw std::logic_error("equivalentTours: the first IoTD is no end of a teacher route");
    std::rotate(sweep.begin(), from, sweep.end());
    if (sweep.front().front() != *first) std::reverse(sweep.front().begin(), sweep.front().end());
    given = 1;
  }
  std::vector<std::vector<std::size_t>> tours;
  const int flips = std::max(1, count / 2);  // direction patterns of the next log2(flips) routes met
  for (int way = 0; way < std::min(count, 2); ++way) {
    std::vector<std::vector<std::size_t>> routes = sweep;
    if (way == 1) std::reverse(routes.begin() + static_cast<std::ptrdiff_t>(given), routes.end());
    for (int pattern = 0; pattern < flips; ++pattern) {
      std::vector<std::vector<std::size_t>> flipped = routes;
      for (std::size_t k = 0; given + k < flipped.size() && k < 4; ++k)
        if (pattern & (1 << k)) std::reverse(flipped[given + k].begin(), flipped[given + k].end());
      std::vector<std::size_t> tour = concatenated(flipped);
      if (std::find(tours.begin(), tours.end(), tour) == tours.end()) tours.push_back(std::move(tour));
    }
  }
  return tours;
}

std::optional<std::size_t> likeliestStart(const Label& label, const float* firstStepScores) {
  std::optional<std::size_t> best;
  for (const std::vector<std::size_t>& route : label.routes)
    for (const std::size_t end : {route.front(), route.back()}) {
      const float score = firstStepScores[end + 1];
      if (std::isfinite(score) && (!best || score > firstStepScores[*best + 1] || (score == firstStepScores[*best + 1] && end < *best))) best = end;
    }
  return best;
}

std::vector<std::size_t> canonicalTour(const ProblemData& problem, const Plan& plan) {
  std::vector<std::vector<std::size_t>> routes;
  for (const Route& route : plan.routes) routes.push_back(route.iotds);
  return canonicalTour(problem, routes);
}

Label labelOf(const ProblemData& problem, const Plan& plan, std::uint64_t seed) {
  Label label{seed, static_cast<int>(problem.size()), evaluatePlan(problem, plan).totalEnergyJ, {}, canonicalTour(problem, plan)};
  for (const Route& route : plan.routes)
    if (!route.iotds.empty()) label.routes.push_back(route.iotds);
  return label;
}

std::string labelsFile(const TrainingConfig& config, const std::string& outDir) {
  return config.labelsPath.empty() ? outDir + "/labels.csv" : config.labelsPath;
}

namespace {

/// The k-th label's seed and size: a stream of its own, fixed by the run's label_seed (or seed). With one size
/// range (n_min … n_max) the stream is the one of the first label pools.
std::vector<std::pair<std::uint64_t, int>> labelInstances(const TrainingConfig& c) {
  Rng rng(c.labelSeed.value_or(c.seed) * 0x9e3779b97f4a7c15ULL + 0x1abe1);
  double totalShare = 0.0;
  for (const auto& range : c.labelSizes) totalShare += range.share;
  std::vector<std::pair<std::uint64_t, int>> out;
  for (int k = 0; k < c.labelPool; ++k) {
    int lo = c.minN, hi = c.maxN;
    if (!c.labelSizes.empty()) {
      double pick = rng.uniform() * totalShare;
      std::size_t r = 0;
      while (r + 1 < c.labelSizes.size() && pick >= c.labelSizes[r].share) pick -= c.labelSizes[r++].share;
      lo = c.labelSizes[r].minN;
      hi = c.labelSizes[r].maxN;
    }
    const int n = lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo + 1)));
    out.emplace_back(rng.next(), n);
  }
  return out;
}

/// One line of the label file: index, seed, n, teacher energy, the teacher's routes (IoTD
/// indices, routes separated by '|'). A file of the first format has the canonical tour there.
std::string labelLine(std::size_t index, const Label& label) {
  std::string line = fmt::format("{},{},{},{:.3f},", index, label.seed, label.n, label.teacherEnergyJ);
  for (std::size_t r = 0; r < label.routes.size(); ++r) {
    if (r > 0) line += '|';
    for (std::size_t k = 0; k < label.routes[r].size(); ++k) {
      if (k > 0) line += ' ';
      line += std::to_string(label.routes[r][k]);
    }
  }
  return line + '\n';
}

/// Reads one line of a label file; the empty string when it is a label, else what is wrong
/// with it (every IoTD 0 … n − 1 exactly once in the routes).
std::string parseLabel(const std::string& line, Label& label, int& index) {
  std::istringstream in(line);
  std::string field;
  std::vector<std::string> fields;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (fields.size() != 5) return "must have 5 fields: index,seed,n,teacher_energy_j,routes";
  try {
    index = std::stoi(fields[0]);
    label.seed = std::stoull(fields[1]);
    label.n = std::stoi(fields[2]);
    label.teacherEnergyJ = std::stod(fields[3]);
  } catch (const std::exception&) {
    return "must have numbers in its index, seed, n and teacher_energy_j fields";
  }
  if (label.n < 1 || label.n > 10'000'000) return "must have n from 1 to 10 000 000";
  std::vector<char> seen(static_cast<std::size_t>(label.n), 0);
  std::istringstream routes(fields[4]);
  for (std::string route; std::getline(routes, route, '|');) {
    std::istringstream iotds(route);
    label.routes.emplace_back();
    std::string token;
    while (iotds >> token) {
      std::size_t i = 0;
      const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), i);
      if (error != std::errc() || end != token.data() + token.size())
        return fmt::format("has \"{}\" in its routes, which is not an IoTD index", token);
      if (i >= seen.size()) return fmt::format("has IoTD {} in its routes, which an instance of n = {} lacks", i, label.n);
      if (seen[i]) return fmt::format("has IoTD {} twice in its routes", i);
      seen[i] = 1;
      label.routes.back().push_back(i);
    }
  }
  const auto missing = std::find(seen.begin(), seen.end(), 0);
  if (missing != seen.end()) return fmt::format("lacks IoTD {} in its routes (each of 0 … {} once)", missing - seen.begin(), label.n - 1);
  return "";
}

/// `teacher` is the config's teacher_model (loaded), null for the savings teacher.
Label makeLabel(const TrainingConfig& config, std::uint64_t seed, int n, Policy* teacher) {
  const Scenario scenario = generate::generateScenario(presetAt(config.preset, config.overrides, n), seed);
  const ProblemData problem(scenario);
  if (!teacher) return labelOf(problem, teacherPlan(problem, config.teacherIterations, seed), seed);
  return labelOf(problem, modelTeacherPlan(*teacher, problem, config.teacherDecode, config.teacherIterations, seed), seed);
}

/// 64-bit FNV-1a of a file's bytes: which model built a label file.
std::uint64_t fileDigest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "", "cannot be read (the teacher_model of a label pool)");
  std::uint64_t h = 14695981039346656037ULL;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    for (std::streamsize k = 0; k < in.gcount(); ++k) h = (h ^ static_cast<unsigned char>(buffer[k])) * 1099511628211ULL;
    if (!in) break;
  }
  return h;
}

/// What a model teacher's label file was built by, kept beside it in PATH.teacher: the same
/// instances labelled by another model, decode or search budget are other labels, and one file
/// never mixes them. The savings teacher's files (the first ones) have no such file.
std::string modelTeacherIdentity(const TrainingConfig& config) {
  return fmt::format("teacher_model fnv1a64 {:016x}, teacher_decode {}, teacher_iterations {}", fileDigest(config.teacherModel),
                     config.teacherDecode, config.teacherIterations);
}

/// Refuses a label file built by another teacher than `wanted` (modelTeacherIdentity, empty for
/// savings); `holdsLabels`: the file has labels (an empty or missing one is anyone's to build).
void checkTeacher(const std::string& wanted, const std::string& path, bool holdsLabels) {
  std::string built;
  if (std::ifstream in(path + ".teacher"); in) std::getline(in, built);
  if (!holdsLabels || built == wanted) return;
  if (wanted.empty())
    throw InputError(path, "", built, "holds labels of a model teacher (its .teacher file): this config's teacher is savings");
  throw InputError(path, "", built.empty() ? "savings" : built,
                   fmt::format("holds labels of another teacher than this config's ({}): give the run its own \"labels\" file", wanted));
}

}  // namespace

namespace {

/// The labels on disk that match the pool's instances, in order (a torn last line is dropped).
/// A pool that is a prefix of a larger one's (the same seed and sizes, fewer labels) reads the
/// larger one's file, even while it is still being built.
std::vector<Label> readLabelFile(const TrainingConfig& config, const std::string& path, const std::vector<std::pair<std::uint64_t, int>>& instances) {
  std::vector<Label> labels;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header: "…,routes", or "…,tour" in the first format
  const bool firstFormat = line.size() >= 5 && line.compare(line.size() - 5, 5, ",tour") == 0;
  for (int index = -1; labels.size() < instances.size() && std::getline(in, line);) {
    Label label;
    const auto& [seed, n] = instances[labels.size()];
    const std::string wrong = parseLabel(line, label, index);
    // A last line without its newline is one a crash tore while writing: it is rebuilt.
    // Any other bad line is refused, so that nothing trains on it and nothing after it is lost.
    if (!wrong.empty() && in.eof()) break;
    if (!wrong.empty()) throw InputError(path, fmt::format("line {}", labels.size() + 2), line.substr(0, 60), wrong);
    if (index != static_cast<int>(labels.size()) || label.seed != seed || label.n != n)
      // Another pool's labels: never overwritten (they may have cost hours).
      throw InputError(path, fmt::format("line {}", labels.size() + 2), fmt::format("index {}, seed {}, n {}", index, label.seed, label.n),
                       fmt::format("is a label of other instances (this config's label {} is seed {}, n {}): give the run "
                                   "its own \"labels\" file, or the label_seed of the run that built this one",
                                   labels.size(), seed, n));
    if (firstFormat) {  // the canonical tour itself; the routes were not kept
      if (label.routes.size() != 1) break;
      label.tour = std::move(label.routes.front());
      label.routes.clear();
    }
    labels.push_back(std::move(label));
  }
  if (firstFormat && !labels.empty() && labels.size() < instances.size())
    throw InputError(path, "", "", "holds labels of the first format (tours without routes): finish or remove it");
  // The canonical tour follows from the routes and the instance.
  for (Label& label : labels) {
    if (!label.tour.empty()) continue;
    const Scenario scenario = generate::generateScenario(presetAt(config.preset, config.overrides, label.n), label.seed);
    label.tour = canonicalTour(ProblemData(scenario), label.routes);
  }
  return labels;
}

/// Labels instances[labels.size() …] with `jobs` workers, appending each to `path` (already
/// holding `labels`) as soon as it is the next in index order, so that the file is always a
/// prefix of the pool; the progress as a bar on a terminal, else a line every 30 s.
void buildLabels(const TrainingConfig& config, const std::string& path, const std::vector<std::pair<std::uint64_t, int>>& instances,
                 std::vector<Label>& labels, std::ostream& progress, int jobs) {
  std::ofstream out(path, std::ios::app);
  const bool terminal = ::isatty(STDOUT_FILENO) && &progress == &std::cout;
  const auto start = std::chrono::steady_clock::now();
  auto lastLine = start;
  const std::size_t already = labels.size();
  // Workers label the next unclaimed instance; whoever completes the next one in index order
  // writes every finished label from there, so the file is always a prefix of the pool.
  std::vector<std::optional<Label>> built(instances.size());
  std::mutex lock;
  std::atomic<std::size_t> nextIndex{already};
  std::exception_ptr failure;
  auto work = [&] {
    std::optional<Policy> teacher;  // each worker decodes with a copy of its own
    for (std::size_t k = nextIndex++; k < instances.size(); k = nextIndex++) {
      Label label;
      try {
        if (!config.teacherModel.empty() && !teacher) teacher = loadModel(config.teacherModel, torch::kCPU);
        label = makeLabel(config, instances[k].first, instances[k].second, teacher ? &*teacher : nullptr);
      } catch (...) {
        const std::lock_guard<std::mutex> guard(lock);
        if (!failure) failure = std::current_exception();
        nextIndex = instances.size();
        return;
      }
      const std::lock_guard<std::mutex> guard(lock);
      built[k] = std::move(label);
      while (labels.size() < instances.size() && built[labels.size()]) {
        out << labelLine(labels.size(), *built[labels.size()]) << std::flush;  // each label on disk as soon as it is next
        labels.push_back(std::move(*built[labels.size()]));
        built[labels.size() - 1].reset();
      }
      const auto now = std::chrono::steady_clock::now();
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const std::size_t done = labels.size();
      const double eta = done > already ? elapsed / static_cast<double>(done - already) * static_cast<double>(instances.size() - done) : 0.0;
      if (terminal) {
        const int width = 30, filled = static_cast<int>(width * done / instances.size());
        progress << fmt::format("\rteacher labels [{}{}] {}/{} ETA {:.0f} s   ", std::string(static_cast<std::size_t>(filled), '#'),
                                std::string(static_cast<std::size_t>(width - filled), '.'), done, instances.size(), eta)
                 << std::flush;
      } else if (std::chrono::duration<double>(now - lastLine).count() >= 30.0 || done == instances.size()) {
        lastLine = now;
        progress << fmt::format("teacher labels {}/{}, ETA {:.0f} s\n", done, instances.size(), eta) << std::flush;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, jobs); ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (!out) throw InputError(path, "", "", "cannot be written");
  if (terminal) progress << "\n";
}

}  // namespace

std::vector<Label> loadOrBuildLabels(const TrainingConfig& config, const std::string& path, std::ostream& progress, int jobs) {
  const auto instances = labelInstances(config);
  const std::string teacherIdentity = config.teacherModel.empty() ? "" : modelTeacherIdentity(config);
  std::vector<Label> labels = readLabelFile(config, path, instances);
  checkTeacher(teacherIdentity, path, !labels.empty());
  if (labels.size() == instances.size()) return labels;
  // One builder at a time per label file: a second is refused, naming the first.
  std::error_code ec;
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  const os::FileLock builder(path + ".lock", path);
  labels = readLabelFile(config, path, instances);  // as the last builder left it
  checkTeacher(teacherIdentity, path, !labels.empty());
  if (labels.size() == instances.size()) return labels;
  if (!teacherIdentity.empty()) io::writeTextFile(path + ".teacher", teacherIdentity + "\n");
  {  // Rewrite what was kept (drops a torn line), then append the rest as it is built.
    std::ofstream out(path, std::ios::trunc);
    out << "index,seed,n,teacher_energy_j,routes\n";
    for (std::size_t k = 0; k < labels.size(); ++k) out << labelLine(k, labels[k]);
    if (!out) throw InputError(path, "", "", "cannot be written");
  }
  buildLabels(config, path, instances, labels, progress, jobs);
  return labels;
}

RunLabels loadRunLabels(const TrainingConfig& config, const std::string& outDir, std::ostream& progress, int jobs) {
  // The first labels of a pool are trained on, its last heldout_labels held out.
  auto trainable = [](const TrainingConfig& c, std::size_t size) { return size - std::min(size, static_cast<std::size_t>(c.heldoutLabels)); };
  RunLabels run;
  if (config.labelSources.empty()) {
    run.labels = loadOrBuildLabels(config, labelsFile(config, outDir), progress, jobs);
    run.trainable = trainable(config, run.labels.size());
    // The teacher model's own visiting order: its routes as it decoded them (a split keeps the
    // decoded order), instead of the sweep's canonical order.
    if (config.labelTour == "decoded")
      for (Label& label : run.labels) label.tour = concatenated(label.routes);
    return run;
  }
  std::vector<Label> heldout;
  for (const std::string& path : config.labelSources) {
    const TrainingConfig source = readTrainingConfig(io::readTextFile(path), path);
    if (source.trainer != "imitation") throw InputError(path, "trainer", source.trainer, "must be imitation in a label source");
    if (!source.labelSources.empty()) throw InputError(path, "label_sources", "", "is not allowed in a label source: it needs a pool of its own");
    if (source.labelsPath.empty()) throw InputError(path, "labels", "", "must name the label file in a label source");
    if (source.preset != config.preset || source.overrides != config.overrides)
      throw InputError(path, "preset", source.preset,
                       fmt::format("must be the run's ({}), and so must the overrides: the label instances are generated from them", config.preset));
    std::vector<Label> labels = loadOrBuildLabels(source, source.labelsPath, progress, jobs);
    const auto split = labels.begin() + static_cast<std::ptrdiff_t>(trainable(source, labels.size()));
    run.labels.insert(run.labels.end(), std::make_move_iterator(labels.begin()), std::make_move_iterator(split));
    heldout.insert(heldout.end(), std::make_move_iterator(split), std::make_move_iterator(labels.end()));
  }
  run.trainable = run.labels.size();
  run.labels.insert(run.labels.end(), std::make_move_iterator(heldout.begin()), std::make_move_iterator(heldout.end()));
  return run;
}

void groupBatchesBySize(std::vector<std::size_t>& order, std::size_t count, const std::vector<Label>& labels, std::size_t batchSize, Rng& rng) {
  count = std::min(count, order.size());
  std::stable_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(count),
                   [&](std::size_t a, std::size_t b) { return labels[a].n < labels[b].n; });
  const std::size_t full = count / batchSize;
  auto batchStart = [&](std::size_t k) { return order.begin() + static_cast<std::ptrdiff_t>(k * batchSize); };
  for (std::size_t i = 0; i + 1 < full; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(rng.below(full - i));
    if (j != i) std::swap_ranges(batchStart(i), batchStart(i + 1), batchStart(j));
  }
}

std::vector<std::size_t> tourWithReturns(const Label& label) {
  if (label.routes.empty()) throw InputError("labels", "", "", "of the first format (tours without routes) cannot be replayed with the teacher's returns");
  std::vector<std::size_t> routeOf(static_cast<std::size_t>(label.n), 0);
  for (std::size_t r = 0; r < label.routes.size(); ++r)
    for (const std::size_t i : label.routes[r]) routeOf[i] = r;
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < label.tour.size(); ++k) {
    if (k > 0 && routeOf[label.tour[k]] != routeOf[label.tour[k - 1]]) out.push_back(kReturnStep);
    out.push_back(label.tour[k]);
  }
  if (!out.empty()) out.push_back(kReturnStep);
  return out;
}

DecodeRecord tourRecord(const InstanceBatch& batch, const std::vector<const std::vector<std::size_t>*>& tours,
                        torch::Tensor* iotdStep, double returnWeight) {
  DecodeState state(batch);
  const std::int64_t B = batch.batchSize;
  std::vector<std::size_t> next(static_cast<std::size_t>(B), 0);
  // Forced returns: the UAV goes home only when nothing fits, so the label at each step is the
  // first IoTD of the tour not yet served that fits (the tour's own next one whenever it fits).
  // Implied returns: the mask allows every unserved IoTD, so the label is the tour's next.
  std::vector<std::vector<char>> served(static_cast<std::size_t>(B));
  std::vector<char> withReturns(static_cast<std::size_t>(B), 0);  // tours of tourWithReturns
  for (std::int64_t b = 0; b < B; ++b) {
    const auto& tour = *tours[static_cast<std::size_t>(b)];
    served[static_cast<std::size_t>(b)].assign(tour.size(), 0);
    withReturns[static_cast<std::size_t>(b)] = std::find(tour.begin(), tour.end(), kReturnStep) != tour.end();
  }
  std::vector<torch::Tensor> currents, storages, batteries, masks, actions, actives, chosenIotd;
  while (!state.allDone()) {
    if (static_cast<std::int64_t>(actions.size()) > state.maxSteps()) throw std::logic_error("a teacher tour did not finish");
    const torch::Tensor mask = state.mask().to(torch::kCPU);
    const torch::Tensor current = state.current().to(torch::kCPU), done = state.done().to(torch::kCPU);
    // Element access through accessors: a tensor element per row and step (select, item) cost a
    // fifth of an imitation step at N = 300.
    auto m = mask.accessor<bool, 2>();
    const auto isDone = done.accessor<bool, 1>();
    const auto at = current.accessor<std::int64_t, 1>();
    torch::Tensor action = torch::zeros({B}, torch::kInt64), iotd = torch::zeros({B}, torch::kFloat32);
    auto chosen = action.accessor<std::int64_t, 1>();
    auto isIotd = iotd.accessor<float, 1>();
    for (std::int64_t b = 0; b < B; ++b) {
      const auto& tour = *tours[static_cast<std::size_t>(b)];
      std::size_t& k = next[static_cast<std::size_t>(b)];
      std::vector<char>& taken = served[static_cast<std::size_t>(b)];
      while (k < tour.size() && (taken[k] || (tour[k] == kReturnStep && at[b] == 0))) ++k;
      if (isDone[b] || k >= tour.size()) continue;  // back to the depot (or waiting there)
      if (tour[k] == kReturnStep) {  // the teacher's own return: a labelled step
        chosen[b] = 0;
        isIotd[b] = static_cast<float>(returnWeight);
        taken[k] = 1;
        continue;
      }
      std::size_t pick = k;
      if (batch.returns == ReturnRule::Forced)
        while (pick < tour.size() && (taken[pick] || !m[b][static_cast<std::int64_t>(tour[pick]) + 1])) ++pick;
      const bool fits = pick < tour.size() && tour[pick] != kReturnStep && m[b][static_cast<std::int64_t>(tour[pick]) + 1];
      if (fits) {
        chosen[b] = static_cast<std::int64_t>(tour[pick]) + 1;
        isIotd[b] = 1.0f;
        taken[pick] = 1;
      } else if (at[b] == 0) {
        throw std::logic_error("a teacher tour's IoTD does not fit a fresh UAV");
      } else if (withReturns[static_cast<std::size_t>(b)]) {
        throw std::logic_error("a teacher route does not fit the UAV the mask allows");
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

namespace {

/// The expert's choice at each step of `record`, a decode of the rows of `tours` by the policy
/// itself: the first IoTD of the row's tour not yet visited that the step's mask allows, searched
/// from the place after the IoTD the decode visited last (cyclically, from the tour's start at
/// first). Returns (R, T) long targets and (R, T) float weights, 1 where the step chose an IoTD
/// and such an IoTD exists; elsewhere the target is the record's own action (a finite log p).
std::pair<torch::Tensor, torch::Tensor> expertTargets(const DecodeRecord& record, const std::vector<const std::vector<std::size_t>*>& tours) {
  const torch::Tensor action = record.action.to(torch::kCPU).contiguous(), mask = record.mask.to(torch::kCPU).contiguous(),
                      active = record.active.to(torch::kCPU).contiguous();
  const std::int64_t R = action.size(0), T = action.size(1);
  torch::Tensor target = action.clone(), weight = torch::zeros({R, T}, torch::kFloat32);
  auto a = action.accessor<std::int64_t, 2>();
  auto m = mask.accessor<bool, 3>();
  auto on = active.accessor<bool, 2>();
  auto out = target.accessor<std::int64_t, 2>();
  auto w = weight.accessor<float, 2>();
  for (std::int64_t r = 0; r < R; ++r) {
    const std::vector<std::size_t>& tour = *tours[static_cast<std::size_t>(r)];
    std::vector<std::size_t> place(tour.size());
    for (std::size_t k = 0; k < tour.size(); ++k) place[tour[k]] = k;
    std::vector<char> visited(tour.size(), 0);
    std::size_t from = 0;
    for (std::int64_t t = 0; t < T && on[r][t]; ++t) {
      if (a[r][t] >= 1) {
        for (std::size_t j = 0; j < tour.size(); ++j) {
          const std::size_t k = (from + j) % tour.size();
          if (!visited[k] && m[r][t][static_cast<std::int64_t>(tour[k]) + 1]) {
            out[r][t] = static_cast<std::int64_t>(tour[k]) + 1;
            w[r][t] = 1.0f;
            break;
          }
        }
        const std::size_t k = place[static_cast<std::size_t>(a[r][t] - 1)];
        visited[k] = 1;
        from = (k + 1) % tour.size();
      }
    }
  }
  return {target.to(record.action.device()), weight.to(record.action.device())};
}

}  // namespace

TourLikelihood tourLikelihood(Policy& actor, const std::vector<const ProblemData*>& problems, const std::vector<const Label*>& labels,
                              int orders, bool likeliestStarts, bool rollouts, const std::vector<SquareTransform>& views,
                              torch::Device device, std::optional<double> teacherReturnWeight) {
  if (teacherReturnWeight && (orders > 1 || likeliestStarts || rollouts || actor->config().returnsFollowTheState()))
    throw std::logic_error("the teacher's returns need one tour per label, no DAgger and a model with chosen returns");
  const InstanceBatch batch = makeBatch(problems, actor->config(), device, views);
  // One encoding, with the graph for training, serves every replay and decode below (those
  // without gradients run under NoGradGuard, which records nothing on it).
  const Encoding encoding = actor->encode(batch);
  // Each label's tour: the canonical one, or the likeliest of its equivalent tours, found by a
  // replay without gradients of all S of them (max Σ log p has the argmax tour's gradient);
  // with likeliestStarts all of them start where the policy's first step rates highest.
  std::vector<std::vector<std::size_t>> chosen;
  const std::int64_t S = orders;
  if (S > 1 || likeliestStarts) {
    torch::NoGradGuard noGrad;
    std::vector<std::optional<std::size_t>> starts(labels.size());
    if (likeliestStarts) {
      const torch::Tensor first = firstStepLogProbabilities(actor, batch, encoding);  // (B, nodes)
      for (std::size_t b = 0; b < labels.size(); ++b) starts[b] = likeliestStart(*labels[b], first[static_cast<std::int64_t>(b)].data_ptr<float>());
    }
    std::vector<std::vector<std::size_t>> candidates;
    std::vector<const ProblemData*> rowProblems;
    std::vector<SquareTransform> rowViews;
    for (std::size_t b = 0; b < labels.size(); ++b) {
      std::vector<std::vector<std::size_t>> tours = equivalentTours(*problems[b], *labels[b], static_cast<int>(S), starts[b]);
      tours.resize(static_cast<std::size_t>(S), tours.front());  // fewer distinct ones: the first again
      for (auto& tour : tours) {
        candidates.push_back(std::move(tour));
        rowProblems.push_back(problems[b]);
        if (!views.empty()) rowViews.push_back(views[b]);
      }
    }
    if (S == 1) {
      chosen = std::move(candidates);
    } else {
      const InstanceBatch rows = makeBatch(rowProblems, actor->config(), device, rowViews);
      std::vector<const std::vector<std::size_t>*> tours;
      for (const auto& tour : candidates) tours.push_back(&tour);
      torch::Tensor iotdStep;
      const DecodeRecord record = tourRecord(rows, tours, &iotdStep);
      const Replay all = replay(actor, batch, encoding, record, S);
      const torch::Tensor best = (all.logProbability * iotdStep).sum(1).view({-1, S}).argmax(1).to(torch::kCPU);  // (B,)
      for (std::size_t b = 0; b < labels.size(); ++b)
        chosen.push_back(std::move(candidates[b * static_cast<std::size_t>(S) + static_cast<std::size_t>(best[static_cast<std::int64_t>(b)].item<std::int64_t>())]));
    }
  } else {
    for (const Label* label : labels) chosen.push_back(teacherReturnWeight ? tourWithReturns(*label) : label->tour);
  }
  std::vector<const std::vector<std::size_t>*> tours;
  for (const auto& tour : chosen) tours.push_back(&tour);
  torch::Tensor iotdStep;  // (B, T) 1 where the tour chose an IoTD, the return weight at a teacher's return
  const DecodeRecord record = tourRecord(batch, tours, &iotdStep, teacherReturnWeight.value_or(0.0));
  const Replay perStep = replay(actor, batch, encoding, record);
  // The tour's IoTD choices, and with the teacher's returns those too; otherwise the returns
  // are the state's, not learned.
  TourLikelihood out;
  out.teacher = (perStep.logProbability * iotdStep).sum(1);
  out.teacherSteps = iotdStep.sum().item<double>();
  if (!rollouts) return out;
  // The states the policy's own greedy decode visits, each labelled with the expert's choice.
  DecodeRecord own;
  {
    torch::NoGradGuard noGrad;
    own = openDecoding(actor, batch, encoding)->decode({.record = true}).record;
  }
  const auto [target, weight] = expertTargets(own, tours);
  const Replay expert = replay(actor, batch, encoding, own, 1, &target);
  out.rollout = (expert.logProbability * weight).sum(1);
  out.rolloutSteps = weight.sum().item<double>();
  return out;
}

}  // namespace autowpt::neural
