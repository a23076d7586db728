#include "neural/experiments/ExperimentReport.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "io/Csv.h"
#include "io/JsonFields.h"
#include "neural/experiments/PaperClaims.h"
#include "render/LineChart.h"
#include "stats/Statistics.h"
#include "system/InputError.h"

namespace autowpt::neural {

namespace {

constexpr const char* kHeaderBeforeSeeds = "experiment,cell,designer,attention,pooling,trainer,battery_mah,instance,seed,n,energy_j,uavs,distance_m,seconds";
constexpr const char* kHeader =
    "experiment,cell,designer,attention,pooling,trainer,battery_mah,instance,seed,training_seed,n,energy_j,uavs,distance_m,seconds";

const char* poolingName(Pooling p) { return p == Pooling::Mean ? "mean" : p == Pooling::Sum ? "sum" : "max"; }


/// One cell's rows of one condition, in instance order; with several training seeds, each
/// instance's figures are the means over the seeds, and seedMeans the mean energy of each seed.
struct Group {
  ExperimentCell cell;
  double battery = 0.0;
  std::vector<double> energies, uavs, seconds;
  std::vector<double> seedMeans;
};

/// The groups of `rows`, seeds averaged per instance.
std::map<std::pair<double, std::string>, Group> groupRows(const std::vector<ResultRow>& rows) {
  struct Sums {
    ExperimentCell cell;
    std::map<int, std::vector<const ResultRow*>> byInstance;
    std::map<std::uint64_t, std::vector<double>> bySeed;
  };
  std::map<std::pair<double, std::string>, Sums> sums;
  for (const ResultRow& r : rows) {
    Sums& s = sums[{r.batteryMah, r.cell.label}];
    s.cell = r.cell;
    s.byInstance[r.instance].push_back(&r);
    s.bySeed[r.trainingSeed].push_back(r.energyJ);
  }
  std::map<std::pair<double, std::string>, Group> groups;
  for (const auto& [key, s] : sums) {
    Group& g = groups[key];
    g.cell = s.cell;
    g.battery = key.first;
    for (const auto& [instance, members] : s.byInstance) {
      double e = 0.0, u = 0.0, t = 0.0;
      for (const ResultRow* r : members) e += r->energyJ, u += r->uavs, t += r->seconds;
      const double k = static_cast<double>(members.size());
      g.energies.push_back(e / k);
      g.uavs.push_back(u / k);
      g.seconds.push_back(t / k);
    }
    for (const auto& [seed, energies] : s.bySeed) g.seedMeans.push_back(stats::summarize(energies).mean);
  }
  return groups;
}

std::string conditionName(double battery) { return battery > 0 ? fmt::format("{:g} mAh", battery) : std::string("test set"); }

/// Whether a cell is the paper's method, ATOM + TENMA with msa and mean pooling (the reference of
/// every paired comparison).
bool isReference(const ExperimentCell& c) {
  return !c.classical && c.designer == Designer::Atom && c.attention == Attention::Msa && c.pooling == Pooling::Mean && c.trainer == "tenma";
}

}  // namespace

std::string writeResultRows(const std::vector<ResultRow>& rows, const std::string& experiment) {
  std::string out = std::string(kHeader) + "\n";
  for (const ResultRow& r : rows) {
    const ExperimentCell& c = r.cell;
    out += fmt::format("{},{},{},{},{},{},{:g},{},{},{},{},{:.3f},{},{:.3f},{:.4f}\n", experiment, c.label,
                       c.classical ? "" : designerName(c.designer), c.classical ? "" : attentionName(c.attention),
                       c.classical ? "" : poolingName(c.pooling), c.trainer, r.batteryMah, r.instance, r.seed, r.trainingSeed, r.n,
                       r.energyJ, r.uavs, r.distanceM, r.seconds);
  }
  return out;
}

std::vector<ResultRow> readResultRows(const std::string& csv, const std::string& source) {
  std::istringstream lines(csv);
  std::string line;
  if (!std::getline(lines, line) || (line != kHeader && line != kHeaderBeforeSeeds))
    throw InputError(source, "", "", "is not an experiment results file");
  const std::size_t fields = line == kHeader ? 15 : 14;
  const std::size_t shift = fields - 14;  // the fields after seed move one on with training_seed
  std::vector<ResultRow> rows;
  for (int number = 2; std::getline(lines, line); ++number) {
    const auto f = io::splitPlainCsv(line);
    if (f.size() != fields) throw InputError(source, fmt::format("line {}", number), "", fmt::format("does not have {} fields", fields));
    // Whole fields only ("1e99" is not seed 1), and values a run can have written.
    const auto whole = [&](const std::string& text, const char* field, std::uint64_t lo, std::uint64_t hi) {
      std::uint64_t value = 0;
      const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);  // digits only
      if (text.empty() || error != std::errc() || end != text.data() + text.size() || value < lo || value > hi)
        throw InputError(source, fmt::format("line {}: {}", number, field), text, fmt::format("must be a whole number from {} to {}", lo, hi));
      return value;
    };
    const auto real = [&](const std::string& text, const char* field, bool positive) {
      double value = 0.0;
      std::size_t used = 0;
      try {
        value = std::stod(text, &used);
      } catch (const std::logic_error&) {
        used = 0;
      }
      if (used != text.size() || text.empty() || !std::isfinite(value) || value < 0.0 || (positive && value == 0.0))
        throw InputError(source, fmt::format("line {}: {}", number, field), text,
                         positive ? "must be a finite number above 0" : "must be a finite number, 0 or more");
      return value;
    };
    try {
      ResultRow r;
      if (f[1].empty()) throw InputError(source, fmt::format("line {}: cell", number), "", "must name the cell");
      r.cell.label = f[1];
      r.cell.classical = f[2].empty();
      if (!r.cell.classical) {
        const ModelConfig config = readModelConfig(fmt::format(R"({{"designer": "{}", "attention": "{}", "pooling": "{}"}})", f[2], f[3], f[4]), source);
        r.cell.designer = config.designer;
        r.cell.attention = config.attention;
        r.cell.pooling = config.pooling;
      }
      r.cell.trainer = f[5];
      constexpr std::uint64_t kSeedMax = std::numeric_limits<std::uint64_t>::max();
      r.batteryMah = real(f[6], "battery_mah", false);
      r.instance = static_cast<int>(whole(f[7], "instance", 0, 100'000'000));
      r.seed = static_cast<std::uint64_t>(whole(f[8], "seed", 0, kSeedMax));
      if (shift) r.trainingSeed = static_cast<std::uint64_t>(whole(f[9], "training_seed", 0, kSeedMax));
      r.n = static_cast<int>(whole(f[9 + shift], "n", 1, 10'000'000));
      r.energyJ = real(f[10 + shift], "energy_j", true);
      r.uavs = static_cast<int>(whole(f[11 + shift], "uavs", 1, 10'000'000));
      r.distanceM = real(f[12 + shift], "distance_m", false);
      r.seconds = real(f[13 + shift], "seconds", false);
      rows.push_back(r);
    } catch (const std::logic_error&) {  // std::stod and friends
      throw InputError(source, fmt::format("line {}", number), line.substr(0, 80), "has a field that is not a number");
    }
  }
  return rows;
}

namespace {

using Groups = std::map<std::pair<double, std::string>, Group>;

/// What every part of the report reads: the groups, in the order the rows name them.
struct ReportContext {
  std::string experiment, budget, yardstick, described;
  std::vector<double> conditions;
  std::vector<std::string> labels;
  Groups groups;
  std::size_t seeds = 1;       ///< training seeds of the neural cells
  std::string referenceLabel;  ///< ATOM + TENMA's cell, empty when absent
  std::string bestCell;        ///< the neural cell of least mean energy over the conditions

  double mean(double c, const std::string& l) { return stats::summarize(groups[{c, l}].energies).mean; }
  std::string bold(const std::string& l, const std::string& text) const { return l == bestCell ? "**" + text + "**" : text; }
};

ReportContext reportContext(const std::string& experiment, const std::string& budget, const std::vector<ResultRow>& rows,
                            const std::string& yardstick, const std::string& described) {
  ReportContext r;
  r.experiment = experiment;
  r.budget = budget;
  r.yardstick = yardstick;
  r.described = described;
  r.groups = groupRows(rows);
  for (const ResultRow& row : rows) {
    if (std::find(r.conditions.begin(), r.conditions.end(), row.batteryMah) == r.conditions.end()) r.conditions.push_back(row.batteryMah);
    if (std::find(r.labels.begin(), r.labels.end(), row.cell.label) == r.labels.end()) r.labels.push_back(row.cell.label);
  }
  for (const auto& [key, g] : r.groups)
    if (!g.cell.classical) r.seeds = std::max(r.seeds, g.seedMeans.size());
  const auto reference = std::find_if(r.labels.begin(), r.labels.end(), [&](const std::string& l) { return isReference(r.groups[{r.conditions.front(), l}].cell); });
  r.referenceLabel = reference == r.labels.end() ? "" : *reference;
  double bestMean = INFINITY;
  for (const std::string& l : r.labels) {
    double sum = 0.0;
    bool neural = true;
    for (double c : r.conditions) {
      const Group& g = r.groups[{c, l}];
      neural = neural && !g.cell.classical;
      sum += stats::summarize(g.energies).mean;
    }
    if (neural && sum / r.conditions.size() < bestMean) bestMean = sum / r.conditions.size(), r.bestCell = l;
  }
  return r;
}

void writeIntroduction(std::ostringstream& md, io::OrderedJson& summary, const ReportContext& r) {
  summary["experiment"] = r.experiment;
  summary["budget"] = r.budget;
  summary["reference"] = r.referenceLabel;
  summary["yardstick"] = r.yardstick;
  summary["yardstick_command"] = r.described;
  summary["best_cell"] = r.bestCell;
  if (r.seeds > 1) summary["training_seeds"] = r.seeds;
  md << fmt::format("# Experiment `{}` ({} budget)\n\n", r.experiment, r.budget);
  if (r.seeds > 1)
    md << fmt::format("Every neural cell was trained {} times, with distinct training seeds. Its figure for an instance is the mean over "
                      "its seeds' plans, and every interval, gap and paired test below is over the instances of those means: a paired "
                      "t-test asks whether one recipe beats another on these instances, averaged over training runs. The interval of "
                      "the seeds' means (t with {} degrees of freedom) is beside it: a difference inside it may be the luck of one "
                      "training run.\n\n",
                      r.seeds, r.seeds - 1);
  md << fmt::format("Total energy per plan (J) on the test set; every plan passed the verifier. Bold: the best neural cell ({}). "
                    "Gap: the mean per-instance gap to `{}` (`{}`). Δ: the paired difference to `{}` (ATOM + TENMA) on the same "
                    "instances, with its 95 % interval (* where the interval excludes 0), and the share of instances on which the "
                    "cell is better.\n\n",
                    r.bestCell, r.yardstick, r.described, r.referenceLabel.empty() ? "none" : r.referenceLabel);
}

/// A designer × column table of mean energies, as the paper's Tables IV and VI.
void writeMeansGrid(std::ostringstream& md, ReportContext& r, const std::vector<std::string>& columns, const std::string& caption) {
  md << "| designer |";
  for (const std::string& c : columns) md << " " << c << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < columns.size(); ++k) md << "---|";
  md << "\n";
  const double c0 = r.conditions.front();
  for (const std::string d : {"pn", "gnn", "gpn", "atom"}) {
    md << "| " << d;
    for (const std::string& c : columns) {
      const std::string l = d + "-" + c;
      md << " | " << (r.groups.count({c0, l}) ? r.bold(l, fmt::format("{:.0f}", r.mean(c0, l))) : "–");
    }
    md << " |\n";
  }
  md << "\n(" << caption << ")\n\n";
}

/// The paper's table shape for this experiment.
void writePaperTable(std::ostringstream& md, ReportContext& r) {
  if (r.experiment == "attention") {
    md << "| attention | mean | sum | max |\n|---|---|---|---|\n";
    for (const std::string a : {"msa", "luong", "area"}) {
      md << "| " << a;
      for (const std::string p : {"mean", "sum", "max"}) {
        const std::string l = "atom-" + a + "-" + p;
        if (!r.groups.count({r.conditions.front(), l})) { md << " | –"; continue; }
        const auto s = stats::summarize(r.groups[{r.conditions.front(), l}].energies);
        md << " | " << r.bold(l, fmt::format("{:.0f} / {:.0f} / {:.0f}", s.min, s.mean, s.std));
      }
      md << " |\n";
    }
    md << "\n(Min. / Ave. / Std., as the paper's Table III.)\n\n";
  } else if (r.experiment == "trainers") {
    writeMeansGrid(md, r, {"reinforce", "ac", "a2c", "tenma"}, "Ave., as the paper's Table IV.");
  } else if (r.experiment == "field") {
    writeMeansGrid(md, r, {"luong", "area", "msa"}, "Ave., as the paper's Table VI.");
  }
  if (r.experiment == "battery" || r.experiment == "field") {
    const bool battery = r.experiment == "battery";
    md << "| cell |";
    for (double c : r.conditions) md << " " << (battery ? conditionName(c) : "Ave. (J)") << " |";
    md << (battery ? "" : " s per plan |") << "\n|---|";
    for (std::size_t k = 0; k < r.conditions.size() + (battery ? 0 : 1); ++k) md << "---|";
    md << "\n";
    for (const std::string& l : r.labels) {
      md << "| " << l;
      for (double c : r.conditions) md << " | " << r.bold(l, fmt::format("{:.0f}", r.mean(c, l)));
      if (!battery) md << fmt::format(" | {:.3f}", stats::summarize(r.groups[{r.conditions.front(), l}].seconds).mean);
      md << " |\n";
    }
    md << "\n";
  }
}

/// Every cell in full, per condition.
void writeCellTables(std::ostringstream& md, io::OrderedJson& summary, ReportContext& r) {
  const bool seeds = r.seeds > 1;
  for (double c : r.conditions) {
    if (r.conditions.size() > 1) md << "### " << conditionName(c) << "\n\n";
    md << "| cell | instances | Min. | Ave. | Std. | 95 % CI of Ave. |" << (seeds ? " seeds | 95 % CI between seeds |" : "")
       << " UAVs | s per plan | gap to yardstick | Δ vs reference (95 % CI) | better than reference |\n";
    md << "|---|---|---|---|---|---|" << (seeds ? "---|---|" : "") << "---|---|---|---|---|\n";
    const Group& yard = r.groups[{c, r.yardstick}];
    for (const std::string& l : r.labels) {
      const Group& g = r.groups[{c, l}];
      const auto s = stats::summarize(g.energies);
      double gap = 0.0;
      if (yard.energies.size() == g.energies.size())
        for (std::size_t i = 0; i < g.energies.size(); ++i) gap += (g.energies[i] / yard.energies[i] - 1.0) / g.energies.size();
      io::OrderedJson cellJson = {{"instances", s.count}, {"min_j", s.min}, {"mean_j", s.mean}, {"std_j", s.std}, {"ci95_j", s.ci95},
                                  {"mean_uavs", stats::summarize(g.uavs).mean}, {"mean_seconds", stats::summarize(g.seconds).mean},
                                  {"gap_to_yardstick", gap}};
      std::string versus = "–", wins = "–";
      if (!r.referenceLabel.empty() && l != r.referenceLabel && r.groups[{c, r.referenceLabel}].energies.size() == g.energies.size()) {
        const auto p = stats::pairedComparison(g.energies, r.groups[{c, r.referenceLabel}].energies);
        versus = fmt::format("{:+.0f} ± {:.0f}{}", p.meanDifference, p.ci95, p.significant() ? " *" : "");
        wins = fmt::format("{:.0f} %", 100.0 * p.winRate);
        cellJson["vs_reference"] = {{"mean_difference_j", p.meanDifference}, {"ci95_j", p.ci95}, {"win_rate", p.winRate},
                                    {"significant", p.significant()}};
      }
      std::string betweenSeeds;
      if (seeds) {
        const auto between = stats::summarize(g.seedMeans);
        betweenSeeds = g.cell.classical ? " – | – |" : fmt::format(" {} | ± {:.0f} |", g.seedMeans.size(), between.ci95);
        if (!g.cell.classical) {
          cellJson["seed_means_j"] = g.seedMeans;
          cellJson["between_seed_ci95_j"] = between.ci95;
        }
      }
      md << fmt::format("| {} | {} | {:.0f} | {} | {:.0f} | ± {:.0f} |{} {:.2f} | {:.3f} | {:+.2f} % | {} | {} |\n", l, s.count, s.min,
                        r.bold(l, fmt::format("{:.0f}", s.mean)), s.std, s.ci95, betweenSeeds, stats::summarize(g.uavs).mean,
                        stats::summarize(g.seconds).mean, 100.0 * gap, versus, wins);
      summary["cells"][l][conditionName(c)] = cellJson;
    }
    md << "\n";
  }
}

/// One pair of a claim's cells, compared at two levels: the paired test over the instances says
/// whether these trained models differ; Welch's test over the training seeds' means whether the
/// recipes do (only it can reproduce or contradict a claim about a method).
struct Comparison {
  std::size_t claim = 0;
  std::string a, b;  ///< names; a − b
  stats::Paired paired;
  double holm = 1.0;
  bool bySeeds = false;  ///< both cells have two or more training seeds
  stats::Welch seeds;
  double seedHolm = 1.0;
};

/// Every comparison the claims make, each level Holm-adjusted over its distinct tests.
struct ClaimTests {
  std::vector<Comparison> family;
  std::size_t tests = 0, seedTests = 0;  ///< distinct tests of each level
  bool seedLevel = false;                ///< some comparison has the seed level

  /// Whether name a is significantly below name b in claim k (after adjustment), over the
  /// instances or over the seeds.
  bool below(bool bySeeds, std::size_t k, const std::string& a, const std::string& b) const {
    for (const Comparison& c : family) {
      if (c.claim != k || (bySeeds ? !c.bySeeds || c.seedHolm >= 0.05 : c.holm >= 0.05)) continue;
      const double difference = bySeeds ? c.seeds.meanDifference : c.paired.meanDifference;
      if (c.a == a && c.b == b) return difference < 0.0;
      if (c.a == b && c.b == a) return difference > 0.0;
    }
    return false;
  }
};

/// Whether every cell `claim` names ran (a run of some cells, --cells, tests only those claims).
bool allRan(const PaperClaim& claim, const Groups& groups) {
  return std::all_of(claim.cells.begin(), claim.cells.end(), [&](const auto& cell) { return groups.count({claim.condition, cell.second}) > 0; });
}

/// The family: every pair of present cells within each claim whose cells all ran. A best-of
/// claim's verdict rests on the claimed best against each other cell, but its stated order needs
/// every neighbour tested too ("tenma ≈ reinforce" must be a test, not a pair nobody compared).
/// A pair two claims both name (ATOM against GNN, in "best designer" and in the designers'
/// order) is one test: it enters each Holm family once, and both claims read it.
ClaimTests testClaims(const std::vector<PaperClaim>& claims, Groups& groups) {
  ClaimTests out;
  std::map<std::tuple<double, std::string, std::string>, std::pair<std::size_t, std::size_t>> testOf;  // (condition, label, label)
  std::vector<double> raw, rawSeeds;
  std::vector<std::pair<std::size_t, std::size_t>> testIndex;  // per comparison: (raw, rawSeeds) index
  for (std::size_t k = 0; k < claims.size(); ++k) {
    const PaperClaim& claim = claims[k];
    if (!allRan(claim, groups)) continue;  // not tested: its pairs are no part of the family
    for (std::size_t i = 0; i < claim.cells.size(); ++i)
      for (std::size_t j = i + 1; j < claim.cells.size(); ++j) {
        const auto& [na, la] = claim.cells[i];
        const auto& [nb, lb] = claim.cells[j];
        const Group &ga = groups[{claim.condition, la}], &gb = groups[{claim.condition, lb}];
        if (ga.energies.size() != gb.energies.size()) continue;
        Comparison c;
        c.claim = k;
        c.a = na;
        c.b = nb;
        c.paired = stats::pairedComparison(ga.energies, gb.energies);
        c.bySeeds = ga.seedMeans.size() >= 2 && gb.seedMeans.size() >= 2;
        if (c.bySeeds) c.seeds = stats::welchComparison(ga.seedMeans, gb.seedMeans);
        const auto [at, fresh] = testOf.emplace(std::make_tuple(claim.condition, std::min(la, lb), std::max(la, lb)),
                                                std::make_pair(raw.size(), rawSeeds.size()));
        if (fresh) {
          raw.push_back(c.paired.pValue);
          if (c.bySeeds) rawSeeds.push_back(c.seeds.pValue);
        }
        testIndex.push_back(at->second);
        out.family.push_back(c);
      }
  }
  // Holm over the distinct tests of each level, then every comparison takes its test's value.
  const std::vector<double> adjusted = stats::holmAdjusted(raw), adjustedSeeds = stats::holmAdjusted(rawSeeds);
  for (std::size_t i = 0; i < out.family.size(); ++i) {
    out.family[i].holm = adjusted[testIndex[i].first];
    if (out.family[i].bySeeds) out.family[i].seedHolm = adjustedSeeds[testIndex[i].second];
  }
  out.tests = raw.size();
  out.seedTests = rawSeeds.size();
  out.seedLevel = std::any_of(out.family.begin(), out.family.end(), [](const Comparison& c) { return c.bySeeds; });
  return out;
}

/// Claim k's verdict at one level: for an order, stats::orderVerdict; for a best-of, reproduced
/// when the first is below every other, contradicted when another is below it.
std::string claimVerdict(const PaperClaim& claim, std::size_t k, const std::vector<std::string>& claimed, const ClaimTests& tests, bool bySeeds) {
  const auto better = [&](const std::string& a, const std::string& b) { return tests.below(bySeeds, k, a, b); };
  if (!claim.bestOf) return stats::orderVerdict(claimed, better);
  std::string v = "reproduced";
  for (std::size_t i = 1; i < claimed.size(); ++i) {
    if (better(claimed[i], claimed.front())) v = "contradicted";
    else if (v != "contradicted" && !better(claimed.front(), claimed[i])) v = "not resolved";
  }
  return v;
}

/// What summary.json says of the claims.
struct ClaimSummary {
  io::OrderedJson verdicts, orders, sources;
  bool allReproduced = false;
};

/// Each claim's line: our order, the verdict at each level, the paper's words.
ClaimSummary writeVerdicts(std::ostringstream& md, const std::vector<PaperClaim>& claims, const ClaimTests& tests, ReportContext& r) {
  ClaimSummary out;
  auto& [verdicts, orders, sources, allReproduced] = out;
  allReproduced = !claims.empty();
  for (std::size_t k = 0; k < claims.size(); ++k) {
    const PaperClaim& claim = claims[k];
    std::vector<stats::RankedName> present;
    std::vector<std::string> claimed, missing;
    for (const auto& [name, label] : claim.cells)
      if (r.groups.count({claim.condition, label})) {
        present.push_back({name, r.mean(claim.condition, label)});
        claimed.push_back(name);
      } else {
        missing.push_back(label);
      }
    // A run of some cells (--cells) tests a claim only when every cell it names ran: an order
    // or a "best of" over fewer cells is not the paper's claim.
    if (!missing.empty()) {
      allReproduced = false;
      verdicts[claim.key] = "not tested";
      md << fmt::format("- {}: not tested (not run: {}).\n", claim.text, fmt::join(missing, ", "));
      sources[claim.key] = {{"source", claim.source}, {"quote", claim.quote}, {"not_run", missing}};
      continue;
    }
    const auto differ = [&](const std::string& a, const std::string& b) { return tests.below(false, k, a, b) || tests.below(false, k, b, a); };
    const std::string models = claimVerdict(claim, k, claimed, tests, false);
    // With training seeds only the seed level decides; the instance level alone speaks of
    // these models (one seed: the instance level is all there is, and the line says so).
    const std::string recipes = tests.seedLevel ? claimVerdict(claim, k, claimed, tests, true) : "";
    std::string verdict = tests.seedLevel ? recipes : models;
    if (tests.seedLevel && recipes == "not resolved" && models != "not resolved") verdict = "not resolved (models differ, recipes not shown to)";
    const std::string order = stats::supportedOrder(present, differ);
    allReproduced = allReproduced && verdict == "reproduced";
    verdicts[claim.key] = verdict;
    orders[claim.key] = order;
    const std::string levels =
        tests.seedLevel ? fmt::format(" (these models: {}; over the seeds: {})", models, recipes) : " (one training seed: these models)";
    md << fmt::format("- {}: ours is {} — {}{}. The paper: {}{}.\n", claim.text, order, verdict, levels, claim.source,
                      claim.quote.empty() ? std::string(" (its text does not say it)") : ": “" + claim.quote + "”");
    sources[claim.key] = {{"source", claim.source}, {"quote", claim.quote}, {"models", models}, {"seeds", recipes}};
  }
  return out;
}

/// The comparisons behind the verdicts, one row each (a pair two claims name under each claim).
void writeComparisons(std::ostringstream& md, const std::vector<PaperClaim>& claims, const ClaimTests& tests) {
  if (tests.family.empty()) return;
  md << fmt::format("\nThe comparisons behind them ({}; paired t-tests over the instances, Holm-adjusted over the {} distinct tests{}):\n\n",
                    "a − b", tests.tests,
                    tests.seedLevel ? fmt::format("; Welch's t-tests over the training seeds' means, Holm-adjusted over the {} distinct tests", tests.seedTests) : "");
  if (tests.seedLevel) {
    md << "| claim | a | b | a − b (J) | p | Holm p | seeds: a − b (J) | Welch p | Holm p |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const Comparison& c : tests.family)
      md << fmt::format("| {} | {} | {} | {:+.0f} | {:.3g} | {:.3g} | {} |\n", claims[c.claim].key, c.a, c.b, c.paired.meanDifference, c.paired.pValue,
                        c.holm, c.bySeeds ? fmt::format("{:+.0f} | {:.3g} | {:.3g}", c.seeds.meanDifference, c.seeds.pValue, c.seedHolm) : "– | – | –");
  } else {
    md << "| claim | a | b | a − b (J) | p | Holm p |\n|---|---|---|---|---|---|\n";
    for (const Comparison& c : tests.family)
      md << fmt::format("| {} | {} | {} | {:+.0f} | {:.3g} | {:.3g} |\n", claims[c.claim].key, c.a, c.b, c.paired.meanDifference, c.paired.pValue,
                        c.holm);
  }
}

}  // namespace

ExperimentReport buildReport(const std::string& experiment, const std::string& budget, const std::vector<ResultRow>& rows,
                             const std::string& yardstick, const std::string& described) {
  ReportContext r = reportContext(experiment, budget, rows, yardstick, described);
  std::ostringstream md;
  io::OrderedJson summary;
  writeIntroduction(md, summary, r);
  writePaperTable(md, r);
  writeCellTables(md, summary, r);
  // The paper's claims, where this experiment can test them (paper-claims.json). Each claim's
  // cells are compared pairwise; an order is stated only where neighbours differ after Holm's
  // adjustment (" ≈ " a tie), and each claim is reproduced, contradicted or not resolved.
  const std::vector<PaperClaim> claims = paperClaims(experiment, r.conditions, &conditionName);
  const ClaimTests tests = testClaims(claims, r.groups);
  const ClaimSummary verdicts = writeVerdicts(md, claims, tests, r);
  writeComparisons(md, claims, tests);
  if (experiment == "attention" || experiment == "field") {
    const std::string paperBest = experiment == "attention" ? "atom-msa-mean" : "atom-msa";
    // A blank line first: a line right under a table would be read as one more row of it.
    md << fmt::format("{}The paper's best cell, {}: ours (by mean) is {}.\n", tests.family.empty() ? "" : "\n", paperBest, r.bestCell);
    summary["claims"]["best_cell"] = r.bestCell;
  }
  summary["claims"]["orders"] = verdicts.orders;
  summary["claims"]["verdicts"] = verdicts.verdicts;
  summary["claims"]["sources"] = verdicts.sources;
  summary["claims"]["all_reproduced"] = verdicts.allReproduced;
  ExperimentReport out;
  out.bestCell = r.bestCell;
  out.table = md.str();
  out.summary = io::dumpReadable(summary) + "\n";
  return out;
}

void renderBatteryChart(const std::vector<ResultRow>& rows, const std::string& yardstick, const std::string& described,
                        const std::string& path) {
  // Per cell and battery the mean per-instance gap to the yardstick (seed-averaged, as in the
  // tables), so that every designer's curve is read against the same reference.
  std::vector<std::string> order;
  for (const ResultRow& r : rows)
    if (r.cell.label != yardstick && std::find(order.begin(), order.end(), r.cell.label) == order.end()) order.push_back(r.cell.label);
  const auto groups = groupRows(rows);
  std::vector<render::Series> all;
  for (const std::string& label : order) {
    render::Series series{label, {}, {}, {}};
    for (const auto& [key, group] : groups) {
      if (key.second != label) continue;
      const auto yard = groups.find({key.first, yardstick});
      if (yard == groups.end() || yard->second.energies.size() != group.energies.size()) continue;
      std::vector<double> gaps;
      for (std::size_t i = 0; i < group.energies.size(); ++i) gaps.push_back(100.0 * (group.energies[i] / yard->second.energies[i] - 1.0));
      const auto s = stats::summarize(gaps);
      series.x.push_back(key.first);
      series.y.push_back(s.mean);
      series.error.push_back(s.ci95);
    }
    if (!series.x.empty()) all.push_back(series);
  }
  // A cell far above every other (an untrained pointer network) would squash the rest into a
  // band: it is left out of the drawing and its range said under the title.
  render::LineChart chart{"gap to the yardstick against the UAV battery", "battery (mAh)",
                          "mean gap to " + yardstick + " (%), 95 % interval", {}, {}, {}, "", 0.0, 0.0};
  std::vector<std::string> outside;
  for (const render::Series& series : all) {
    double othersMax = -INFINITY;
    for (const render::Series& other : all)
      if (&other != &series) othersMax = std::max(othersMax, *std::max_element(other.y.begin(), other.y.end()));
    const auto [lo, hi] = std::minmax_element(series.y.begin(), series.y.end());
    if (all.size() > 2 && *lo > 2.0 * std::max(othersMax, 1.0))
      outside.push_back(fmt::format("{} {:+.0f} … {:+.0f} %", series.name, *lo, *hi));
    else
      chart.series.push_back(series);
  }
  chart.note = fmt::format("yardstick: {}; bars: 95 % interval over the test instances", described);
  if (!outside.empty()) chart.note += fmt::format("; not drawn, far above: {}", fmt::join(outside, ", "));
  render::renderLineChart(chart, path.substr(0, path.size() - 4) + "-gap.png");

  // The paper's own panel: each cell's mean energy against the battery, the yardstick among them.
  render::LineChart energy{"energy cost against the UAV battery", "battery (mAh)", "mean total energy per plan (J), 95 % interval", {}, {},
                           {}, "", 0.0, 0.0};
  // The gap panel's cells, then the yardstick itself.
  std::vector<std::string> drawn;
  for (const render::Series& s : chart.series) drawn.push_back(s.name);
  drawn.push_back(yardstick);
  for (const std::string& label : drawn) {
    render::Series series{label, {}, {}, {}};
    for (const auto& [key, group] : groups)
      if (key.second == label) {
        const auto s = stats::summarize(group.energies);
        series.x.push_back(key.first);
        series.y.push_back(s.mean);
        series.error.push_back(s.ci95);
      }
    if (!series.x.empty()) energy.series.push_back(series);
  }
  energy.note = fmt::format("an instance's energy: its seeds' plans' mean; bars: 95 % interval over the test instances{}",
                            outside.empty() ? "" : fmt::format("; not drawn, far above: {}", fmt::join(outside, ", ")));
  render::renderLineChart(energy, path);
}

}  // namespace autowpt::neural
