// The experiments at smoke budget, and their statistics against a hand computation.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "io/FileText.h"
#include "neural/experiments/Experiment.h"
#include "neural/experiments/ExperimentReport.h"
#include "neural/experiments/PaperClaims.h"
#include "system/InputError.h"

namespace autowpt::neural {
namespace {

namespace fs = std::filesystem;

int lineCount(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

TEST(Experiment, EveryExperimentRunsEndToEndAtSmokeBudgetAndWritesEveryOutput) {
  const fs::path root = fs::temp_directory_path() / ("autowpt-experiment-" + std::to_string(::getpid()));
  fs::remove_all(root);
  // cells per experiment × conditions; 3 classical rows; 4 test instances each.
  const std::vector<std::tuple<std::string, int, int>> experiments = {{"attention", 9, 1}, {"trainers", 16, 1}, {"battery", 4, 6}, {"field", 12, 1}};
  for (const auto& [name, cells, conditions] : experiments) {
    ExperimentOptions options;
    options.experiment = name;
    options.outDir = (root / name).string();
    options.budget = "smoke";
    options.threads = 1;
    std::ostringstream progress;
    runExperiment(options, progress);
    const std::string results = io::readTextFile(options.outDir + "/results.csv");
    EXPECT_EQ(lineCount(results), 1 + (cells + 3) * conditions * 4) << name;
    // What made it: the commit (this test runs from a git checkout), the versions, the seeds.
    const nlohmann::json provenance = nlohmann::json::parse(io::readTextFile(options.outDir + "/provenance.json"));
    ASSERT_EQ(provenance.size(), 1u) << name;
    const std::string commit = provenance[0]["commit"].get<std::string>();
    EXPECT_TRUE(commit.size() == 40 || commit.rfind("unknown", 0) == 0) << commit;  // "unknown" only where git is missing
    EXPECT_TRUE(provenance[0]["dirty"].is_boolean());
    EXPECT_FALSE(provenance[0]["libtorch"].get<std::string>().empty());
    EXPECT_NE(provenance[0]["compiler"].get<std::string>().find("g++"), std::string::npos);
    EXPECT_EQ(provenance[0]["seeds"]["test_first"], 800000);
    EXPECT_EQ(results.substr(0, results.find('\n')),
              "experiment,cell,designer,attention,pooling,trainer,battery_mah,instance,seed,training_seed,n,energy_j,uavs,"
              "distance_m,seconds");
    const auto rows = readResultRows(results, "results.csv");
    for (const ResultRow& r : rows) EXPECT_GT(r.energyJ, 0.0) << name << " " << r.cell.label;
    const std::string table = io::readTextFile(options.outDir + "/table.md");
    EXPECT_NE(table.find("| cell | instances | Min. | Ave. | Std. | 95 % CI of Ave."), std::string::npos) << name;
    const nlohmann::json summary = nlohmann::json::parse(io::readTextFile(options.outDir + "/summary.json"));
    EXPECT_EQ(summary["experiment"], name);
    EXPECT_EQ(summary["cells"].size(), static_cast<std::size_t>(cells + 3)) << name;
    EXPECT_FALSE(summary["best_cell"].get<std::string>().empty());
    for (const auto& [label, cell] : summary["cells"].items()) {
      if (label != "nearest" && label != "savings" && label != "savings+improve") {
        EXPECT_TRUE(fs::exists(options.outDir + "/cells/" + label + "/training.png")) << name << " " << label;
        // The trainer's own curve, titled with the trainer alone, is not left beside it.
        EXPECT_FALSE(fs::exists(options.outDir + "/cells/" + label + "/validation.png")) << name << " " << label;
      }
    }
    EXPECT_EQ(fs::exists(options.outDir + "/battery.png"), name == "battery");
    EXPECT_EQ(fs::exists(options.outDir + "/battery-gap.png"), name == "battery");
    EXPECT_EQ(fs::exists(options.outDir + "/field-map.png"), name == "field");
    if (name == "trainers") {
      EXPECT_NE(table.find("The paper's ordering ATOM < GPN < PN < GNN"), std::string::npos);
    }
    if (name == "attention") {
      // A finished experiment is not started over, and --resume with another budget is refused.
      EXPECT_THROW(runExperiment(options, progress), InputError);
      ExperimentOptions other = options;
      other.resume = true;
      other.budget = "cpu";
      EXPECT_THROW(runExperiment(other, progress), InputError);
    }
  }
  // The yardstick does not move: savings + local search (a fixed count of iterations) plans the
  // same test instances to the same figures in every experiment on them.
  auto yardstick = [&](const std::string& experiment) {
    std::vector<std::pair<std::uint64_t, double>> out;
    for (const ResultRow& r : readResultRows(io::readTextFile((root / experiment / "results.csv").string()), "results.csv"))
      if (r.cell.label == "savings+improve") out.emplace_back(r.seed, r.energyJ);
    return out;
  };
  ASSERT_EQ(yardstick("attention").size(), 4u);
  EXPECT_EQ(yardstick("attention"), yardstick("trainers"));
  // render redraws the tables and the battery plot from results.csv alone, byte for byte.
  for (const std::string name : {"trainers", "battery"}) {
    const fs::path dir = root / name;
    const std::string table = io::readTextFile((dir / "table.md").string()), summary = io::readTextFile((dir / "summary.json").string());
    fs::remove(dir / "table.md");
    fs::remove(dir / "summary.json");
    fs::remove(dir / "battery.png");
    fs::remove(dir / "battery-gap.png");
    fs::remove_all(dir / "cells");  // no model and no cell is needed
    ExperimentOptions render;
    render.experiment = "render";
    render.outDir = dir.string();
    std::ostringstream progress;
    runExperiment(render, progress);
    EXPECT_EQ(io::readTextFile((dir / "table.md").string()), table) << name;
    EXPECT_EQ(io::readTextFile((dir / "summary.json").string()), summary) << name;
    EXPECT_EQ(fs::exists(dir / "battery.png"), name == "battery");
    EXPECT_EQ(fs::exists(dir / "battery-gap.png"), name == "battery");
  }
  fs::remove_all(root);
}

TEST(Experiment, ATwoSeedSmokeExperimentReportsTwoSeedsPerCell) {
  const fs::path root = fs::temp_directory_path() / ("autowpt-seeds-" + std::to_string(::getpid()));
  fs::remove_all(root);
  ExperimentOptions options;
  options.experiment = "attention";
  options.outDir = (root / "attention").string();
  options.budget = "smoke";
  options.threads = 1;
  options.seeds = 2;
  std::ostringstream progress;
  runExperiment(options, progress);
  // 9 cells × 2 seeds and 3 classical rows, 4 test instances each.
  const auto rows = readResultRows(io::readTextFile(options.outDir + "/results.csv"), "results.csv");
  ASSERT_EQ(rows.size(), (9u * 2 + 3) * 4);
  std::map<std::string, std::set<std::uint64_t>> seeds;
  for (const ResultRow& r : rows) seeds[r.cell.label].insert(r.trainingSeed);
  const std::set<std::uint64_t> classical = {0}, trained = {15, 16};
  for (const auto& [label, s] : seeds)
    EXPECT_EQ(s, (label == "nearest" || label == "savings" || label == "savings+improve") ? classical : trained) << label;
  EXPECT_TRUE(fs::exists(options.outDir + "/cells/atom-msa-mean/seed-16/best.pt"));
  const nlohmann::json summary = nlohmann::json::parse(io::readTextFile(options.outDir + "/summary.json"));
  EXPECT_EQ(summary["training_seeds"], 2);
  const nlohmann::json& cell = summary["cells"]["atom-msa-mean"]["test set"];
  ASSERT_EQ(cell["seed_means_j"].size(), 2u);
  // The cell's mean is the mean of its seeds' means (every seed plans the same instances).
  EXPECT_NEAR(cell["mean_j"].get<double>(), (cell["seed_means_j"][0].get<double>() + cell["seed_means_j"][1].get<double>()) / 2, 1e-6);
  const std::string table = io::readTextFile(options.outDir + "/table.md");
  EXPECT_NE(table.find("| seeds | 95 % CI between seeds |"), std::string::npos);
  EXPECT_NE(table.find("trained 2 times"), std::string::npos);
  const nlohmann::json provenance = nlohmann::json::parse(io::readTextFile(options.outDir + "/provenance.json"));
  EXPECT_EQ(provenance[0]["seeds"]["training"], nlohmann::json::array({15, 16}));
  // --resume of the finished folder changes nothing; with another seed count it is refused.
  options.resume = true;
  runExperiment(options, progress);
  EXPECT_EQ(nlohmann::json::parse(io::readTextFile(options.outDir + "/provenance.json")).size(), 1u);
  options.seeds = 3;
  EXPECT_THROW(runExperiment(options, progress), InputError);
  fs::remove_all(root);
}

TEST(Experiment, RenderReproducesTheCommittedTablesFromTheirResults) {
  // results/NAME/table.md and summary.json are what `experiment render` makes of the folder's
  // results.csv and experiment.json, byte for byte (no model, no cell folder needed).
  const fs::path root = fs::temp_directory_path() / ("autowpt-render-" + std::to_string(::getpid()));
  for (const std::string name : {"attention", "trainers", "battery", "field", "trainers-long", "attention-long"}) {
    const fs::path committed = fs::path(AUTOWPT_SOURCE_DIR) / "results" / name, dir = root / name;
    fs::create_directories(dir);
    for (const char* file : {"experiment.json", "results.csv"}) fs::copy_file(committed / file, dir / file);
    ExperimentOptions render;
    render.experiment = "render";
    render.outDir = dir.string();
    std::ostringstream progress;
    runExperiment(render, progress);
    EXPECT_EQ(io::readTextFile((dir / "table.md").string()), io::readTextFile((committed / "table.md").string())) << name;
    EXPECT_EQ(io::readTextFile((dir / "summary.json").string()), io::readTextFile((committed / "summary.json").string())) << name;
  }
  fs::remove_all(root);
}

TEST(Experiment, RenderRefusesResultsThatAreNotTheExperimentsGridOrHoldImpossibleValues) {
  // A results.csv that lost rows, gained some, repeats one or holds a value no run writes is
  // refused with one line naming the file (and the line), never drawn as 0 J cells.
  const fs::path root = fs::temp_directory_path() / ("autowpt-render-bad-" + std::to_string(::getpid()));
  const fs::path committed = fs::path(AUTOWPT_SOURCE_DIR) / "results" / "attention";
  const std::string original = io::readTextFile((committed / "results.csv").string());
  std::vector<std::string> lines;
  for (std::istringstream in(original); std::getline(in, lines.emplace_back());) {}
  lines.pop_back();
  ASSERT_GT(lines.size(), 100u);
  const auto withLines = [&](std::vector<std::string> edited) {
    std::string text;
    for (const std::string& l : edited) text += l + "\n";
    return text;
  };
  // Line 3 (nearest, instance 1) as fields, to damage one at a time.
  const auto fieldsOf = [](const std::string& line) {
    std::vector<std::string> f;
    std::string field;
    for (std::istringstream in(line); std::getline(in, field, ',');) f.push_back(field);
    return f;
  };
  const auto joined = [](const std::vector<std::string>& f) {
    std::string line;
    for (std::size_t k = 0; k < f.size(); ++k) line += (k ? "," : "") + f[k];
    return line;
  };
  const std::vector<std::string> third = fieldsOf(lines[2]);
  const auto withField = [&](std::size_t index, const std::string& value) {
    std::vector<std::string> f = third, edited = lines;
    f[index] = value;
    edited[2] = joined(f);
    return withLines(edited);
  };
  std::vector<std::string> lost = lines, extra = lines, repeated = lines;
  lost.erase(lost.begin() + 40, lost.begin() + 45);
  std::vector<std::string> unknown = third;
  unknown[1] = "atom-msa-median";
  extra.push_back(joined(unknown));
  repeated.push_back(lines[2]);
  const std::vector<std::pair<std::string, std::string>> damaged = {
      {"lost rows", withLines(lost)},
      {"a cell experiment.json lacks", withLines(extra)},
      {"a repeated row", withLines(repeated)},
      {"header only", lines[0] + "\n"},
      {"nan energy", withField(11, "nan")},
      {"negative energy", withField(11, "-84455.9")},
      {"zero energy", withField(11, "0")},
      {"0 UAVs", withField(12, "0")},
      {"seed 1e99", withField(8, "1e99")},
      {"a seed that is not the instance's", withField(8, "800007")},
  };
  for (const auto& [what, text] : damaged) {
    const fs::path dir = root / "x";
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::copy_file(committed / "experiment.json", dir / "experiment.json");
    io::writeTextFile((dir / "results.csv").string(), text);
    ExperimentOptions render;
    render.experiment = "render";
    render.outDir = dir.string();
    std::ostringstream progress;
    try {
      runExperiment(render, progress);
      ADD_FAILURE() << what << ": rendered";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("results.csv"), std::string::npos) << what << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << what << ": " << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "table.md")) << what;
  }
  fs::remove_all(root);
}

TEST(Experiment, TheTablesStatisticsMatchAHandComputation) {
  // Two cells, three instances: atom (the reference) 100, 110, 120 J; pn 90, 115, 125 J; the
  // yardstick 80, 100, 100 J.
  const std::string csv =
      "experiment,cell,designer,attention,pooling,trainer,battery_mah,instance,seed,n,energy_j,uavs,distance_m,seconds\n"
      "t,savings+improve,,,,,0,0,1,10,80,1,1,0.1\nt,savings+improve,,,,,0,1,2,10,100,1,1,0.1\nt,savings+improve,,,,,0,2,3,10,100,1,1,0.1\n"
      "t,atom-tenma,atom,msa,mean,tenma,0,0,1,10,100,1,1,0.2\nt,atom-tenma,atom,msa,mean,tenma,0,1,2,10,110,2,1,0.2\n"
      "t,atom-tenma,atom,msa,mean,tenma,0,2,3,10,120,1,1,0.2\n"
      "t,pn-tenma,pn,additive,mean,tenma,0,0,1,10,90,1,1,0.3\nt,pn-tenma,pn,additive,mean,tenma,0,1,2,10,115,1,1,0.3\n"
      "t,pn-tenma,pn,additive,mean,tenma,0,2,3,10,125,1,1,0.3\n";
  const auto rows = readResultRows(csv, "tiny.csv");
  ASSERT_EQ(rows.size(), 9u);
  const ExperimentReport report = buildReport("trainers", "smoke", rows, "savings+improve", "savings --improve 10");
  const nlohmann::json s = nlohmann::json::parse(report.summary);
  const auto& atom = s["cells"]["atom-tenma"]["test set"];
  EXPECT_DOUBLE_EQ(atom["mean_j"].get<double>(), 110.0);
  EXPECT_DOUBLE_EQ(atom["std_j"].get<double>(), 10.0);  // sample std of 100, 110, 120
  EXPECT_NEAR(atom["ci95_j"].get<double>(), 4.302652729911275 * 10.0 / std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(atom["gap_to_yardstick"].get<double>(), (100.0 / 80 + 110.0 / 100 + 120.0 / 100) / 3 - 1.0, 1e-12);
  EXPECT_NEAR(atom["mean_uavs"].get<double>(), 4.0 / 3.0, 1e-12);
  // pn − atom: −10, +5, +5 → mean 0, sample std √75, better on one instance of three.
  const auto& versus = s["cells"]["pn-tenma"]["test set"]["vs_reference"];
  EXPECT_NEAR(versus["mean_difference_j"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(versus["ci95_j"].get<double>(), 4.302652729911275 * std::sqrt(75.0) / std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(versus["win_rate"].get<double>(), 1.0 / 3.0, 1e-12);
  EXPECT_FALSE(versus["significant"].get<bool>());
  EXPECT_EQ(s["reference"], "atom-tenma");
  EXPECT_EQ(s["best_cell"], "atom-tenma");  // 110 < 110 is false: the first of equal means wins
  EXPECT_NE(report.table.find("| **110** |"), std::string::npos) << report.table;
  EXPECT_THROW(readResultRows("cell,energy\n", "bad.csv"), InputError);
}

TEST(Experiment, TheFieldTableHasThePapersShapeAndSaysWhichClaimsTheDataSupports) {
  // Six instances per cell, each cell its base energy + 3 J per instance + a small jitter, so
  // that differences of 1 J are consistent and significant after Holm. With msa the designers
  // follow the paper (atom < gpn < pn < gnn); with luong and area gnn is best. Every designer
  // has msa < area < luong except pn, whose msa and area plans are identical: a tie.
  const std::map<std::string, double> energies = {
      {"atom-msa", 10}, {"atom-area", 11}, {"atom-luong", 12}, {"gpn-msa", 20}, {"gpn-area", 21}, {"gpn-luong", 22},
      {"pn-msa", 30}, {"pn-area", 30}, {"pn-luong", 32}, {"gnn-msa", 40}, {"gnn-area", 5}, {"gnn-luong", 6}};
  std::string csv = "experiment,cell,designer,attention,pooling,trainer,battery_mah,instance,seed,n,energy_j,uavs,distance_m,seconds\n";
  for (int i = 0; i < 6; ++i) csv += fmt::format("field,savings+improve,,,,,0,{},{},10,{},1,1,0.1\n", i, i + 1, 4 + 3 * i);
  int k = 0;
  for (const auto& [label, energy] : energies) {
    const std::string designer = label.substr(0, label.find('-')), attention = label.substr(label.find('-') + 1);
    ++k;
    for (int i = 0; i < 6; ++i) {
      const double jitter = label.rfind("pn-", 0) == 0 && label != "pn-luong" ? 0.0 : 0.01 * ((k * 7 + i * 3) % 5);
      csv += fmt::format("field,{},{},{},mean,tenma,0,{},{},10,{},1,1,0.1\n", label, designer, attention, i, i + 1, energy + 3 * i + jitter);
    }
  }
  const ExperimentReport report = buildReport("field", "smoke", readResultRows(csv, "tiny.csv"), "savings+improve", "savings --improve-iterations 20");
  EXPECT_NE(report.table.find("| designer | luong | area | msa |"), std::string::npos) << report.table;
  const nlohmann::json claims = nlohmann::json::parse(report.summary)["claims"];
  EXPECT_EQ(claims["orders"]["designers-msa"], "atom < gpn < pn < gnn");
  EXPECT_EQ(claims["verdicts"]["designers-msa"], "reproduced");
  EXPECT_EQ(claims["orders"]["designers-luong"], "gnn < atom < gpn < pn");
  EXPECT_EQ(claims["verdicts"]["designers-luong"], "contradicted");
  EXPECT_EQ(claims["orders"]["attention-atom"], "msa < area < luong");
  EXPECT_EQ(claims["verdicts"]["attention-atom"], "reproduced");
  EXPECT_EQ(claims["orders"]["attention-pn"], "msa ≈ area < luong");  // identical plans: a tie, not an order
  EXPECT_EQ(claims["verdicts"]["attention-pn"], "not resolved");
  EXPECT_FALSE(claims["all_reproduced"].get<bool>());
  EXPECT_EQ(claims["best_cell"], "gnn-area");
  EXPECT_NE(report.table.find("The paper's ordering ATOM < GPN < PN < GNN with msa: ours is atom < gpn < pn < gnn — reproduced (one "
                              "training seed: these models)."),
            std::string::npos) << report.table;
  // Each quote belongs to the claim whose cells it names: "ATOM … the best trajectories" to the
  // best-designer claims, none to the orders of the others, which the text never states.
  for (const std::string a : {"msa", "luong", "area"}) {
    EXPECT_NE(claims["sources"]["best-designer-" + a]["quote"].get<std::string>().find("ATOM model can generate the best"), std::string::npos);
    EXPECT_EQ(claims["sources"]["designers-" + a]["quote"], "");
  }
  EXPECT_EQ(claims["verdicts"]["best-designer-msa"], "reproduced");
  EXPECT_EQ(claims["verdicts"]["best-designer-luong"], "contradicted");
  EXPECT_NE(report.table.find("| attention-pn | msa | area | +0 | 1 | 1 |"), std::string::npos) << report.table;
  // A pair two claims name is one test: each best-designer claim and its designers' order name
  // the same six pairs, so the family holds 3 × 6 + 4 × 3 = 30 distinct tests (48 rows), and the
  // shared rows read the same figures under both claims.
  EXPECT_NE(report.table.find("Holm-adjusted over the 30 distinct tests"), std::string::npos) << report.table;
  const auto rowAfterKey = [&](const std::string& start) {
    const std::size_t at = report.table.find(start);
    return at == std::string::npos ? std::string("missing ") + start
                                   : report.table.substr(at + start.find(" | "), report.table.find('\n', at) - at - start.find(" | "));
  };
  EXPECT_EQ(rowAfterKey("| best-designer-msa | atom | gpn |"), rowAfterKey("| designers-msa | atom | gpn |"));

  // One instance per cell: no comparison can be significant, so nothing is ordered or resolved.
  std::string single = "experiment,cell,designer,attention,pooling,trainer,battery_mah,instance,seed,n,energy_j,uavs,distance_m,seconds\n"
                       "field,savings+improve,,,,,0,0,1,10,8,1,1,0.1\n";
  for (const auto& [label, energy] : energies) {
    const std::string designer = label.substr(0, label.find('-')), attention = label.substr(label.find('-') + 1);
    single += fmt::format("field,{},{},{},mean,tenma,0,0,1,10,{},1,1,0.1\n", label, designer, attention, energy);
  }
  const nlohmann::json one = nlohmann::json::parse(buildReport("field", "smoke", readResultRows(single, "one.csv"), "savings+improve", "")
                                                       .summary)["claims"];
  EXPECT_EQ(one["orders"]["designers-msa"], "atom ≈ gpn ≈ pn ≈ gnn");
  EXPECT_EQ(one["verdicts"]["designers-msa"], "not resolved");
}

TEST(Experiment, OnlyTheSeedLevelReproducesOrContradictsAClaimAboutAMethod) {
  // Three training seeds a cell, 20 instances. atom is below gnn by 2 J on every instance (the
  // instance level sees it), but when the seeds' means interleave the recipes are not shown to
  // differ; when they separate clearly, the seed level decides.
  const auto report = [](double spread) {
    std::string csv = "experiment,cell,designer,attention,pooling,trainer,battery_mah,instance,seed,training_seed,n,energy_j,uavs,distance_m,seconds\n";
    for (int i = 0; i < 20; ++i) csv += fmt::format("trainers,savings+improve,,,,,0,{},{},0,10,{},1,1,0.1\n", i, i + 1, 100 + i);
    const std::map<std::string, double> cells = {{"atom-tenma", 100}, {"gpn-tenma", 104}, {"pn-tenma", 106}, {"gnn-tenma", 102}};
    for (const auto& [label, base] : cells)
      for (int seed = 0; seed < 3; ++seed)
        for (int i = 0; i < 20; ++i) {
          const std::string designer = label.substr(0, label.find('-'));
          // The seeds' offsets: spread × (−1, 0, +1), the same for every cell, with a small jitter.
          const double energy = base + 3 * i + spread * (seed - 1) + 0.01 * ((seed * 7 + i * 3 + static_cast<int>(base)) % 5);
          csv += fmt::format("trainers,{},{},msa,mean,tenma,0,{},{},{},10,{},1,1,0.1\n", label, designer, i, i + 1, 15 + seed, energy);
        }
    return nlohmann::json::parse(buildReport("trainers", "cpu", readResultRows(csv, "t.csv"), "savings+improve", "").summary)["claims"];
  };
  const nlohmann::json interleaved = report(10.0), separate = report(0.05);
  EXPECT_EQ(interleaved["sources"]["designers-best"]["models"], "reproduced");
  EXPECT_EQ(interleaved["sources"]["designers-best"]["seeds"], "not resolved");
  EXPECT_EQ(interleaved["verdicts"]["designers-best"], "not resolved (models differ, recipes not shown to)");
  EXPECT_EQ(interleaved["verdicts"]["designers"], "not resolved (models differ, recipes not shown to)");
  EXPECT_EQ(separate["verdicts"]["designers-best"], "reproduced");
  EXPECT_EQ(separate["verdicts"]["designers"], "contradicted");  // gnn is second, not last
  EXPECT_NE(separate["sources"]["designers-best"]["quote"].get<std::string>().find("ATOM+TENMA) is the lowest"), std::string::npos);
  EXPECT_EQ(separate["sources"]["designers"]["quote"], "");
}

TEST(Experiment, ABestTrainerClaimOrdersOnlyWhatItsTestsSupport) {
  // Table IV's best-trainer claims: TENMA for ATOM, A2C for the others. For gnn the trainers are
  // tenma 10 < reinforce 11 < a2c 12 = ac 12 J (+ 3 J per instance, a small jitter): A2C is beaten,
  // and the order between tenma and reinforce, neither of them the claimed best, must be a test's
  // (it was once printed "≈" without any test behind it), while the a2c / ac tie stays a tie.
  std::string csv = "experiment,cell,designer,attention,pooling,trainer,battery_mah,instance,seed,n,energy_j,uavs,distance_m,seconds\n";
  for (int i = 0; i < 6; ++i) csv += fmt::format("trainers,savings+improve,,,,,0,{},{},10,{},1,1,0.1\n", i, i + 1, 4 + 3 * i);
  const std::map<std::string, double> energies = {{"atom-tenma", 1}, {"atom-reinforce", 2}, {"atom-ac", 3}, {"atom-a2c", 4},
                                                  {"gnn-tenma", 10}, {"gnn-reinforce", 11}, {"gnn-ac", 12}, {"gnn-a2c", 12}};
  int k = 0;
  for (const auto& [label, energy] : energies) {
    const std::string designer = label.substr(0, label.find('-')), trainer = label.substr(label.find('-') + 1);
    ++k;
    for (int i = 0; i < 6; ++i) {
      const double jitter = label == "gnn-ac" || label == "gnn-a2c" ? 0.0 : 0.01 * ((k * 7 + i * 3) % 5);
      csv += fmt::format("trainers,{},{},msa,mean,{},0,{},{},10,{},1,1,0.1\n", label, designer, trainer, i, i + 1, energy + 3 * i + jitter);
    }
  }
  const nlohmann::json claims =
      nlohmann::json::parse(buildReport("trainers", "smoke", readResultRows(csv, "tiny.csv"), "savings+improve", "").summary)["claims"];
  EXPECT_EQ(claims["orders"]["best-trainer-gnn"], "tenma < reinforce < a2c ≈ ac");
  EXPECT_EQ(claims["verdicts"]["best-trainer-gnn"], "contradicted");
  EXPECT_EQ(claims["orders"]["best-trainer-atom"], "tenma < reinforce < ac < a2c");
  EXPECT_EQ(claims["verdicts"]["best-trainer-atom"], "reproduced");
}

TEST(PaperClaims, TheClaimsFileNamesOnlyCellsOfItsExperimentsAndEveryQuoteItCites) {
  const nlohmann::ordered_json file = nlohmann::ordered_json::parse(paperClaimsText());
  const std::vector<std::string> names = experimentNames();
  for (const auto& [experiment, entries] : file.at("experiments").items()) {
    EXPECT_NE(std::find(names.begin(), names.end(), experiment), names.end()) << experiment;
    for (const auto& entry : entries) {
      if (entry.contains("quote")) {
        EXPECT_TRUE(file.at("quotes").contains(entry.at("quote").get<std::string>())) << entry.at("key");
      }
    }
  }
  const auto name = [](double mah) { return fmt::format("{:g} mAh", mah); };
  for (const std::string& experiment : names) {
    const std::vector<std::string> labels = experimentCellLabels(experiment);
    const std::vector<PaperClaim> claims = paperClaims(experiment, {1000.0, 2500.0}, +name);
    EXPECT_FALSE(claims.empty()) << experiment;
    std::set<std::pair<double, std::string>> keys;
    for (const PaperClaim& claim : claims) {
      EXPECT_TRUE(keys.insert({claim.condition, claim.key}).second) << experiment << ": " << claim.key << " twice";
      EXPECT_GE(claim.cells.size(), 2u) << claim.key;
      EXPECT_FALSE(claim.text.empty() || claim.source.empty()) << claim.key;
      for (const auto& [shown, label] : claim.cells) {
        EXPECT_NE(std::find(labels.begin(), labels.end(), label), labels.end()) << experiment << ": " << claim.key << " names " << label;
      }
    }
  }
  // A claim made at every battery is one claim per condition, named by it; the others are made at the first.
  const std::vector<PaperClaim> battery = paperClaims("battery", {1000.0, 2500.0}, +name);
  ASSERT_EQ(battery.size(), 2u);
  EXPECT_EQ(battery[1].key, "2500 mAh");
  EXPECT_EQ(battery[1].condition, 2500.0);
  EXPECT_EQ(battery[1].text, "The paper's ordering ATOM < GPN < PN < GNN at 2500 mAh");
  for (const PaperClaim& claim : paperClaims("trainers", {1000.0, 2500.0}, +name)) EXPECT_EQ(claim.condition, 1000.0) << claim.key;
  EXPECT_TRUE(paperClaims("no-such-experiment", {0.0}, +name).empty());
}

}  // namespace
}  // namespace autowpt::neural
