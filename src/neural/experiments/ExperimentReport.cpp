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

ExperimentReport buildReport(const std::string& experiment, const std::string& budget, const std::vector<ResultRow>& rows,
                             const std::string& yardstick, const std::string& described) {
  // Groups in the order the rows name them: conditions, then cells.
  std::vector<double> conditions;
  std::vector<std::string> labels;
  for (const ResultRow& r : rows) {
    if (std::find(conditions.begin(), conditions.end(), r.batteryMah) == conditions.end()) conditions.push_back(r.batteryMah);
    if (std::find(labels.begin(), labels.end(), r.cell.label) == labels.end()) labels.push_back(r.cell.label);
  }
  std::map<std::pair<double, std::string>, Group> groups = groupRows(rows);
  std::size_t seeds = 1;
  for (const auto& [key, g] : groups)
    if (!g.cell.classical) seeds = std::max(seeds, g.seedMeans.size());
  const auto reference = std::find_if(labels.begin(), labels.end(), [&](const std::string& l) { return isReference(groups[{conditions.front(), l}].cell); });
  const std::string referenceLabel = reference == labels.end() ? "" : *reference;

  // The best neural cell: least mean energy averaged over the conditions.
  ExperimentReport out;
  double bestMean = INFINITY;
  for (const std::string& l : labels) {
    double sum = 0.0;
    bool neural = true;
    for (double c : conditions) {
      const Group& g = groups[{c, l}];
      neural = neural && !g.cell.classical;
      sum += stats::summarize(g.energies).mean;
    }
    if (neural && sum / conditions.size() < bestMean) bestMean = sum / conditions.size(), out.bestCell = l;
  }

  std::ostringstream md;
  io::OrderedJson summary;
  summary["experiment"] = experiment;
  summary["budget"] = budget;
  summary["reference"] = referenceLabel;
  summary["yardstick"] = yardstick;
  summary["yardstick_command"] = described;
  summary["best_cell"] = out.bestCell;
  if (seeds > 1) summary["training_seeds"] = seeds;
  md << fmt::format("# Experiment `{}` ({} budget)\n\n", experiment, budget);
  if (seeds > 1)
    md << fmt::format("Every neural cell was trained {} times, with distinct training seeds. Its figure for an instance is the mean over "
                      "its seeds' plans, and every interval, gap and paired test below is over the instances of those means: a paired "
                      "t-test asks whether one recipe beats another on these instances, averaged over training runs. The interval of "
                      "the seeds' means (t with {} degrees of freedom) is beside it: a difference inside it may be the luck of one "
                      "training run.\n\n",
                      seeds, seeds - 1);
  md << fmt::format("Total energy per plan (J) on the test set; every plan passed the verifier. Bold: the best neural cell ({}). "
                    "Gap: the mean per-instance gap to `{}` (`{}`). Δ: the paired difference to `{}` (ATOM + TENMA) on the same "
                    "instances, with its 95 % interval (* where the interval excludes 0), and the share of instances on which the "
                    "cell is better.\n\n",
                    out.bestCell, yardstick, described, referenceLabel.empty() ? "none" : referenceLabel);

  // The paper's table shape.
  auto mean = [&](double c, const std::string& l) { return stats::summarize(groups[{c, l}].energies).mean; };
  auto bold = [&](const std::string& l, const std::string& text) { return l == out.bestCell ? "**" + text + "**" : text; };
  if (experiment == "attention") {
    md << "| attention | mean | sum | max |\n|---|---|---|---|\n";
    for (const std::string a : {"msa", "luong", "area"}) {
      md << "| " << a;
      for (const std::string p : {"mean", "sum", "max"}) {
        const std::string l = "atom-" + a + "-" + p;
        if (!groups.count({conditions.front(), l})) { md << " | –"; continue; }
        const auto s = stats::summarize(groups[{conditions.front(), l}].energies);
        md << " | " << bold(l, fmt::format("{:.0f} / {:.0f} / {:.0f}", s.min, s.mean, s.std));
      }
      md << " |\n";
    }
    md << "\n(Min. / Ave. / Std., as the paper's Table III.)\n\n";
  } else if (experiment == "trainers") {
    md << "| designer | reinforce | ac | a2c | tenma |\n|---|---|---|---|---|\n";
    for (const std::string d : {"pn", "gnn", "gpn", "atom"}) {
      md << "| " << d;
      for (const std::string t : {"reinforce", "ac", "a2c", "tenma"}) {
        const std::string l = d + "-" + t;
        md << " | " << (groups.count({conditions.front(), l}) ? bold(l, fmt::format("{:.0f}", mean(conditions.front(), l))) : "–");
      }
      md << " |\n";
    }
    md << "\n(Ave., as the paper's Table IV.)\n\n";
  } else if (experiment == "field") {
    md << "| designer | luong | area | msa |\n|---|---|---|---|\n";
    for (const std::string d : {"pn", "gnn", "gpn", "atom"}) {
      md << "| " << d;
      for (const std::string a : {"luong", "area", "msa"}) {
        const std::string l = d + "-" + a;
        md << " | " << (groups.count({conditions.front(), l}) ? bold(l, fmt::format("{:.0f}", mean(conditions.front(), l))) : "–");
      }
      md << " |\n";
    }
    md << "\n(Ave., as the paper's Table VI.)\n\n";
  }
  if (experiment == "battery" || experiment == "field") {
    const bool battery = experiment == "battery";
    md << "| cell |";
    for (double c : conditions) md << " " << (battery ? conditionName(c) : "Ave. (J)") << " |";
    md << (battery ? "" : " s per plan |") << "\n|---|";
    for (std::size_t k = 0; k < conditions.size() + (battery ? 0 : 1); ++k) md << "---|";
    md << "\n";
    for (const std::string& l : labels) {
      md << "| " << l;
      for (double c : conditions) md << " | " << bold(l, fmt::format("{:.0f}", mean(c, l)));
      if (!battery) md << fmt::format(" | {:.3f}", stats::summarize(groups[{conditions.front(), l}].seconds).mean);
      md << " |\n";
    }
    md << "\n";
  }

  // Every cell in full, per condition.
  for (double c : conditions) {
    if (conditions.size() > 1) md << "### " << conditionName(c) << "\n\n";
    md << "| cell | instances | Min. | Ave. | Std. | 95 % CI of Ave. |" << (seeds > 1 ? " seeds | 95 % CI between seeds |" : "")
       << " UAVs | s per plan | gap to yardstick | Δ vs reference (95 % CI) | better than reference |\n";
    md << "|---|---|---|---|---|---|" << (seeds > 1 ? "---|---|" : "") << "---|---|---|---|---|\n";
    const Group& yard = groups[{c, yardstick}];
    for (const std::string& l : labels) {
      const Group& g = groups[{c, l}];
      const auto s = stats::summarize(g.energies);
      double gap = 0.0;
      if (yard.energies.size() == g.energies.size())
        for (std::size_t i = 0; i < g.energies.size(); ++i) gap += (g.energies[i] / yard.energies[i] - 1.0) / g.energies.size();
      io::OrderedJson cellJson = {{"instances", s.count}, {"min_j", s.min}, {"mean_j", s.mean}, {"std_j", s.std}, {"ci95_j", s.ci95},
                                  {"mean_uavs", stats::summarize(g.uavs).mean}, {"mean_seconds", stats::summarize(g.seconds).mean},
                                  {"gap_to_yardstick", gap}};
      std::string versus = "–", wins = "–";
      if (!referenceLabel.empty() && l != referenceLabel && groups[{c, referenceLabel}].energies.size() == g.energies.size()) {
        const auto p = stats::pairedComparison(g.energies, groups[{c, referenceLabel}].energies);
        versus = fmt::format("{:+.0f} ± {:.0f}{}", p.meanDifference, p.ci95, p.significant() ? " *" : "");
        wins = fmt::format("{:.0f} %", 100.0 * p.winRate);
        cellJson["vs_reference"] = {{"mean_difference_j", p.meanDifference}, {"ci95_j", p.ci95}, {"win_rate", p.winRate},
                                    {"significant", p.significant()}};
      }
      std::string betweenSeeds;
      if (seeds > 1) {
        const auto between = stats::summarize(g.seedMeans);
        betweenSeeds = g.cell.classical ? " – | – |" : fmt::format(" {} | ± {:.0f} |", g.seedMeans.size(), between.ci95);
        if (!g.cell.classical) {
          cellJson["seed_means_j"] = g.seedMeans;
          cellJson["between_seed_ci95_j"] = between.ci95;
        }
      }
      md << fmt::format("| {} | {} | {:.0f} | {} | {:.0f} | ± {:.0f} |{} {:.2f} | {:.3f} | {:+.2f} % | {} | {} |\n", l, s.count, s.min,
                        bold(l, fmt::format("{:.0f}", s.mean)), s.std, s.ci95, betweenSeeds, stats::summarize(g.uavs).mean,
                        stats::summarize(g.seconds).mean, 100.0 * gap, versus, wins);
      summary["cells"][l][conditionName(c)] = cellJson;
    }
    md << "\n";
  }

  // The paper's claims, where this experiment can test them. Each claim's cells are compared
  // pairwise (paired t-test over the instances); the table's whole family of comparisons is
  // Holm-adjusted; an order is stated only where neighbours differ after adjustment (" ≈ " a
  // tie), and each claim is reproduced, contradicted or not resolved at this budget.
  struct Claim {
    std::string text;                                          ///< the paper's claim, as the table states it
    std::string key;                                           ///< its entry in summary.json
    double condition = 0.0;
    std::vector<std::pair<std::string, std::string>> cells;    ///< (name, cell label), the claimed order
    bool bestOf = false;                                       ///< the first is claimed best of all, not an order
    std::string source;                                        ///< where the paper makes it (section, table or figure)
    std::string quote;                                         ///< the paper's own words, where its text says it
  };
  // The paper's words behind each claim (the paper, §IV "Results and Discussion").
  const std::string attentionQuote =
      "the proposed ATOM model, which incorporates a multi-head self-attention layer with mean graph pooling in its graph encoder, "
      "consistently exhibits the lowest energy consumption across all scenarios";
  const std::string batteryQuote =
      "GNN gets the highest energy cost, followed by PN, GPN, and AUTO. It is clear that the AUTO framework achieves the lowest "
      "energy cost among all neural network-based methods";
  const std::string fieldQuote = "in this field case, the ATOM model can generate the best UAV trajectories";
  const std::string poolingQuote =
      "mean pooling, compared to max pooling, preserves more information of IoTDs and is more sensitive to features of IoTDs than sum "
      "pooling, making it more suitable for our ATOM model";
  const std::string trainersQuote = "the energy cost of the AUTO framework (ATOM+TENMA) is the lowest";
  const std::string tenmaQuote = "The TENMA in the training process achieves the highest reward by minimizing the variance of the reward";
  std::vector<Claim> claims;
  auto designers = [](const std::string& suffix) {
    return std::vector<std::pair<std::string, std::string>>{{"atom", "atom" + suffix}, {"gpn", "gpn" + suffix}, {"pn", "pn" + suffix}, {"gnn", "gnn" + suffix}};
  };
  if (experiment == "attention") {
    // §IV-B's own claims: MSA with mean pooling is the lowest of all nine, and mean pooling
    // suits MSA better than max and sum; then Table III's order msa < area < luong under every
    // pooling, which its text does not state.
    std::vector<std::pair<std::string, std::string>> all = {{"msa-mean", "atom-msa-mean"}};
    for (const std::string a : {"msa", "area", "luong"})
      for (const std::string pooling : {"mean", "sum", "max"})
        if (a != "msa" || pooling != "mean") all.emplace_back(a + "-" + pooling, "atom-" + a + "-" + pooling);
    claims.push_back({"The paper's best cell MSA with mean pooling, lowest of all nine", "msa-mean-best", conditions.front(), all, true,
                      "§IV-B (and Table III)", attentionQuote});
    claims.push_back({"The paper's pooling for MSA: mean below max and sum", "mean-pooling", conditions.front(),
                      {{"mean", "atom-msa-mean"}, {"max", "atom-msa-max"}, {"sum", "atom-msa-sum"}}, true, "§IV-B", poolingQuote});
    for (const std::string pooling : {"mean", "sum", "max"})
      claims.push_back({fmt::format("The paper's attention order MSA < Area < Luong with {} pooling", pooling), pooling, conditions.front(),
                        {{"msa", "atom-msa-" + pooling}, {"area", "atom-area-" + pooling}, {"luong", "atom-luong-" + pooling}}, false,
                        "Table III (its Ave. column: MSA < Area < Luong under every pooling)", ""});
  } else if (experiment == "battery") {
    // The battery figure: AUTO < GPN < PN < GNN at every battery.
    for (double c : conditions)
      claims.push_back({fmt::format("The paper's ordering ATOM < GPN < PN < GNN at {}", conditionName(c)), conditionName(c), c, designers(""),
                        false, "§IV-C and its figure “Energy cost with different battery capacities of UAVs”", batteryQuote});
  } else if (experiment == "field") {
    // §IV-D: ATOM gives the best trajectories; Table VI: ATOM < GPN < PN < GNN under every
    // attention, MSA < Area < Luong for every designer (its text states neither order).
    for (const std::string a : {"msa", "luong", "area"})
      claims.push_back({fmt::format("The paper's best designer ATOM with {}", a), "best-designer-" + a, conditions.front(), designers("-" + a),
                        true, "§IV-D and Table VI", fieldQuote});
    for (const std::string a : {"msa", "luong", "area"})
      claims.push_back({fmt::format("The paper's ordering ATOM < GPN < PN < GNN with {}", a), "designers-" + a, conditions.front(), designers("-" + a),
                        false, "Table VI (every column: ATOM < GPN < PN < GNN)", ""});
    for (const std::string d : {"pn", "gnn", "gpn", "atom"})
      claims.push_back({fmt::format("The paper's attention order MSA < Area < Luong for {}", d), "attention-" + d, conditions.front(),
                        {{"msa", d + "-msa"}, {"area", d + "-area"}, {"luong", d + "-luong"}}, false,
                        "Table VI (§IV-D; every row: MSA < Area < Luong)", ""});
  } else if (experiment == "trainers") {
    // Table IV: ATOM < GPN < PN < GNN with TENMA; the best trainer is TENMA for ATOM and A2C for
    // PN, GNN and GPN.
    claims.push_back({"The paper's best framework ATOM + TENMA, lowest of the four designers with TENMA", "designers-best", conditions.front(),
                      designers("-tenma"), true, "§IV-C and Table IV", trainersQuote});
    claims.push_back({"The paper's ordering ATOM < GPN < PN < GNN (with TENMA)", "designers", conditions.front(), designers("-tenma"), false,
                      "Table IV (its TENMA column: ATOM < GPN < PN < GNN)", ""});
    for (const std::string d : {"atom", "pn", "gnn", "gpn"}) {
      const std::string best = d == "atom" ? "tenma" : "a2c";
      std::vector<std::pair<std::string, std::string>> cells = {{best, d + "-" + best}};
      for (const std::string t : {"reinforce", "ac", "a2c", "tenma"})
        if (t != best) cells.emplace_back(t, d + "-" + t);
      claims.push_back({fmt::format("The paper's best trainer for {}: {}", d, best == "tenma" ? "TENMA" : "A2C"), "best-trainer-" + d,
                        conditions.front(), cells, true, fmt::format("Table IV (§IV-C; the least of its {} row)", d == "atom" ? "ATOM" : d == "pn" ? "PN" : d == "gnn" ? "GNN" : "GPN"),
                        d == "atom" ? tenmaQuote : ""});
    }
  }
  // The family: every pair of present cells within each claim. A best-of claim's verdict rests on
  // the claimed best against each other cell, but its stated order needs every neighbour tested
  // too ("tenma ≈ reinforce" must be a test, not a pair nobody compared).
  // Two levels: the paired test over the instances says whether these trained models differ;
  // Welch's test over the training seeds' means says whether the recipes do (only it can
  // reproduce or contradict a claim about a method). Each level is its own Holm family.
  struct Comparison {
    std::size_t claim = 0;
    std::string a, b;  ///< names; a − b
    stats::Paired paired;
    double holm = 1.0;
    bool bySeeds = false;  ///< both cells have two or more training seeds
    stats::Welch seeds;
    double seedHolm = 1.0;
  };
  std::vector<Comparison> family;
  // A pair of cells two claims both name (e.g. ATOM against GNN, in "best designer" and in the
  // designers' order) is one test: it enters each Holm family once, and both claims read it.
  // Per distinct test its raw p-values (each level) and, per comparison, where its test's are.
  std::map<std::tuple<double, std::string, std::string>, std::pair<std::size_t, std::size_t>> testOf;  // (condition, label, label)
  std::vector<double> raw, rawSeeds;
  std::vector<std::pair<std::size_t, std::size_t>> testIndex;  // per comparison: (raw, rawSeeds) index
  const auto allRan = [&](const Claim& claim) {
    return std::all_of(claim.cells.begin(), claim.cells.end(), [&](const auto& cell) { return groups.count({claim.condition, cell.second}) > 0; });
  };
  for (std::size_t k = 0; k < claims.size(); ++k) {
    const Claim& claim = claims[k];
    if (!allRan(claim)) continue;  // not tested: its pairs are no part of the family
    for (std::size_t i = 0; i < claim.cells.size(); ++i)
      for (std::size_t j = i + 1; j < claim.cells.size(); ++j) {
        const auto& [na, la] = claim.cells[i];
        const auto& [nb, lb] = claim.cells[j];
        const auto& ea = groups[{claim.condition, la}].energies;
        const auto& eb = groups[{claim.condition, lb}].energies;
        if (ea.size() != eb.size()) continue;
        Comparison c;
        c.claim = k;
        c.a = na;
        c.b = nb;
        c.paired = stats::pairedComparison(ea, eb);
        const auto& sa = groups[{claim.condition, la}].seedMeans;
        const auto& sb = groups[{claim.condition, lb}].seedMeans;
        c.bySeeds = sa.size() >= 2 && sb.size() >= 2;
        if (c.bySeeds) c.seeds = stats::welchComparison(sa, sb);
        const auto [at, fresh] = testOf.emplace(std::make_tuple(claim.condition, std::min(la, lb), std::max(la, lb)),
                                                std::make_pair(raw.size(), rawSeeds.size()));
        if (fresh) {
          raw.push_back(c.paired.pValue);
          if (c.bySeeds) rawSeeds.push_back(c.seeds.pValue);
        }
        testIndex.push_back(at->second);
        family.push_back(c);
      }
  }
  // Holm over the distinct tests of each level, then every comparison takes its test's value.
  const std::vector<double> adjusted = stats::holmAdjusted(raw), adjustedSeeds = stats::holmAdjusted(rawSeeds);
  for (std::size_t i = 0; i < family.size(); ++i) {
    family[i].holm = adjusted[testIndex[i].first];
    if (family[i].bySeeds) family[i].seedHolm = adjustedSeeds[testIndex[i].second];
  }
  const bool seedLevel = std::any_of(family.begin(), family.end(), [](const Comparison& c) { return c.bySeeds; });
  // Whether name a is significantly below name b in claim k (after adjustment), over the
  // instances or over the seeds.
  auto belowAt = [&](bool bySeeds, std::size_t k, const std::string& a, const std::string& b) {
    for (const Comparison& c : family) {
      if (c.claim != k || (bySeeds ? !c.bySeeds || c.seedHolm >= 0.05 : c.holm >= 0.05)) continue;
      const double difference = bySeeds ? c.seeds.meanDifference : c.paired.meanDifference;
      if (c.a == a && c.b == b) return difference < 0.0;
      if (c.a == b && c.b == a) return difference > 0.0;
    }
    return false;
  };
  auto below = [&](std::size_t k, const std::string& a, const std::string& b) { return belowAt(false, k, a, b); };
  io::OrderedJson verdicts, orders, sources;
  bool allReproduced = !claims.empty();
  for (std::size_t k = 0; k < claims.size(); ++k) {
    const Claim& claim = claims[k];
    std::vector<stats::RankedName> present;
    std::vector<std::string> claimed, missing;
    for (const auto& [name, label] : claim.cells)
      if (groups.count({claim.condition, label})) {
        present.push_back({name, mean(claim.condition, label)});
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
    const auto differ = [&](const std::string& a, const std::string& b) { return below(k, a, b) || below(k, b, a); };
    const auto verdictAt = [&](bool bySeeds) {
      const auto better = [&](const std::string& a, const std::string& b) { return belowAt(bySeeds, k, a, b); };
      if (!claim.bestOf) return stats::orderVerdict(claimed, better);
      std::string v = "reproduced";
      for (std::size_t i = 1; i < claimed.size(); ++i) {
        if (better(claimed[i], claimed.front())) v = "contradicted";
        else if (v != "contradicted" && !better(claimed.front(), claimed[i])) v = "not resolved";
      }
      return v;
    };
    const std::string models = verdictAt(false);
    // With training seeds only the seed level decides; the instance level alone speaks of
    // these models (one seed: the instance level is all there is, and the line says so).
    const std::string recipes = seedLevel ? verdictAt(true) : "";
    std::string verdict = seedLevel ? recipes : models;
    if (seedLevel && recipes == "not resolved" && models != "not resolved") verdict = "not resolved (models differ, recipes not shown to)";
    const std::string order = stats::supportedOrder(present, differ);
    allReproduced = allReproduced && verdict == "reproduced";
    verdicts[claim.key] = verdict;
    orders[claim.key] = order;
    const std::string levels = seedLevel ? fmt::format(" (these models: {}; over the seeds: {})", models, recipes) : " (one training seed: these models)";
    md << fmt::format("- {}: ours is {} — {}{}. The paper: {}{}.\n", claim.text, order, verdict, levels, claim.source,
                      claim.quote.empty() ? std::string(" (its text does not say it)") : ": “" + claim.quote + "”");
    sources[claim.key] = {{"source", claim.source}, {"quote", claim.quote}, {"models", models}, {"seeds", recipes}};
  }
  if (!family.empty()) {
    // A pair two claims name is one test, listed under each claim.
    md << fmt::format("\nThe comparisons behind them ({}; paired t-tests over the instances, Holm-adjusted over the {} distinct tests{}):\n\n",
                      "a − b", raw.size(),
                      seedLevel ? fmt::format("; Welch's t-tests over the training seeds' means, Holm-adjusted over the {} distinct tests", rawSeeds.size()) : "");
    if (seedLevel) {
      md << "| claim | a | b | a − b (J) | p | Holm p | seeds: a − b (J) | Welch p | Holm p |\n|---|---|---|---|---|---|---|---|---|\n";
      for (const Comparison& c : family)
        md << fmt::format("| {} | {} | {} | {:+.0f} | {:.3g} | {:.3g} | {} |\n", claims[c.claim].key, c.a, c.b, c.paired.meanDifference, c.paired.pValue,
                          c.holm, c.bySeeds ? fmt::format("{:+.0f} | {:.3g} | {:.3g}", c.seeds.meanDifference, c.seeds.pValue, c.seedHolm) : "– | – | –");
    } else {
      md << "| claim | a | b | a − b (J) | p | Holm p |\n|---|---|---|---|---|---|\n";
      for (const Comparison& c : family)
        md << fmt::format("| {} | {} | {} | {:+.0f} | {:.3g} | {:.3g} |\n", claims[c.claim].key, c.a, c.b, c.paired.meanDifference, c.paired.pValue,
                          c.holm);
    }
  }
  if (experiment == "attention" || experiment == "field") {
    const std::string paperBest = experiment == "attention" ? "atom-msa-mean" : "atom-msa";
    // A blank line first: a line right under a table would be read as one more row of it.
    md << fmt::format("{}The paper's best cell, {}: ours (by mean) is {}.\n", family.empty() ? "" : "\n", paperBest, out.bestCell);
    summary["claims"]["best_cell"] = out.bestCell;
  }
  summary["claims"]["orders"] = orders;
  summary["claims"]["verdicts"] = verdicts;
  summary["claims"]["sources"] = sources;
  summary["claims"]["all_reproduced"] = allReproduced;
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
