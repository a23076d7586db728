// generate → plan → verify through the executable, with the figures recomputed here from the
// files alone (coordinates, the paper preset's flight power and its hover energy per MB).

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "cli/RunCli.h"

namespace autowpt::testing {
namespace {

using nlohmann::json;

// Paper preset: flight 75 W at 10 m/s; hover energy is linear in data, and docs/system-model.md gives
// 39.951433 J for 0.85 MB, i.e. 47.0016859 J per MB.
constexpr double kFlightJPerM = 7.5;
constexpr double kHoverJPerMb = 39.951433 / 0.85;

/// Total energy of a plan file, recomputed from the scenario file's coordinates and data.
double recomputeTotalEnergy(const json& scenario, const json& plan) {
  std::map<std::string, std::pair<double, double>> xy;
  std::map<std::string, double> data;
  for (const auto& d : scenario["iotds"]) {
    xy[d["id"]] = {d["x_m"], d["y_m"]};
    data[d["id"]] = d["data_mb"];
  }
  const std::pair<double, double> depot{scenario["depot"]["x_m"], scenario["depot"]["y_m"]};
  double total = 0.0;
  for (const auto& route : plan["routes"]) {
    auto at = depot;
    for (const auto& id : route["iotds"]) {
      const auto next = xy.at(id);
      total += kFlightJPerM * std::hypot(next.first - at.first, next.second - at.second);
      total += kHoverJPerMb * data.at(id);
      at = next;
    }
    total += kFlightJPerM * std::hypot(depot.first - at.first, depot.second - at.second);
  }
  return total;
}

TEST(EndToEnd, GeneratePlanVerifyAgreesWithAnIndependentRecomputation) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json"), planFile = dir.file("p.json"), mapFile = dir.file("m.svg");
  ASSERT_EQ(runCli({"generate", "--preset", "paper", "--n", "200", "--seed", "17", "-o", scenarioFile}).exitCode, 0);
  const CliResult plan = runCli({"plan", scenarioFile, "--solver", "nearest", "-o", planFile, "--map", mapFile});
  ASSERT_EQ(plan.exitCode, 0) << plan.err;
  EXPECT_NE(plan.out.find("nearest: "), std::string::npos);
  const CliResult verify = runCli({"verify", scenarioFile, planFile});
  EXPECT_EQ(verify.exitCode, 0) << verify.err;

  const json scenario = json::parse(slurp(scenarioFile));
  const json planJson = json::parse(slurp(planFile));
  EXPECT_EQ(planJson["scenario"], "paper-200-s17");
  const double recomputed = recomputeTotalEnergy(scenario, planJson);
  EXPECT_NEAR(planJson["total_energy_j"].get<double>(), recomputed, 0.01);
  EXPECT_EQ(planJson["uav_count"].get<int>(), static_cast<int>(planJson["routes"].size()));
  EXPECT_GT(slurp(mapFile).size(), 1000u);
}

TEST(EndToEnd, VerifyRejectsATamperedPlanWithExitCodeOne) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json"), planFile = dir.file("p.json");
  ASSERT_EQ(runCli({"generate", "--n", "50", "--seed", "3", "-o", scenarioFile}).exitCode, 0);
  ASSERT_EQ(runCli({"plan", scenarioFile, "--solver", "savings", "-o", planFile}).exitCode, 0);
  json plan = json::parse(slurp(planFile));
  plan["total_energy_j"] = plan["total_energy_j"].get<double>() - 100.0;
  std::ofstream(planFile) << plan.dump();
  CliResult r = runCli({"verify", scenarioFile, planFile});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("total_energy_j is stated as"), std::string::npos) << r.err;

  // Drop one IoTD from the plan: infeasible (not served), also exit 1.
  plan = json::parse(slurp(planFile));
  auto& route = plan["routes"][0];
  route["iotds"].erase(route["iotds"].size() - 1);
  route["stops"].erase(route["stops"].size() - 1);
  std::ofstream(planFile) << plan.dump();
  r = runCli({"verify", scenarioFile, planFile});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("is not served by any UAV"), std::string::npos) << r.err;
}

TEST(EndToEnd, APlanLongerThanTwoSecondsShowsAProgressLineThatIsErasedAfter) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json");
  ASSERT_EQ(runCli({"generate", "--n", "200", "--seed", "2", "-o", scenarioFile}).exitCode, 0);
  // stderr is a pipe here: AUTOWPT_PROGRESS=always stands in for a terminal.
  ::setenv("AUTOWPT_PROGRESS", "always", 1);
  const CliResult slow = runCli({"plan", scenarioFile, "--solver", "savings", "--improve", "3", "-o", dir.file("p.json")});
  const CliResult quick = runCli({"plan", scenarioFile, "--solver", "nearest", "-o", dir.file("q.json")});
  ::unsetenv("AUTOWPT_PROGRESS");
  const CliResult piped = runCli({"plan", scenarioFile, "--solver", "savings", "--improve", "3", "-o", dir.file("r.json")});
  ASSERT_EQ(slow.exitCode, 0) << slow.err;
  EXPECT_NE(slow.err.find("\r\033[Kautowpt: savings + improve planning 200 IoTDs … 2."), std::string::npos) << slow.err;
  // Erased at the end, so the result line (here on stdout) stands alone.
  EXPECT_EQ(slow.err.substr(slow.err.size() - 4), "\r\033[K") << slow.err;
  EXPECT_NE(slow.out.find("savings+improve: "), std::string::npos) << slow.out;
  EXPECT_EQ(quick.err.find("planning"), std::string::npos) << quick.err;   // under 2 s: no line
  EXPECT_EQ(piped.err.find("planning"), std::string::npos) << piped.err;   // not a terminal: no line
}

TEST(EndToEnd, TheTimelineAddsUpToEachRoutesFiguresAndTheMakespanIsVerified) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json"), planFile = dir.file("p.json"), timeline = dir.file("t.csv");
  ASSERT_EQ(runCli({"generate", "--n", "40", "--seed", "2", "--set", "uav.battery_mah=1200", "-o", scenarioFile}).exitCode, 0);
  ASSERT_EQ(runCli({"plan", scenarioFile, "--solver", "savings", "-o", planFile, "--timeline", timeline}).exitCode, 0);
  json plan = json::parse(slurp(planFile));
  const json scenario = json::parse(slurp(scenarioFile));
  const double batteryJ = scenario["uav"]["battery_mah"].get<double>() * 3.6 * scenario["uav"]["battery_voltage_v"].get<double>();
  std::istringstream rows(slurp(timeline));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "uav,stop,iotd,arrival_s,wpt_s,collect_s,departure_s,battery_left_j,battery_left_pct,storage_left_mb");
  double makespan = 0.0, lastDeparture = 0.0;
  std::size_t returns = 0, stops = 0;
  while (std::getline(rows, line)) {
    std::vector<std::string> f;
    for (std::size_t at = 0, comma; ; at = comma + 1) {
      comma = line.find(',', at);
      f.push_back(line.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
      if (comma == std::string::npos) break;
    }
    ASSERT_EQ(f.size(), 10u) << line;
    const json& route = plan["routes"][std::stoi(f[0]) - 1];
    const double arrival = std::stod(f[3]), departure = std::stod(f[6]);
    EXPECT_GE(arrival + 1e-9, f[1] == "1" ? 0.0 : lastDeparture) << line;  // time only moves on
    EXPECT_NEAR(departure - arrival, std::stod(f[4]) + std::stod(f[5]), 2e-3) << line;
    lastDeparture = departure;
    if (f[1] == "return") {
      ++returns;
      EXPECT_NEAR(arrival, route["makespan_s"].get<double>(), 2e-3) << line;
      EXPECT_NEAR(arrival, route["duration_s"].get<double>(), 2e-3) << line;
      EXPECT_NEAR(std::stod(f[7]), batteryJ - route["energy_j"].get<double>(), 2e-3) << line;
      EXPECT_NEAR(std::stod(f[9]), scenario["uav"]["storage_mb"].get<double>() - route["data_mb"].get<double>(), 1e-5) << line;
      makespan = std::max(makespan, arrival);
    } else {
      ++stops;
    }
  }
  EXPECT_EQ(returns, plan["routes"].size());
  EXPECT_EQ(stops, 40u);
  EXPECT_NEAR(plan["makespan_s"].get<double>(), makespan, 2e-3);
  // The verifier checks the stated makespan.
  plan["makespan_s"] = plan["makespan_s"].get<double>() + 5.0;
  std::ofstream(planFile) << plan.dump();
  const CliResult tampered = runCli({"verify", scenarioFile, planFile});
  EXPECT_EQ(tampered.exitCode, 1);
  EXPECT_NE(tampered.err.find("makespan_s"), std::string::npos) << tampered.err;
}

TEST(EndToEnd, PlansAreDeterministic) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json");
  ASSERT_EQ(runCli({"generate", "--n", "120", "--seed", "8", "-o", scenarioFile}).exitCode, 0);
  const json a = json::parse(runCli({"plan", scenarioFile, "--solver", "savings"}).out);
  const json b = json::parse(runCli({"plan", scenarioFile, "--solver", "savings"}).out);
  EXPECT_EQ(a["routes"], b["routes"]);
}

TEST(EndToEnd, AScenarioWithoutIotdsGivesAValidEmptyPlan) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json"), planFile = dir.file("p.json");
  ASSERT_EQ(runCli({"generate", "--n", "0", "-o", scenarioFile}).exitCode, 0);
  ASSERT_EQ(runCli({"plan", scenarioFile, "--solver", "savings", "-o", planFile, "--map", dir.file("m.png")}).exitCode, 0);
  const json plan = json::parse(slurp(planFile));
  EXPECT_EQ(plan["uav_count"], 0);
  EXPECT_EQ(plan["total_energy_j"], 0.0);
  EXPECT_EQ(runCli({"verify", scenarioFile, planFile}).exitCode, 0);
}

TEST(EndToEnd, EnergyPrintsOneCsvRowPerIotd) {
  const CliResult r = runCli({"energy", AUTOWPT_TEST_DATA "/good/small.json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::istringstream lines(r.out);
  std::string header, row;
  std::getline(lines, header);
  EXPECT_EQ(header, "id,data_mb,t_wpt_s,t_collect_s,energy_j");
  int rows = 0;
  while (std::getline(lines, row)) {
    ++rows;
    // Last column: e_i = 47.0016859 J/MB · data_mb.
    const auto first = row.find(','), last = row.rfind(',');
    const double dataMb = std::stod(row.substr(first + 1, row.find(',', first + 1) - first - 1));
    EXPECT_NEAR(std::stod(row.substr(last + 1)), kHoverJPerMb * dataMb, 1e-5) << row;
  }
  EXPECT_EQ(rows, 4);
}

TEST(EndToEnd, PlansGeodeticScenariosAndWritesGeoJson) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("f.json"), planFile = dir.file("p.json"), geo = dir.file("p.geojson");
  ASSERT_EQ(runCli({"generate", "--preset", "field", "--n", "40", "-o", scenarioFile}).exitCode, 0);
  const CliResult r = runCli({"plan", scenarioFile, "--solver", "savings", "-o", planFile, "--geojson", geo, "--map", dir.file("m.png")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(runCli({"verify", scenarioFile, planFile}).exitCode, 0);
  const json routes = json::parse(slurp(geo));
  EXPECT_EQ(routes["features"].size(), json::parse(slurp(planFile))["routes"].size());
}

TEST(EndToEnd, PlansCvrplibFiles) {
  const ScratchDir dir;
  const std::string vrp = dir.file("t.vrp"), planFile = dir.file("p.json");
  std::ofstream(vrp) << "NAME : t\nTYPE : CVRP\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : EUC_2D\nCAPACITY : 10\n"
                        "NODE_COORD_SECTION\n1 0 0\n2 3 4\n3 1 1\n4 10 0\nDEMAND_SECTION\n1 0\n2 4\n3 5\n4 6\n"
                        "DEPOT_SECTION\n1\n-1\nEOF\n";
  ASSERT_EQ(runCli({"plan", vrp, "--solver", "savings", "-o", planFile}).exitCode, 0);
  EXPECT_EQ(runCli({"verify", vrp, planFile}).exitCode, 0);
  EXPECT_EQ(json::parse(slurp(planFile))["uav_count"], 2);  // 15 units of demand, capacity 10
}

}  // namespace
}  // namespace autowpt::testing

#ifdef AUTOWPT_HAVE_TORCH
namespace autowpt::testing {
namespace {

TEST(EndToEndAtom, InitialisedModelPlansVerifiedPlans) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json"), model = dir.file("m.pt"), planFile = dir.file("p.json");
  ASSERT_EQ(runCli({"generate", "--n", "60", "--seed", "4", "-o", scenarioFile}).exitCode, 0);
  const CliResult init = runCli({"model", "init", "--seed", "3", "-o", model});
  ASSERT_EQ(init.exitCode, 0) << init.err;
  // The mean of a model and itself is that model: it plans the same.
  const std::string soup = dir.file("soup.pt");
  const CliResult average = runCli({"model", "average", model, model, "-o", soup});
  ASSERT_EQ(average.exitCode, 0) << average.err;
  auto plannedWith = [&](const std::string& file) {
    const CliResult r = runCli({"plan", scenarioFile, "--solver", "atom", "--model", file, "--threads", "1", "-o", planFile});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    json plan = json::parse(slurp(planFile));
    return plan["routes"].dump();
  };
  EXPECT_EQ(plannedWith(soup), plannedWith(model));
  for (const char* decode : {"greedy", "sample:8", "aug", "aug:2"}) {
    const CliResult r = runCli({"plan", scenarioFile, "--solver", "atom", "--model", model, "--decode", decode,
                                "--threads", "1", "-o", planFile});
    ASSERT_EQ(r.exitCode, 0) << decode << ": " << r.err;
    EXPECT_EQ(runCli({"verify", scenarioFile, planFile}).exitCode, 0) << decode;
    const json plan = json::parse(slurp(planFile));
    EXPECT_EQ(plan["solver"], "atom");
    EXPECT_GT(plan["compute_ms"].get<double>(), 0.0);
  }
}

TEST(EndToEndDesigners, EveryDesignerInitsPlansAndVerifiesFromTheCommandLine) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json");
  ASSERT_EQ(runCli({"generate", "--n", "25", "--seed", "4", "-o", scenarioFile}).exitCode, 0);
  for (const std::string designer : {"atom", "pn", "gnn", "gpn"}) {
    std::ofstream(dir.file(designer + ".json")) << R"({"designer": ")" << designer << R"(", "embedding_dim": 16, "heads": 2, "ff_dim": 32, "lstm_hidden": 16})";
    const std::string model = dir.file(designer + ".pt"), planFile = dir.file(designer + "-plan.json");
    const CliResult init = runCli({"model", "init", "--config", dir.file(designer + ".json"), "-o", model});
    ASSERT_EQ(init.exitCode, 0) << init.err;
    EXPECT_NE(init.out.find("untrained " + designer + " model"), std::string::npos) << init.out;
    const CliResult plan = runCli({"plan", scenarioFile, "--solver", designer, "--model", model, "--decode", "aug:2", "-o", planFile});
    ASSERT_EQ(plan.exitCode, 0) << designer << ": " << plan.err;
    EXPECT_EQ(json::parse(slurp(planFile))["solver"], designer);
    EXPECT_EQ(runCli({"verify", scenarioFile, planFile}).exitCode, 0) << designer;
  }
  // A model of another designer, a neural solver without a model, a classical one with neural options.
  CliResult r = runCli({"plan", scenarioFile, "--solver", "pn", "--model", dir.file("gpn.pt")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("is a gpn model: --solver pn needs a pn model"), std::string::npos) << r.err;
  r = runCli({"plan", scenarioFile, "--solver", "gnn"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--model: is required with --solver gnn"), std::string::npos) << r.err;
  r = runCli({"plan", scenarioFile, "--solver", "transformer"});
  EXPECT_NE(r.err.find("known: auto, atom, pn, gnn, gpn, nearest, savings"), std::string::npos) << r.err;
  r = runCli({"plan", scenarioFile, "--solver", "gpn", "--model", dir.file("gpn.pt"), "--decode", "beam:3"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--decode"), std::string::npos) << r.err;
}

/// An experiment's results.csv without its last column, the planning time (a clock reading).
std::string withoutSeconds(const std::string& csv) {
  std::istringstream lines(csv);
  std::string line, out;
  while (std::getline(lines, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

TEST(EndToEndExperiment, AnExperimentKilledMidCellResumesToTheSameResults) {
  const ScratchDir dir;
  const std::string killed = dir.file("killed"), straight = dir.file("straight");
  const std::string run = shellQuote(AUTOWPT_BINARY) + " experiment attention --budget smoke --threads 1 --out ";
  // Start, wait until the fourth cell has a checkpoint (bounded: 30 s), kill -9.
  const std::string script = run + shellQuote(killed) + " > /dev/null 2>&1 & pid=$!; for i in $(seq 1 3000); do [ -s " +
                             shellQuote(killed + "/cells/atom-luong-mean/checkpoint.pt") +
                             " ] && break; sleep 0.01; done; kill -9 $pid 2> /dev/null; wait $pid";
  ASSERT_NE(std::system(script.c_str()), -1);
  ASSERT_FALSE(std::filesystem::exists(killed + "/results.csv")) << "the experiment finished before it was killed";
  const CliResult resumed = runCli({"experiment", "attention", "--budget", "smoke", "--threads", "1", "--out", killed, "--resume"});
  ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
  ASSERT_EQ(runCli({"experiment", "attention", "--budget", "smoke", "--threads", "1", "--out", straight}).exitCode, 0);
  // Every column but the planning time (a clock reading) is the same.
  const std::string a = withoutSeconds(slurp(killed + "/results.csv")), b = withoutSeconds(slurp(straight + "/results.csv"));
  EXPECT_GT(std::count(a.begin(), a.end(), '\n'), 40);
  EXPECT_EQ(a, b);
  // Resuming with another budget is refused, by the experiment (the command line knows every
  // budget the help names, long included).
  for (const char* other : {"cpu", "long", "paper"}) {
    const CliResult refused = runCli({"experiment", "attention", "--budget", other, "--out", killed, "--resume"});
    EXPECT_EQ(refused.exitCode, 2) << other;
    EXPECT_EQ(refused.err.find("not in"), std::string::npos) << other << ": " << refused.err;
    EXPECT_NE(refused.err.find("budget"), std::string::npos) << other << ": " << refused.err;
  }
}

TEST(EndToEndExperiment, SomeCellsRunInTheirOrderTestOnlyTheClaimsTheyCoverAndAResumeMayAddCells) {
  const ScratchDir dir;
  const std::string out = dir.file("some");
  const std::vector<std::string> run = {"experiment", "trainers", "--budget", "smoke", "--seeds", "2", "--threads", "1", "--out", out};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = run;
    args.insert(args.end(), extra.begin(), extra.end());
    return runCli(args);
  };
  const CliResult first = with({"--cells", "atom-tenma,atom-a2c,atom-ac"});
  ASSERT_EQ(first.exitCode, 0) << first.err;
  // Trained in the order given, and only these.
  EXPECT_LT(first.out.find("atom-tenma seed 15"), first.out.find("atom-a2c seed 15")) << first.out;
  EXPECT_FALSE(std::filesystem::exists(out + "/cells/gnn-tenma"));
  // A claim with a cell not run is "not tested", never reproduced or contradicted from a part.
  const std::string table = slurp(out + "/table.md");
  EXPECT_NE(table.find("best trainer for atom: TENMA: not tested (not run: atom-reinforce)"), std::string::npos) << table;
  EXPECT_EQ(table.find("— reproduced"), std::string::npos) << table;
  EXPECT_EQ(table.find("— contradicted"), std::string::npos) << table;
  // A resume may add the missing cell (the finished ones are kept), then tests the claim.
  const std::string before = slurp(out + "/cells/atom-tenma/results.csv");
  const CliResult grown = with({"--cells", "atom-tenma,atom-a2c,atom-ac,atom-reinforce", "--resume"});
  ASSERT_EQ(grown.exitCode, 0) << grown.err;
  EXPECT_EQ(grown.out.find("atom-tenma seed"), std::string::npos) << "a finished cell was trained again";
  EXPECT_EQ(slurp(out + "/cells/atom-tenma/results.csv"), before);
  EXPECT_EQ(slurp(out + "/table.md").find("best trainer for atom: TENMA: not tested"), std::string::npos);
  // Fewer cells, another order, a label twice or not a cell: refused, one line.
  for (const char* cells : {"atom-tenma,atom-a2c", "atom-a2c,atom-tenma,atom-ac,atom-reinforce"})
    EXPECT_EQ(with({"--cells", cells, "--resume"}).exitCode, 2) << cells;
  const CliResult twice = runCli({"experiment", "trainers", "--budget", "smoke", "--cells", "atom-ac,atom-ac", "--out", dir.file("twice")});
  EXPECT_EQ(twice.exitCode, 2);
  EXPECT_NE(twice.err.find("atom-ac"), std::string::npos) << twice.err;
  const CliResult unknown = runCli({"experiment", "trainers", "--budget", "smoke", "--cells", "atom-msa-mean", "--out", dir.file("unknown")});
  EXPECT_EQ(unknown.exitCode, 2);
  EXPECT_NE(unknown.err.find("is not a cell of trainers"), std::string::npos) << unknown.err;
}

TEST(EndToEndExperiment, JobsTrainSeedsSideBySideToTheSameResults) {
  const ScratchDir dir;
  const std::string one = dir.file("one"), two = dir.file("two");
  const std::vector<std::string> run = {"experiment", "trainers", "--budget", "smoke", "--seeds", "2", "--threads", "1"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = run;
    args.insert(args.end(), extra.begin(), extra.end());
    return runCli(args);
  };
  ASSERT_EQ(with({"--out", one}).exitCode, 0);
  const CliResult r = with({"--out", two, "--jobs", "2"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // Each seed's folder lock names the last process that held it: the experiment's and its worker's.
  std::set<std::string> holders;
  int seeds = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(two + "/cells"))
    if (entry.path().filename() == ".autowpt.lock") {
      holders.insert(slurp(entry.path().string()));
      ++seeds;
    }
  EXPECT_EQ(seeds, 32);  // 16 cells x 2 seeds
  EXPECT_EQ(holders.size(), 2u) << "the worker trained no seed";
  // Every column but the planning time is the same as one job's.
  const std::string a = withoutSeconds(slurp(one + "/results.csv")), b = withoutSeconds(slurp(two + "/results.csv"));
  EXPECT_GT(std::count(a.begin(), a.end(), '\n'), 100);
  EXPECT_EQ(a, b);
  // A finished folder is left as it is, with any --jobs.
  const std::string table = slurp(two + "/table.md");
  ASSERT_EQ(with({"--out", two, "--jobs", "3", "--resume"}).exitCode, 0);
  EXPECT_EQ(slurp(two + "/table.md"), table);
  EXPECT_EQ(with({"--out", dir.file("three"), "--jobs", "0"}).exitCode, 2);
}

TEST(EndToEndExperiment, WorkersEndWithAnExperimentKilledByNine) {
  const ScratchDir dir;
  const std::string out = dir.file("killed");
  // Start with two jobs, wait until the worker has claimed a seed (a seed's lock naming another
  // process than the experiment; bounded: 30 s), kill -9 the experiment, give the worker a second.
  const std::string script =
      shellQuote(AUTOWPT_BINARY) + " experiment trainers --budget smoke --seeds 2 --threads 1 --jobs 2 --out " + shellQuote(out) +
      " > /dev/null 2>&1 & pid=$!; echo $pid > " + shellQuote(dir.file("pid")) + "; for i in $(seq 1 3000); do [ -n \"$(grep -rLx " +
      "--include=.autowpt.lock $pid " + shellQuote(out + "/cells") + " 2> /dev/null)\" ] && break; sleep 0.01; done; " +
      "kill -9 $pid; wait $pid; sleep 1";
  ASSERT_NE(std::system(script.c_str()), -1);
  ASSERT_FALSE(std::filesystem::exists(out + "/results.csv")) << "the experiment finished before it was killed";
  // No process is left whose command line says it works for the killed experiment.
  std::string pid = slurp(dir.file("pid"));
  pid.erase(pid.find_last_not_of('\n') + 1);
  const std::string mark = std::string("--worker-of") + '\0' + pid + '\0';
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream cmdline(entry.path() / "cmdline", std::ios::binary);
    const std::string line((std::istreambuf_iterator<char>(cmdline)), std::istreambuf_iterator<char>());
    EXPECT_EQ(line.find(mark), std::string::npos) << "process " << name << " (a worker) outlived its experiment";
  }
  const CliResult resumed = runCli({"experiment", "trainers", "--budget", "smoke", "--seeds", "2", "--threads", "1", "--jobs", "2",
                                    "--out", out, "--resume"});
  EXPECT_EQ(resumed.exitCode, 0) << resumed.err;
  EXPECT_TRUE(std::filesystem::exists(out + "/table.md"));
}

TEST(EndToEndAtom, BadModelFilesAndOptionsGiveExitCodeTwo) {
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json"), model = dir.file("m.pt");
  ASSERT_EQ(runCli({"generate", "--n", "10", "-o", scenarioFile}).exitCode, 0);
  ASSERT_EQ(runCli({"model", "init", "-o", model}).exitCode, 0);
  std::ofstream(dir.file("fake.pt")) << "not a model";
  std::ofstream(dir.file("config.json")) << R"({"embedding_dim": 64, "heads": 5})";
  const std::vector<std::vector<std::string>> mistakes = {
      {"plan", scenarioFile, "--solver", "atom", "--model", dir.file("fake.pt")},
      {"plan", scenarioFile, "--solver", "atom", "--model", dir.file("none.pt")},
      {"plan", scenarioFile, "--solver", "atom", "--model", model, "--decode", "beam:3"},
      {"plan", scenarioFile, "--solver", "atom", "--model", model, "--device", "tpu"},
      {"model", "init", "--config", dir.file("config.json"), "-o", dir.file("x.pt")},
      // Found by fuzzing: an option of a feature that is off (esf_decoder without esf_n_train).
      {"model", "init", "--config", AUTOWPT_TEST_DATA "/bad/model-config-dead-option.json", "-o", dir.file("x.pt")},
      {"model", "average", model, dir.file("none.pt"), "-o", dir.file("y.pt")},
      {"model", "average", model, "-o", dir.file("y.pt")},
  };
  for (const auto& args : mistakes) {
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << args.back() << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // No --model and no default model where AUTOWPT_MODEL points.
  ::setenv("AUTOWPT_MODEL", dir.file("gone.pt").c_str(), 1);
  const CliResult r = runCli({"plan", scenarioFile, "--solver", "atom"});
  ::unsetenv("AUTOWPT_MODEL");
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("--model: was not given and the default model does not exist"), std::string::npos) << r.err;
}

TEST(EndToEndAtom, TrainSurvivesKillNineAndResumesToTheSameModel) {
  const ScratchDir dir;
  // configs/smoke.json, run for 30 epochs (a few seconds) so that it can be killed mid-run.
  std::string config = slurp(AUTOWPT_SOURCE_DIR "/configs/smoke.json");
  config.replace(config.find("\"epochs\": 2"), std::string("\"epochs\": 2").size(), "\"epochs\": 30");
  std::ofstream(dir.file("config.json")) << config;
  const std::string killed = dir.file("killed"), straight = dir.file("straight");
  const std::string train = shellQuote(AUTOWPT_BINARY) + " train --config " + shellQuote(dir.file("config.json")) + " --threads 1 --out ";
  // Start, wait for the first checkpoint, kill -9.
  const std::string script = train + shellQuote(killed) + " > /dev/null 2>&1 & pid=$!; while [ ! -s " +
                             shellQuote(killed + "/checkpoint.pt") + " ]; do sleep 0.01; done; kill -9 $pid; wait $pid";
  ASSERT_NE(std::system(script.c_str()), -1);
  auto rows = [](const std::string& log) {
    std::vector<int> epochs;
    std::istringstream lines(slurp(log));
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line)) epochs.push_back(std::stoi(line.substr(0, line.find(','))));
    return epochs;
  };
  ASSERT_LT(rows(killed + "/log.csv").size(), 30u) << "the run finished before it was killed";
  const CliResult resumed = runCli({"train", "--out", killed, "--resume", "--threads", "1"});
  ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
  std::vector<int> expected(30);
  std::iota(expected.begin(), expected.end(), 1);
  EXPECT_EQ(rows(killed + "/log.csv"), expected);  // every epoch once, in order
  ASSERT_EQ(runCli({"train", "--config", dir.file("config.json"), "--threads", "1", "--out", straight}).exitCode, 0);
  // The resumed run's model plans exactly as the uninterrupted run's.
  auto evaluate = [](const std::string& model) {
    const CliResult r = runCli({"eval", "--model", model, "--n", "15", "--instances", "4", "--seed", "2", "--threads", "1"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return r.out.substr(0, r.out.find(" UAVs"));  // without the timing
  };
  const std::string a = evaluate(killed + "/model.pt"), b = evaluate(straight + "/model.pt");
  EXPECT_NE(a.find("4 instances of paper N=15"), std::string::npos) << a;
  EXPECT_NE(a.find("min "), std::string::npos) << a;
  EXPECT_EQ(a, b);
}

TEST(EndToEndAtom, AnInstalledBinaryFindsItsModelAndACopiedOneDoesNotLoadAnotherTreesFile) {
  const ScratchDir dir;
  const std::string prefix = dir.file("prefix");
  const std::string install = "cmake --install " + shellQuote(AUTOWPT_BUILD_DIR) + " --prefix " + shellQuote(prefix) + " > /dev/null";
  ASSERT_EQ(std::system(install.c_str()), 0);
  const std::string scenarioFile = dir.file("s.json");
  ASSERT_EQ(runCli({"generate", "--n", "30", "--seed", "4", "-o", scenarioFile}).exitCode, 0);
  ::unsetenv("AUTOWPT_MODEL");
  const std::string installed = shellQuote(prefix + "/bin/autowpt") + " plan " + shellQuote(scenarioFile) + " --solver atom --threads 1 -o " +
                                shellQuote(dir.file("p.json")) + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(installed.c_str()), 0);
  const json plan = json::parse(slurp(dir.file("p.json")));
  EXPECT_EQ(plan["solver"], "atom");
  EXPECT_EQ(plan["model"], prefix + "/share/autowpt/models/atom-paper.pt");
  // The binary alone, copied elsewhere: no model beside it, one clear line, exit 2.
  std::filesystem::create_directories(dir.file("alone"));
  std::filesystem::copy_file(prefix + "/bin/autowpt", dir.file("alone/autowpt"));
  const std::string alone = shellQuote(dir.file("alone/autowpt")) + " plan " + shellQuote(scenarioFile) + " --solver atom 2> " + shellQuote(dir.file("err"));
  const int status = std::system(alone.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(slurp(dir.file("err")).find("--model: was not given and the default model does not exist"), std::string::npos)
      << slurp(dir.file("err"));
}

TEST(EndToEndAtom, AtomUsesTheShippedModelWithoutModel) {
  // models/atom-paper/model.pt ships with the source tree; `plan --solver atom` plans with it.
  const ScratchDir dir;
  const std::string scenarioFile = dir.file("s.json"), planFile = dir.file("p.json");
  ASSERT_EQ(runCli({"generate", "--n", "100", "--seed", "12", "-o", scenarioFile}).exitCode, 0);
  const CliResult r = runCli({"plan", scenarioFile, "--solver", "atom", "--threads", "1", "-o", planFile});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(runCli({"verify", scenarioFile, planFile}).exitCode, 0);
  const json plan = json::parse(slurp(planFile));
  EXPECT_EQ(plan["solver"], "atom");
  // Trained, it plans better than the nearest feasible neighbour on average: mean energy over 20
  // instances (eval, also with the default model), against nearest on the same instances.
  const CliResult eval = runCli({"eval", "--n", "100", "--instances", "20", "--seed", "1", "--threads", "1"});
  ASSERT_EQ(eval.exitCode, 0) << eval.err;
  const auto mean = eval.out.find("mean ");
  ASSERT_NE(mean, std::string::npos) << eval.out;
  const double atomMean = std::stod(eval.out.substr(mean + 5));
  double nearestSum = 0.0;
  for (int seed = 1; seed <= 20; ++seed) {
    ASSERT_EQ(runCli({"generate", "--n", "100", "--seed", std::to_string(seed), "-o", scenarioFile}).exitCode, 0);
    const CliResult nearest = runCli({"plan", scenarioFile, "--solver", "nearest"});
    ASSERT_EQ(nearest.exitCode, 0) << nearest.err;
    nearestSum += json::parse(nearest.out)["total_energy_j"].get<double>();
  }
  EXPECT_LT(atomMean, nearestSum / 20.0) << eval.out;
  // eval --compare plans the same instances with nearest: the same mean as computed here.
  const CliResult compared = runCli({"eval", "--n", "100", "--instances", "20", "--seed", "1", "--threads", "1", "--compare"});
  ASSERT_EQ(compared.exitCode, 0) << compared.err;
  const std::string prefix = "nearest on the same instances: mean ";
  const auto nearestLine = compared.out.find(prefix);
  ASSERT_NE(nearestLine, std::string::npos) << compared.out;
  EXPECT_NEAR(std::stod(compared.out.substr(nearestLine + prefix.size())), nearestSum / 20.0, 0.1) << compared.out;
  EXPECT_NE(compared.out.find("savings on the same instances"), std::string::npos) << compared.out;
  const CliResult one = runCli({"eval", "--n", "10", "--instances", "1", "--threads", "1"});
  EXPECT_NE(one.out.find("1 instance of paper"), std::string::npos) << one.out;
}

}  // namespace
}  // namespace autowpt::testing
#endif
