#include <fmt/format.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <filesystem>
#include <sys/wait.h>
#include <thread>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

#include "generate/Generator.h"
#include "os/FileLock.h"
#include "io/FileText.h"
#include "io/ScenarioJson.h"
#include "neural/ModelFile.h"
#include "neural/training/Baselines.h"
#include "neural/training/Imitation.h"
#include "neural/training/Trainer.h"
#include "planning/DecodeOptions.h"
#include "search/Split.h"
#include "system/InputError.h"
#include "system/Random.h"
#include "system/Verifier.h"

namespace autowpt::neural {
namespace {

class TrainingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("autowpt-train-" + std::to_string(::getpid()) + "-" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string out(const std::string& name) const { return (dir_ / name).string(); }
  static TrainingConfig smoke() {
    return readTrainingConfig(io::readTextFile(AUTOWPT_SOURCE_DIR "/configs/smoke.json"), "smoke.json");
  }
  std::filesystem::path dir_;
};

/// The summed energy of `model`'s greedy plans (each one verified) and of the teacher's on the
/// labels' instances (paper preset, N = n).
std::pair<double, double> greedyAndTeacherEnergy(Policy& model, const std::vector<Label>& labels, std::size_t n) {
  double planned = 0.0, teacher = 0.0;
  for (const Label& label : labels) {
    auto settings = generate::paperPreset();
    settings.n = n;
    const Scenario scenario = generate::generateScenario(settings, label.seed);
    const ProblemData p(scenario);
    const Plan plan = decodeBest(model, p, {}, torch::kCPU);
    EXPECT_TRUE(verifyPlan(scenario, plan).ok());
    planned += evaluatePlan(p, plan).totalEnergyJ;
    teacher += label.teacherEnergyJ;
  }
  return {planned, teacher};
}

TEST_F(TrainingTest, EveryTrainerRunsTwoSmokeEpochsWithFiniteLossesAndLoadableFiles) {
  for (const std::string& trainer : trainerNames()) {
    TrainingConfig config = smoke();
    config.trainer = trainer;
    if (trainer == "pomo") config.starts = 4;
    if (trainer == "imitation") {
      config.labelPool = 16;
      config.teacherIterations = 5;
    }
    std::ostringstream progress;
    Trainer run(config, out(trainer), torch::kCPU, false);
    run.run(progress);
    EXPECT_EQ(run.epochsDone(), 2) << trainer;
    const std::string log = io::readTextFile(out(trainer) + "/log.csv");
    std::istringstream rows(log);
    std::string header, row;
    std::getline(rows, header);
    int count = 0;
    while (std::getline(rows, row)) {
      ++count;
      EXPECT_EQ(row.find("nan"), std::string::npos) << trainer << ": " << row;
      EXPECT_EQ(row.find("inf"), std::string::npos) << trainer << ": " << row;
    }
    EXPECT_EQ(count, 2) << trainer;
    EXPECT_NO_THROW(loadModel(out(trainer) + "/best.pt", torch::kCPU)) << trainer;
    EXPECT_EQ(io::readTextFile(out(trainer) + "/validation.png").substr(1, 3), "PNG") << trainer;
    Trainer resumed(config, out(trainer), torch::kCPU, true);  // the checkpoint loads
    EXPECT_EQ(resumed.epochsDone(), 2) << trainer;
  }
}

TEST_F(TrainingTest, ARunThatStopsImprovingEndsByItsRuleAndAResumeHasNothingLeft) {
  // stop_when_flat 0.2 with a learning rate too small to move the greedy plans: the validation
  // energy stays at epoch 1's, so from epoch 10 on (9 epochs behind, ≥ 2) the run ends there.
  TrainingConfig config = smoke();
  config.epochs = 40;
  config.actorLr = 1e-12;
  config.criticLr = 1e-12;
  config.stopWhenFlat = 0.2;
  EXPECT_EQ(readTrainingConfig(writeTrainingConfig(config), "again").stopWhenFlat, 0.2);
  std::ostringstream progress;
  {
    Trainer run(config, out("flat"), torch::kCPU, false);
    run.run(progress);
    EXPECT_EQ(run.epochsDone(), 10);
  }
  EXPECT_NE(progress.str().find("validation has not improved for 9 of 10 epochs (stop_when_flat 0.2)"), std::string::npos) << progress.str();
  EXPECT_EQ(readTrainingConfig(io::readTextFile(out("flat") + "/config.json"), "config.json").epochs, 10);
  Trainer resumed(config, out("flat"), torch::kCPU, true);
  EXPECT_EQ(resumed.epochsDone(), 10);
  EXPECT_EQ(resumed.config().epochs, 10);
  EXPECT_THROW(readTrainingConfig(R"({"stop_when_flat": 1.5})", "c.json"), InputError);
  // stop_when_flat_from holds the rule back: the same flat run goes on to epoch 14.
  config.stopWhenFlatFrom = 14;
  EXPECT_EQ(readTrainingConfig(writeTrainingConfig(config), "again").stopWhenFlatFrom, 14);
  Trainer later(config, out("flat-later"), torch::kCPU, false);
  later.run(progress);
  EXPECT_EQ(later.epochsDone(), 14);
  EXPECT_THROW(readTrainingConfig(R"({"stop_when_flat_from": 0})", "c.json"), InputError);
}

TEST_F(TrainingTest, OneEpochResumeOneEpochEqualsTwoEpochsStraight) {
  for (const std::string& trainer : {std::string("tenma"), std::string("a2c")}) {
    TrainingConfig config = smoke();
    config.trainer = trainer;
    config.lrWarmupSteps = 3;  // the warm-up runs on past the first epoch (2 steps)
    std::ostringstream progress;
    Trainer straight(config, out(trainer + "-straight"), torch::kCPU, false);
    straight.run(progress);
    {
      Trainer first(config, out(trainer + "-resumed"), torch::kCPU, false);
      first.run(progress, 1);  // as if killed after the first epoch's checkpoint
    }
    Trainer second(config, out(trainer + "-resumed"), torch::kCPU, true);
    EXPECT_EQ(second.epochsDone(), 1);
    second.run(progress);
    const auto a = straight.model()->named_parameters(), b = second.model()->named_parameters();
    ASSERT_EQ(a.size(), b.size());
    for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), *b.find(p.key()))) << trainer << " " << p.key();
    EXPECT_EQ(io::readTextFile(out(trainer + "-resumed") + "/log.csv").size() > 0, true);
  }
}

TEST_F(TrainingTest, EveryTrainerTakesSeveralSamplesPerInstance) {
  for (const std::string& trainer : trainerNames()) {
    if (trainer == "pomo" || trainer == "imitation") continue;  // pomo's samples are its starts; imitation samples nothing
    TrainingConfig config = smoke();
    config.trainer = trainer;
    config.samplesPerInstance = 3;
    config.epochs = 1;
    std::ostringstream progress;
    Trainer run(config, out(trainer), torch::kCPU, false);
    const auto before = run.model()->parameters()[0].clone();
    run.run(progress);
    EXPECT_FALSE(torch::equal(before, run.model()->parameters()[0])) << trainer << ": no update";
    const std::string log = io::readTextFile(out(trainer) + "/log.csv");
    EXPECT_EQ(log.find("nan"), std::string::npos) << trainer << ": " << log;
    EXPECT_EQ(readTrainingConfig(io::readTextFile(out(trainer) + "/config.json"), "config.json").samplesPerInstance, 3);
  }
}

TEST_F(TrainingTest, MultiStartTrainingRunsForPomoAndTenmaAndResumesBitForBit) {
  for (const std::string& run : {std::string("pomo"), std::string("tenma"), std::string("tenma-top")}) {
    const std::string trainer = run.substr(0, run.find('-'));
    TrainingConfig config = smoke();
    config.trainer = trainer;
    config.starts = 6;  // above some of smoke's N (5–12): K = min(N, starts)
    if (run == "tenma-top") config.startChoice = "top";  // the policy's own best first steps
    config.model.localTerm = LocalTerm::Log;  // and the local term learns its weight
    config.model.localWeight = 1.0;
    std::ostringstream progress;
    Trainer straight(config, out(run + "-straight"), torch::kCPU, false);
    const float w0 = straight.model()->decoder->localWeight().item<float>();
    straight.run(progress);
    EXPECT_NE(straight.model()->decoder->localWeight().item<float>(), w0) << run << ": w did not learn";
    const std::string log = io::readTextFile(out(run + "-straight") + "/log.csv");
    EXPECT_EQ(log.find("nan"), std::string::npos) << log;
    EXPECT_EQ(log.find("inf"), std::string::npos) << log;
    EXPECT_EQ(readTrainingConfig(io::readTextFile(out(run + "-straight") + "/config.json"), "config.json").starts, 6);
    EXPECT_EQ(readTrainingConfig(io::readTextFile(out(run + "-straight") + "/config.json"), "config.json").startChoice, config.startChoice);
    {
      Trainer first(config, out(run + "-resumed"), torch::kCPU, false);
      first.run(progress, 1);
    }
    Trainer second(config, out(run + "-resumed"), torch::kCPU, true);
    second.run(progress);
    const auto a = straight.model()->named_parameters(), b = second.model()->named_parameters();
    for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), *b.find(p.key()))) << run << " " << p.key();
  }
  // pomo needs starts, and starts exclude several samples per instance.
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "pomo"})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "tenma", "starts": 4, "samples_per_instance": 2})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "a2c", "starts": 4})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "tenma", "start_choice": "top"})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "tenma", "starts": 4, "start_choice": "best"})", "c.json"), InputError);
}

TEST_F(TrainingTest, VariedUavsTrainAndRoundTripThroughTheConfig) {
  TrainingConfig config = readTrainingConfig(
      R"({"model": {"embedding_dim": 16, "layers": 1, "heads": 2, "ff_dim": 32}, "n_min": 5, "n_max": 12, "pool_size": 16,
          "batch_size": 8, "epochs": 1, "critic_layers": 1, "validation_size": 4, "validation_n": 10,
          "battery_mah_range": [1700, 2550], "storage_spread": 0.3})",
      "varied.json");
  EXPECT_EQ(config.batteryMinMah, 1700.0);
  EXPECT_EQ(config.batteryMaxMah, 2550.0);
  EXPECT_EQ(config.storageSpread, 0.3);
  std::ostringstream progress;
  Trainer run(config, out("varied"), torch::kCPU, false);
  run.run(progress);
  const TrainingConfig stored = readTrainingConfig(io::readTextFile(out("varied") + "/config.json"), "config.json");
  EXPECT_EQ(writeTrainingConfig(stored), writeTrainingConfig(config));
  EXPECT_EQ(io::readTextFile(out("varied") + "/log.csv").find("nan"), std::string::npos);
  EXPECT_THROW(readTrainingConfig(R"({"battery_mah_range": [2550, 1700]})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"storage_spread": 1.5})", "c.json"), InputError);
}

TEST_F(TrainingTest, ValidationSetsAndTheSelectionRuleReadWriteAndApply) {
  const TrainingConfig c = readTrainingConfig(R"({"validation_sets": [[3, 10], [2, 20]], "validation_seed": 7, "selection": "average5"})", "v.json");
  ASSERT_EQ(c.validationSets.size(), 2u);
  EXPECT_EQ(c.validationSets[1], std::make_pair(2, 20));
  EXPECT_EQ(c.selection, "average5");
  EXPECT_EQ(writeTrainingConfig(readTrainingConfig(writeTrainingConfig(c), "again.json")), writeTrainingConfig(c));
  EXPECT_THROW(readTrainingConfig(R"({"validation_sets": [[3, 10]], "validation_n": 5})", "v.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"selection": "luckiest"})", "v.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"validation_sets": [[0, 10]]})", "v.json"), InputError);
  // "last": best.pt is the last epoch's model.
  TrainingConfig config = smoke();
  config.epochs = 3;
  config.validationSets = {{2, 8}, {1, 12}};
  config.selection = "last";
  std::ostringstream progress;
  Trainer run(config, out("last"), torch::kCPU, false);
  run.run(progress);
  const Policy best = loadModel(out("last") + "/best.pt", torch::kCPU), last = loadModel(out("last") + "/model.pt", torch::kCPU);
  const auto a = best->named_parameters(), b = last->named_parameters();
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), *b.find(p.key()))) << p.key();
}

TEST(ImitationLabels, WithTheTeachersReturnsAReplayIsExactlyTheTeachersPlan) {
  // Each label's tour with a return after each route, replayed under chosen returns: the steps
  // visit the teacher's routes as they are (its real returns), so the plan is the teacher's and
  // its energy the teacher's; each return is a labelled step of the return weight.
  ModelConfig model;
  model.embeddingDim = 16;
  model.heads = 2;
  model.feedForwardDim = 32;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    auto settings = generate::paperPreset();
    settings.n = seed % 2 ? 40 : 100;
    if (seed % 2) settings.uav.storageMb = 12.0;  // routes of about 10 IoTDs
    const Scenario s = generate::generateScenario(settings, seed);
    const ProblemData p(s);
    const Label label = labelOf(p, teacherPlan(p, 20, seed), seed);
    const std::vector<std::size_t> tour = tourWithReturns(label);
    ASSERT_EQ(std::count(tour.begin(), tour.end(), kReturnStep), static_cast<std::ptrdiff_t>(label.routes.size()));
    const InstanceBatch batch = makeBatch({&p}, model, torch::kCPU);
    torch::Tensor weight;
    const DecodeRecord record = tourRecord(batch, {&tour}, &weight, 0.25);
    std::vector<torch::Tensor> actions;
    for (std::int64_t t = 0; t < record.action.size(1); ++t) actions.push_back(record.action.select(1, t));
    const Plan replayed = sequenceToPlan(actions, {}, 0);
    ASSERT_TRUE(verifyPlan(s, replayed).ok());
    ASSERT_EQ(replayed.routes.size(), label.routes.size()) << seed;
    std::vector<std::vector<std::size_t>> want = label.routes, got;
    for (const Route& r : replayed.routes) got.push_back(r.iotds);
    // The routes as the tour orders them; the same set either way.
    auto sorted = [](std::vector<std::vector<std::size_t>> routes) {
      for (auto& r : routes) std::sort(r.begin(), r.end());
      std::sort(routes.begin(), routes.end());
      return routes;
    };
    EXPECT_EQ(sorted(got), sorted(want)) << seed;
    EXPECT_NEAR(evaluatePlan(p, replayed).totalEnergyJ, label.teacherEnergyJ, 1e-3 * label.teacherEnergyJ) << seed;
    // IoTD steps weigh 1, returns 0.25.
    EXPECT_NEAR(weight.sum().item<double>(), static_cast<double>(s.iotds.size()) + 0.25 * static_cast<double>(label.routes.size()), 1e-9);
  }
}

TEST(ImitationLabels, TheReturnWeightScalesTheReturnStepsOfTheLossAndNothingElse) {
  ModelConfig model;
  model.embeddingDim = 16;
  model.heads = 2;
  model.feedForwardDim = 32;
  torch::manual_seed(3);
  Policy policy = makePolicy(model);
  std::vector<Scenario> scenarios;
  std::vector<Label> labels;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    auto settings = generate::paperPreset();
    settings.n = 30;
    settings.uav.storageMb = 10.0;
    scenarios.push_back(generate::generateScenario(settings, seed));
  }
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  std::vector<const Label*> labelPointers;
  for (std::size_t k = 0; k < problems.size(); ++k) {
    pointers.push_back(&problems[k]);
    labels.push_back(labelOf(problems[k], teacherPlan(problems[k], 10, k + 1), k + 1));
  }
  for (const Label& l : labels) labelPointers.push_back(&l);
  torch::NoGradGuard noGrad;
  auto at = [&](std::optional<double> w) { return tourLikelihood(policy, pointers, labelPointers, 1, false, false, {}, torch::kCPU, w); };
  const TourLikelihood none = at(0.0), one = at(1.0), three = at(3.0);
  // Σ w·log p is linear in w: the IoTD steps' part stays, the returns' part scales.
  const torch::Tensor returnsPart = one.teacher - none.teacher;
  EXPECT_TRUE(torch::allclose(three.teacher - none.teacher, 3.0 * returnsPart, 1e-5, 1e-4));
  EXPECT_TRUE((returnsPart < 0).all().item<bool>());  // a return's log p is below 0 for an untrained policy
  double routes = 0.0, iotds = 0.0;
  for (const Label& l : labels) routes += static_cast<double>(l.routes.size()), iotds += l.n;
  EXPECT_DOUBLE_EQ(none.teacherSteps, iotds);
  EXPECT_DOUBLE_EQ(three.teacherSteps, iotds + 3.0 * routes);
  // A config asks for it by name, and only where it can work.
  TrainingConfig config = readTrainingConfig(R"({"trainer": "imitation", "label_pool": 8, "pool_size": 8, "label_returns": "teacher", "return_weight": 0.5})", "c.json");
  EXPECT_EQ(config.labelReturns, "teacher");
  EXPECT_EQ(readTrainingConfig(writeTrainingConfig(config), "again").returnWeight, 0.5);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "label_pool": 8, "pool_size": 8, "return_weight": 0.5})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "label_pool": 8, "pool_size": 8, "label_returns": "teacher", "model": {"returns": "implied"}})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "label_pool": 8, "pool_size": 8, "label_orders": 4, "label_returns": "teacher"})", "c.json"), InputError);
}

TEST(ImitationLabels, UnderReturnsThatFollowTheStateATourIsReplayedAsTheModelWouldDecodeIt) {
  // Teacher plans of paper-preset instances, replayed under forced returns (a return only when
  // nothing fits) and implied ones (the tour unchanged, a return implied where the next IoTD
  // does not fit): every IoTD once, no return chosen while an IoTD fits, and the replayed
  // order's optimal split close to (forced) or at most (implied) the teacher's energy.
  for (const ReturnRule rule : {ReturnRule::Forced, ReturnRule::Implied}) {
  ModelConfig model;
  model.embeddingDim = 16;
  model.heads = 2;
  model.feedForwardDim = 32;
  model.returns = rule;
  const bool implied = rule == ReturnRule::Implied;
  // Small stores (routes of about 10 IoTDs) and the paper's own UAV at N = 100 (two routes).
  for (const bool smallStore : {true, false}) {
  double teacher = 0.0, replayed = 0.0;
  int returns = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    auto settings = generate::paperPreset();
    settings.n = smallStore ? 40 : 100;
    if (smallStore) settings.uav.storageMb = 12.0;
    const Scenario s = generate::generateScenario(settings, seed);
    const ProblemData p(s);
    const Plan plan = teacherPlan(p, 20, seed);
    const std::vector<std::size_t> tour = canonicalTour(p, plan);
    const InstanceBatch batch = makeBatch({&p}, model, torch::kCPU);
    torch::Tensor iotdStep;
    const DecodeRecord record = tourRecord(batch, {&tour}, &iotdStep);
    std::vector<std::size_t> sequence;
    for (std::int64_t t = 0; t < record.action.size(1); ++t) {
      const std::int64_t action = record.action[0][t].item<std::int64_t>();
      ASSERT_TRUE(record.mask[0][t][action].item<bool>()) << "a masked action at step " << t;
      if (action > 0) {
        sequence.push_back(static_cast<std::size_t>(action - 1));
      } else if (record.current[0][t].item<std::int64_t>() != 0) {
        ++returns;
        EXPECT_FALSE(record.mask[0][t].narrow(0, 1, p.size()).any().item<bool>()) << "a return while an IoTD fits";
      }
    }
    std::vector<std::size_t> sorted = sequence;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_EQ(sorted.size(), p.size());
    for (std::size_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i);
    if (implied) {
      EXPECT_EQ(sequence, tour);
    }
    teacher += evaluatePlan(p, plan).totalEnergyJ;
    Plan split;
    split.routes = search::splitTour(p, sequence);
    replayed += evaluatePlan(p, split).totalEnergyJ;
  }
  // Forced: returns chosen when nothing fits; implied: none chosen until all are served.
  if (implied) {
    EXPECT_EQ(returns, 6);  // each instance's last, once all are served
  } else {
    EXPECT_GT(returns, smallStore ? 12 : 5);
  }
  // Measured under forced returns: the replayed orders split to 6.6 % (small store) and 11.1 %
  // (paper UAV) above the teacher, as the IoTDs pulled forward to fill a route are out of place
  // in the next one. Under implied returns the teacher's own tour is replayed, and it splits to
  // at most the teacher's energy.
  if (implied) {
    EXPECT_LE(replayed, teacher * (1.0 + 1e-12)) << "replayed " << replayed << " teacher " << teacher;
  } else {
    EXPECT_LT(replayed, 1.15 * teacher) << "replayed " << replayed << " teacher " << teacher;
  }
  std::cout << (implied ? "implied" : "forced") << ", " << (smallStore ? "small store" : "paper UAV, N = 100")
            << ": replayed order, split: " << replayed / teacher - 1.0 << " above the teacher\n";
  }
  }
}

/// An untrained policy small enough for tests (d = 16, 2 heads, FF 32) under implied returns.
Policy tinyImpliedPolicy(std::uint64_t seed) {
  ModelConfig model;
  model.embeddingDim = 16;
  model.heads = 2;
  model.feedForwardDim = 32;
  model.returns = ReturnRule::Implied;
  torch::manual_seed(seed);
  return makePolicy(model);
}

TEST(ImitationLabels, EquivalentToursAreTheTeachersRoutesAndTheBestOfThemIsNeverLessLikely) {
  Policy actor = tinyImpliedPolicy(3);
  std::deque<Scenario> scenarios;  // each ProblemData keeps a pointer to its scenario
  std::vector<ProblemData> problems;
  std::vector<Label> labels;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    auto settings = generate::paperPreset();
    settings.n = 40;
    settings.uav.storageMb = 12.0;  // routes of about 10 IoTDs: several routes to order
    problems.emplace_back(scenarios.emplace_back(generate::generateScenario(settings, seed)));
    labels.push_back(labelOf(problems.back(), teacherPlan(problems.back(), 10, seed), seed));
  }
  // The teacher's routes, each contiguous in the tour (in either direction).
  auto teachersRoutes = [](const Label& label, const std::vector<std::size_t>& tour) {
    std::size_t at = 0;
    std::vector<char> seen(label.routes.size(), 0);
    while (at < tour.size()) {
      bool matched = false;
      for (std::size_t r = 0; r < label.routes.size() && !matched; ++r) {
        const auto& route = label.routes[r];
        if (seen[r] || at + route.size() > tour.size()) continue;
        const bool forward = std::equal(route.begin(), route.end(), tour.begin() + static_cast<std::ptrdiff_t>(at));
        const bool backward = std::equal(route.rbegin(), route.rend(), tour.begin() + static_cast<std::ptrdiff_t>(at));
        if (forward || backward) {
          seen[r] = 1;
          at += route.size();
          matched = true;
        }
      }
      if (!matched) return false;
    }
    return true;
  };
  for (std::size_t b = 0; b < problems.size(); ++b) {
    const Label& label = labels[b];
    ASSERT_GE(label.routes.size(), 3u);
    for (const int count : {1, 2, 4, 8, 16}) {
      const auto tours = equivalentTours(problems[b], label, count);
      ASSERT_FALSE(tours.empty());
      EXPECT_LE(tours.size(), static_cast<std::size_t>(count));
      EXPECT_GE(tours.size(), std::min<std::size_t>(static_cast<std::size_t>(count), 2));  // the sweep both ways
      EXPECT_EQ(tours.front(), label.tour);
      for (const auto& tour : tours) {
        EXPECT_EQ(std::count(tours.begin(), tours.end(), tour), 1);
        EXPECT_TRUE(teachersRoutes(label, tour)) << b << ", " << count;
      }
      // From any end of any route: every tour starts there, with the route that ends there.
      for (const auto& route : label.routes)
        for (const std::size_t first : {route.front(), route.back()}) {
          const auto from = equivalentTours(problems[b], label, count, first);
          EXPECT_LE(from.size(), static_cast<std::size_t>(count));
          EXPECT_GE(from.size(), std::min<std::size_t>(static_cast<std::size_t>(count), 2));
          for (const auto& tour : from) {
            EXPECT_EQ(std::count(from.begin(), from.end(), tour), 1);
            EXPECT_EQ(tour.front(), first);
            EXPECT_TRUE(std::equal(route.begin(), route.end(), tour.begin()) || std::equal(route.rbegin(), route.rend(), tour.begin()));
            EXPECT_TRUE(teachersRoutes(label, tour)) << b << ", " << count << ", from " << first;
          }
        }
    }
    EXPECT_THROW(equivalentTours(problems[b], label, 4, label.routes[0][1]), std::logic_error);  // no route's end
  }
  // The loss's likelihood: the best of 4 is never below the canonical tour's, instance by instance.
  std::vector<const ProblemData*> pointers;
  std::vector<const Label*> labelPointers;
  for (std::size_t b = 0; b < problems.size(); ++b) {
    pointers.push_back(&problems[b]);
    labelPointers.push_back(&labels[b]);
  }
  torch::NoGradGuard noGrad;
  const TourLikelihood canonicalTours = tourLikelihood(actor, pointers, labelPointers, 1, false, false, {}, torch::kCPU);
  const TourLikelihood bestTours = tourLikelihood(actor, pointers, labelPointers, 4, false, false, {}, torch::kCPU);
  const torch::Tensor canonical = canonicalTours.teacher, best = bestTours.teacher;
  const double steps = canonicalTours.teacherSteps, bestSteps = bestTours.teacherSteps;
  EXPECT_FALSE(canonicalTours.rollout.defined());
  EXPECT_EQ(steps, 160.0);
  EXPECT_EQ(bestSteps, steps);
  for (std::int64_t b = 0; b < 4; ++b) EXPECT_GE(best[b].item<double>(), canonical[b].item<double>() - 1e-4) << b;
  EXPECT_GT((best - canonical).sum().item<double>(), 1e-3);  // a random model prefers another order somewhere
  // From the likeliest start: the first step is at least as likely as the canonical tour's, and
  // the best of 4 from there is never below the one tour from there.
  const TourLikelihood fromStartTours = tourLikelihood(actor, pointers, labelPointers, 1, true, false, {}, torch::kCPU);
  const TourLikelihood bestFromStartTours = tourLikelihood(actor, pointers, labelPointers, 4, true, false, {}, torch::kCPU);
  const torch::Tensor fromStart = fromStartTours.teacher, bestFromStart = bestFromStartTours.teacher;
  const double fromSteps = fromStartTours.teacherSteps, bestFromSteps = bestFromStartTours.teacherSteps;
  EXPECT_EQ(fromSteps, steps);
  EXPECT_EQ(bestFromSteps, steps);
  const InstanceBatch batch = makeBatch(pointers, actor->config(), torch::kCPU, {});
  const torch::Tensor first = firstStepLogProbabilities(actor, batch, actor->encode(batch));
  for (std::int64_t b = 0; b < 4; ++b) {
    EXPECT_GE(bestFromStart[b].item<double>(), fromStart[b].item<double>() - 1e-4) << b;
    const std::size_t start = *likeliestStart(labels[static_cast<std::size_t>(b)], first[b].data_ptr<float>());
    EXPECT_GE(first[b][static_cast<std::int64_t>(start) + 1].item<float>(), first[b][static_cast<std::int64_t>(labels[static_cast<std::size_t>(b)].tour.front()) + 1].item<float>());
  }
}

TEST(ImitationLabels, AlongItsOwnDecodeTheExpertOfATourThePolicyDecodesIsThePolicysOwnChoice) {
  Policy actor = tinyImpliedPolicy(5);
  std::deque<Scenario> scenarios;  // each ProblemData keeps a pointer to its scenario
  std::vector<ProblemData> problems;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    auto settings = generate::paperPreset();
    settings.n = 30;
    problems.emplace_back(scenarios.emplace_back(generate::generateScenario(settings, seed)));
  }
  std::vector<const ProblemData*> pointers;
  for (const auto& p : problems) pointers.push_back(&p);
  torch::NoGradGuard noGrad;
  // Labels whose tour is the policy's own greedy visiting order.
  const InstanceBatch batch = makeBatch(pointers, actor->config(), torch::kCPU, {});
  const DecodeRecord greedy = openDecoding(actor, batch, actor->encode(batch))->decode({.record = true}).record;
  std::vector<Label> labels(problems.size());
  for (std::size_t b = 0; b < labels.size(); ++b) {
    labels[b].n = 30;
    for (std::int64_t t = 0; t < greedy.action.size(1); ++t)
      if (greedy.action[static_cast<std::int64_t>(b)][t].item<std::int64_t>() >= 1)
        labels[b].tour.push_back(static_cast<std::size_t>(greedy.action[static_cast<std::int64_t>(b)][t].item<std::int64_t>() - 1));
    ASSERT_EQ(labels[b].tour.size(), 30u);
  }
  std::vector<const Label*> labelPointers;
  for (const Label& l : labels) labelPointers.push_back(&l);
  // The expert's choice at each state of the greedy decode is then the decode's own: both terms agree.
  const TourLikelihood same = tourLikelihood(actor, pointers, labelPointers, 1, false, true, {}, torch::kCPU);
  EXPECT_EQ(same.rolloutSteps, 90.0);
  EXPECT_EQ(same.teacherSteps, 90.0);
  for (std::int64_t b = 0; b < 3; ++b) EXPECT_NEAR(same.rollout[b].item<double>(), same.teacher[b].item<double>(), 1e-3) << b;
  // Another tour: the greedy decode's states now get the other tour's next IoTDs, which the
  // policy rates lower than its own choices.
  for (Label& l : labels) std::reverse(l.tour.begin() + 1, l.tour.end());
  const TourLikelihood other = tourLikelihood(actor, pointers, labelPointers, 1, false, true, {}, torch::kCPU);
  EXPECT_EQ(other.rolloutSteps, 90.0);
  for (std::int64_t b = 0; b < 3; ++b) EXPECT_LT(other.rollout[b].item<double>(), same.rollout[b].item<double>() - 1e-3) << b;
}

TEST(ImitationLabels, TheLikeliestStartIsTheBestRatedEndOfATeacherRoute) {
  Label label;
  label.n = 7;
  label.routes = {{0, 1, 2}, {3, 4}, {5, 6}};
  std::vector<float> scores(8, -std::numeric_limits<float>::infinity());
  EXPECT_EQ(likeliestStart(label, scores.data()), std::nullopt);  // every end masked
  scores = {-1.0f, -3.0f, -0.1f, -2.5f, -2.1f, -4.0f, -2.0f, -2.2f};  // node i + 1 is IoTD i
  EXPECT_EQ(likeliestStart(label, scores.data()), std::optional<std::size_t>(5));  // IoTD 1 (-0.1) is inside a route
  scores[4] = -2.0f;  // IoTDs 3 and 5 tie: the lower
  EXPECT_EQ(likeliestStart(label, scores.data()), std::optional<std::size_t>(3));
}

TEST_F(TrainingTest, ImitationLearnsTheTeachersToursOnATinyFixedSet) {
  TrainingConfig config = readTrainingConfig(
      R"({"model": {"embedding_dim": 32, "layers": 2, "heads": 4, "ff_dim": 64}, "trainer": "imitation",
          "n_min": 10, "n_max": 10, "label_pool": 8, "teacher_iterations": 20, "pool_size": 8, "batch_size": 8,
          "epochs": 80, "actor_lr": 3e-3, "lr_decay": 1.0, "seed": 3, "validation_size": 2, "validation_n": 10})",
      "imitation.json");
  std::ostringstream progress;
  Trainer run(config, out("imitation"), torch::kCPU, false);
  run.run(progress);
  std::istringstream log(io::readTextFile(out("imitation") + "/log.csv"));
  std::string line;
  std::vector<double> likelihood;  // mean_reward: the tours' mean log-likelihood per IoTD step
  std::getline(log, line);
  while (std::getline(log, line)) {
    std::istringstream fields(line);
    std::string field;
    for (int k = 0; k < 4; ++k) std::getline(fields, field, ',');
    likelihood.push_back(std::stod(field));
  }
  ASSERT_EQ(likelihood.size(), 80u);
  EXPECT_GT(likelihood.back(), likelihood.front() + 0.5) << likelihood.front() << " → " << likelihood.back();

  // The trained model nearly reproduces the teacher: greedy, its plans are within a few per cent
  // of the teacher's on the labelled instances.
  const std::vector<Label> labels = loadOrBuildLabels(config, labelsFile(config, out("imitation")), progress);
  ASSERT_EQ(labels.size(), 8u);
  for (const Label& label : labels) {
    std::vector<std::size_t> sorted = label.tour;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], i);  // every IoTD once
  }
  const auto [model, teacher] = greedyAndTeacherEnergy(run.model(), labels, 10);
  EXPECT_LT(model, 1.03 * teacher) << "model " << model << ", teacher " << teacher;

  // The label cache resumes after a torn line: the same labels again.
  const std::string cache = io::readTextFile(out("imitation") + "/labels.csv");
  io::writeTextFile(out("imitation") + "/labels.csv", cache.substr(0, cache.size() - 7));
  const std::vector<Label> again = loadOrBuildLabels(config, labelsFile(config, out("imitation")), progress);
  ASSERT_EQ(again.size(), labels.size());
  for (std::size_t k = 0; k < labels.size(); ++k) {
    EXPECT_EQ(again[k].tour, labels[k].tour);
    EXPECT_EQ(again[k].routes, labels[k].routes);
  }
  EXPECT_EQ(io::readTextFile(out("imitation") + "/labels.csv"), cache);
  // Built by three threads from scratch, the file is the same line for line.
  const std::string shared = out("imitation") + "/shared-labels.csv";
  const std::vector<Label> parallel = loadOrBuildLabels(config, shared, progress, 3);
  ASSERT_EQ(parallel.size(), labels.size());
  EXPECT_EQ(io::readTextFile(shared), cache);
  // A run of another seed pointed at the file is refused and leaves it whole (it once rewrote
  // the campaign's 30 000 labels); with the builder's label_seed it reads them.
  TrainingConfig other = config;
  other.seed = config.seed + 1;
  other.labelsPath = shared;
  try {
    loadOrBuildLabels(other, shared, progress);
    ADD_FAILURE() << "labels of other instances were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a label of other instances"), std::string::npos) << e.what();
  }
  EXPECT_EQ(io::readTextFile(shared), cache);
  other.labelSeed = config.seed;
  const std::vector<Label> borrowed = loadOrBuildLabels(other, shared, progress);
  ASSERT_EQ(borrowed.size(), labels.size());
  for (std::size_t k = 0; k < labels.size(); ++k) EXPECT_EQ(borrowed[k].routes, labels[k].routes);
  EXPECT_EQ(readTrainingConfig(writeTrainingConfig(other), "config").labelSeed, std::optional<std::uint64_t>(config.seed));

  // A label whose routes name an IoTD the instance lacks, or one IoTD twice, is refused naming
  // the file and line (not trained on, not an internal error), and the file stays as it was.
  std::vector<std::string> lines;
  for (std::istringstream in(cache); std::getline(in, lines.emplace_back());) {}
  lines.pop_back();
  ASSERT_GE(lines.size(), 3u);
  const std::string second = lines[2];  // label 1: index,seed,n,energy,routes
  const std::size_t routesAt = second.rfind(',') + 1;
  const int n = std::stoi(second.substr(second.find(',', second.find(',') + 1) + 1));
  const std::string routes = second.substr(routesAt);  // "i j|k …": IoTDs, routes split by '|'
  const std::string first = routes.substr(0, routes.find_first_of(" |"));
  const std::string allButLast = second.substr(0, routesAt + routes.find_last_of(" |") + 1);
  ASSERT_NE(routes.find_first_of(" |"), std::string::npos) << second;
  for (const auto& [what, line] : std::vector<std::pair<std::string, std::string>>{
           {"lacks", allButLast + std::to_string(n)},  // the last IoTD replaced by one past the end
           {"twice", allButLast + first}}) {           // … by the first again
    std::string text;
    for (std::size_t k = 0; k < lines.size(); ++k) text += (k == 2 ? line : lines[k]) + "\n";
    const std::string damaged = out("imitation") + "/damaged.csv";
    io::writeTextFile(damaged, text);
    try {
      loadOrBuildLabels(config, damaged, progress);
      ADD_FAILURE() << what << ": a damaged label was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(damaged + ": line 3"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_EQ(io::readTextFile(damaged), text);
  }
}

TEST_F(TrainingTest, AModelTeachersLabelsAreItsOwnDecodesImprovedAndAFileOfAnotherTeacherIsRefused) {
  // Self-improvement: the teacher is a model file (an untrained tiny one under implied returns).
  Policy teacher = tinyImpliedPolicy(7);
  std::filesystem::create_directories(dir_);
  saveModel(teacher, out("teacher.pt"));
  auto configOf = [&](const std::string& decode, int iterations) {
    return readTrainingConfig(fmt::format(R"({{"model": {{"embedding_dim": 16, "heads": 2, "ff_dim": 32, "returns": "implied"}},
        "trainer": "imitation", "n_min": 12, "n_max": 12, "label_pool": 6, "pool_size": 6, "batch_size": 6, "seed": 5,
        "overrides": ["uav.storage_mb=4"], "teacher_model": "{}", "teacher_decode": "{}", "teacher_iterations": {}}})",
                                          out("teacher.pt"), decode, iterations),
                              "self.json");
  };
  std::ostringstream progress;
  const TrainingConfig decoded = configOf("multistart:4", 0), improved = configOf("multistart:4", 30);
  const std::vector<Label> plain = loadOrBuildLabels(decoded, out("decoded.csv"), progress);
  const std::vector<Label> better = loadOrBuildLabels(improved, out("improved.csv"), progress);
  ASSERT_EQ(plain.size(), 6u);
  ASSERT_EQ(better.size(), 6u);
  // Without search a label is the model's own decode (split, as an implied model plans), and
  // with label_tour decoded its tour is that decode's visiting order (the sweep's canonical tour
  // reorders the routes).
  TrainingConfig decodedTours = decoded;
  decodedTours.labelsPath = out("decoded.csv");
  decodedTours.labelTour = "decoded";
  const RunLabels run = loadRunLabels(decodedTours, out("run"), progress);
  ASSERT_EQ(run.labels.size(), 6u);
  std::size_t reordered = 0;
  for (std::size_t k = 0; k < plain.size(); ++k) {
    auto settings = generate::paperPreset();
    settings.n = 12;
    settings.uav.storageMb = 4.0;  // several routes
    const Scenario scenario = generate::generateScenario(settings, plain[k].seed);
    const ProblemData p(scenario);
    DecodeOptions options = parseDecode("multistart:4");
    options.seed = plain[k].seed;
    const Plan own = decodeBest(teacher, p, options, torch::kCPU);
    ASSERT_TRUE(verifyPlan(scenario, own).ok());
    EXPECT_NEAR(plain[k].teacherEnergyJ, evaluatePlan(p, own).totalEnergyJ, 1e-3);
    std::vector<std::size_t> visited;
    for (const Route& route : own.routes) visited.insert(visited.end(), route.iotds.begin(), route.iotds.end());
    EXPECT_EQ(run.labels[k].tour, visited);
    reordered += plain[k].tour != visited;
    EXPECT_EQ(better[k].seed, plain[k].seed);
    // The search starts from it and never makes it worse; over six labels it finds something.
    EXPECT_LE(better[k].teacherEnergyJ, plain[k].teacherEnergyJ + 1e-3);
  }
  EXPECT_GT(reordered, 0u) << "the canonical tours were the decoded orders already: the test shows nothing";
  double plainSum = 0.0, betterSum = 0.0;
  for (std::size_t k = 0; k < plain.size(); ++k) plainSum += plain[k].teacherEnergyJ, betterSum += better[k].teacherEnergyJ;
  EXPECT_LT(betterSum, plainSum);
  // The file remembers its teacher: another decode, budget or the savings teacher is refused and
  // the file left whole; the same teacher reads it.
  const std::string file = io::readTextFile(out("decoded.csv"));
  for (const TrainingConfig& other : {configOf("greedy", 0), improved, readTrainingConfig(R"({"trainer": "imitation", "n_min": 12,
        "n_max": 12, "label_pool": 6, "pool_size": 6, "batch_size": 6, "seed": 5, "overrides": ["uav.storage_mb=4"]})", "savings.json")}) {
    try {
      loadOrBuildLabels(other, out("decoded.csv"), progress);
      ADD_FAILURE() << "labels of another teacher were accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("teacher"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(io::readTextFile(out("decoded.csv")), file);
  EXPECT_EQ(loadOrBuildLabels(decoded, out("decoded.csv"), progress).size(), 6u);
  // A savings teacher's file is not a model's either.
  const TrainingConfig savings = readTrainingConfig(R"({"trainer": "imitation", "n_min": 12, "n_max": 12, "label_pool": 2,
      "pool_size": 2, "batch_size": 2, "seed": 5, "teacher_iterations": 5, "overrides": ["uav.storage_mb=4"]})", "savings.json");
  loadOrBuildLabels(savings, out("savings.csv"), progress);
  TrainingConfig model = decoded;
  model.labelPool = 2;
  model.poolSize = 2;
  EXPECT_THROW(loadOrBuildLabels(model, out("savings.csv"), progress), InputError);
  EXPECT_EQ(readTrainingConfig(writeTrainingConfig(decodedTours), "again.json").labelTour, "decoded");
  for (const char* bad : {R"({"trainer": "imitation", "label_tour": "decoded"})",
                          R"({"trainer": "imitation", "teacher_model": "m.pt", "label_orders": 4, "label_tour": "decoded"})",
                          R"({"trainer": "imitation", "teacher_model": "m.pt", "label_start": "likeliest", "label_tour": "decoded"})",
                          R"({"trainer": "imitation", "label_tour": "random"})", R"({"trainer": "tenma", "label_tour": "sweep"})"})
    EXPECT_THROW(readTrainingConfig(bad, "c.json"), InputError) << bad;
  // The config keys round-trip and are checked.
  const TrainingConfig again = readTrainingConfig(writeTrainingConfig(improved), "again.json");
  EXPECT_EQ(again.teacherModel, out("teacher.pt"));
  EXPECT_EQ(again.teacherDecode, "multistart:4");
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "teacher_decode": "greedy"})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "teacher_model": "m.pt", "teacher_decode": "sample:x"})", "c.json"),
               InputError);
}

TEST_F(TrainingTest, ImitationWithDaggerStillLearnsTheTeachersToursOnATinyFixedSet) {
  // Half of the loss from the expert along the policy's own greedy decodes, implied returns.
  TrainingConfig config = readTrainingConfig(
      R"({"model": {"embedding_dim": 32, "layers": 2, "heads": 4, "ff_dim": 64, "returns": "implied"}, "trainer": "imitation",
          "n_min": 10, "n_max": 10, "label_pool": 8, "teacher_iterations": 20, "pool_size": 8, "batch_size": 8, "dagger_weight": 0.5,
          "epochs": 80, "actor_lr": 3e-3, "lr_decay": 1.0, "seed": 3, "validation_size": 2, "validation_n": 10})",
      "dagger.json");
  std::ostringstream progress;
  Trainer run(config, out("dagger"), torch::kCPU, false);
  run.run(progress);
  const std::vector<Label> labels = loadOrBuildLabels(config, labelsFile(config, out("dagger")), progress);
  const auto [model, teacher] = greedyAndTeacherEnergy(run.model(), labels, 10);
  EXPECT_LT(model, 1.03 * teacher) << "model " << model << ", teacher " << teacher;
}

TEST_F(TrainingTest, LabelSourcesTrainOnSeveralPoolsAndKeepEachOnesHeldOutLabels) {
  std::filesystem::create_directories(dir_);
  auto source = [&](const std::string& name, int n, int pool, int heldout, int seed, const std::string& preset) {
    const std::string path = out(name + ".json");
    io::writeTextFile(path, fmt::format(R"({{"trainer": "imitation", "preset": "{}", "n_min": {}, "label_pool": {}, "heldout_labels": {},
        "pool_size": 1, "teacher_iterations": 5, "labels": "{}", "seed": {}}})", preset, n, pool, heldout, out(name + ".csv"), seed));
    return path;
  };
  const std::string small = source("small", 8, 6, 2, 5, "paper"), large = source("large", 12, 4, 1, 6, "paper");
  TrainingConfig config = readTrainingConfig(fmt::format(
      R"({{"model": {{"embedding_dim": 16, "layers": 1, "heads": 2, "ff_dim": 32}}, "trainer": "imitation", "label_sources": ["{}", "{}"],
          "pool_size": 7, "batch_size": 7, "epochs": 1, "seed": 3, "validation_size": 2, "validation_n": 10}})", small, large), "mixed.json");
  EXPECT_EQ(readTrainingConfig(writeTrainingConfig(config), "again.json").labelSources, config.labelSources);
  std::ostringstream progress;
  const RunLabels run = loadRunLabels(config, out("mixed"), progress);
  // Each pool is its own config's labels: their training labels first, then their held-out ones.
  const std::vector<Label> a = loadOrBuildLabels(readTrainingConfig(io::readTextFile(small), small), out("small.csv"), progress);
  const std::vector<Label> b = loadOrBuildLabels(readTrainingConfig(io::readTextFile(large), large), out("large.csv"), progress);
  ASSERT_EQ(run.labels.size(), 10u);
  EXPECT_EQ(run.trainable, 7u);
  const std::vector<const Label*> expected{&a[0], &a[1], &a[2], &a[3], &b[0], &b[1], &b[2], &a[4], &a[5], &b[3]};
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(run.labels[k].seed, expected[k]->seed) << k;
    EXPECT_EQ(run.labels[k].n, expected[k]->n) << k;
    EXPECT_EQ(run.labels[k].routes, expected[k]->routes) << k;
  }
  // One epoch trains on all 7 training labels and logs the held-out cross-entropy of the 3 others.
  Trainer trainer(config, out("mixed"), torch::kCPU, false);
  trainer.run(progress);
  std::istringstream log(io::readTextFile(out("mixed") + "/log.csv"));
  std::string header, row, field;
  std::getline(log, header);
  std::getline(log, row);
  std::istringstream fields(row);
  for (int k = 0; k < 12; ++k) std::getline(fields, field, ',');
  EXPECT_GT(std::stod(field), 0.0) << row;
  // pool_size beyond the sources' training labels is refused; so are a source of another preset,
  // a source that has label sources itself, and a pool of the run's own beside the sources.
  config.poolSize = 8;
  EXPECT_THROW(Trainer(config, out("too-many"), torch::kCPU, false).run(progress), InputError);
  config.poolSize = 7;
  config.labelSources = {small, source("field", 8, 4, 1, 7, "field")};
  try {
    loadRunLabels(config, out("mixed"), progress);
    ADD_FAILURE() << "a source of another preset was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("field.json: preset"), std::string::npos) << e.what();
  }
  io::writeTextFile(out("nested.json"), fmt::format(R"({{"trainer": "imitation", "label_sources": ["{}"]}})", small));
  config.labelSources = {out("nested.json")};
  EXPECT_THROW(loadRunLabels(config, out("mixed"), progress), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "label_sources": ["a.json"], "label_pool": 10})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "label_sources": []})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "tenma", "label_sources": ["a.json"]})", "c.json"), InputError);
}

TEST(ImitationBatches, GroupedBySizeEachFullBatchHoldsTheNearestSizesAndNoLabelIsLostOrAdded) {
  std::vector<Label> labels(23);
  Rng draw(4);
  for (Label& label : labels) label.n = 100 + static_cast<int>(draw.below(500));
  std::vector<std::size_t> order(labels.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = (i * 7) % order.size();  // a shuffled pool
  const std::vector<std::size_t> before = order;
  Rng rng(9);
  groupBatchesBySize(order, 20, labels, 6, rng);  // an epoch of 20 labels: 3 full batches and 2 more
  std::vector<std::size_t> epoch(order.begin(), order.begin() + 20), was(before.begin(), before.begin() + 20);
  std::sort(epoch.begin(), epoch.end());
  std::sort(was.begin(), was.end());
  EXPECT_EQ(epoch, was);
  EXPECT_TRUE(std::equal(order.begin() + 20, order.end(), before.begin() + 20));  // the rest untouched
  // Sorted by N, the epoch's labels are cut into 6, 6, 6 and 2: each batch is one run of that sort.
  std::vector<int> sizes;
  for (std::size_t k = 0; k < 20; ++k) sizes.push_back(labels[before[k]].n);
  std::sort(sizes.begin(), sizes.end());
  std::vector<std::vector<int>> runs{{sizes.begin(), sizes.begin() + 6}, {sizes.begin() + 6, sizes.begin() + 12},
                                     {sizes.begin() + 12, sizes.begin() + 18}};
  std::vector<std::vector<int>> batches;
  for (std::size_t b = 0; b < 3; ++b) {
    std::vector<int> batch;
    for (std::size_t k = 6 * b; k < 6 * b + 6; ++k) batch.push_back(labels[order[k]].n);
    std::sort(batch.begin(), batch.end());
    EXPECT_NE(std::find(runs.begin(), runs.end(), batch), runs.end()) << b;
    batches.push_back(batch);
  }
  EXPECT_EQ(labels[order[18]].n, sizes[18]);  // the partial batch is last
  EXPECT_EQ(labels[order[19]].n, sizes[19]);
  EXPECT_NE(batches, runs);  // the full batches' order is drawn, not ascending (seed 9)
}

TEST_F(TrainingTest, InitModelStartsFromATrainedModelsWeights) {
  TrainingConfig config = smoke();
  config.epochs = 1;
  std::ostringstream progress;
  Trainer first(config, out("first"), torch::kCPU, false);
  first.run(progress);
  config.initModel = out("first") + "/model.pt";
  Trainer second(config, out("second"), torch::kCPU, false);
  const auto a = first.model()->named_parameters(), b = second.model()->named_parameters();
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), *b.find(p.key()))) << p.key();
  // A model of another shape, or no model at all, is refused with the file named.
  config.model.embeddingDim = 8;
  EXPECT_THROW(Trainer(config, out("third"), torch::kCPU, false), InputError);
  config = smoke();
  config.initModel = out("none.pt");
  EXPECT_THROW(Trainer(config, out("fourth"), torch::kCPU, false), InputError);
}

TEST_F(TrainingTest, WarmUpRampsTheActorsFirstSteps) {
  TrainingConfig config = smoke();
  config.epochs = 1;
  config.poolSize = config.batchSize;  // one step
  auto largestMove = [&](int warmup, const std::string& name) {
    config.lrWarmupSteps = warmup;
    std::ostringstream progress;
    Trainer run(config, out(name), torch::kCPU, false);
    std::vector<torch::Tensor> before;
    for (const auto& p : run.model()->parameters()) before.push_back(p.detach().clone());
    run.run(progress);
    double most = 0.0;
    const auto after = run.model()->parameters();
    for (std::size_t i = 0; i < before.size(); ++i) most = std::max(most, (after[i] - before[i]).abs().max().item<double>());
    return most;
  };
  const double full = largestMove(0, "none");
  const double ramped = largestMove(1000, "ramped");
  EXPECT_GT(full, 0.5 * config.actorLr);  // Adam's first step moves weights by about lr
  EXPECT_LT(ramped, 0.01 * full);         // lr / 1000 on the first of 1000 warm-up steps
  EXPECT_GT(ramped, 0.0);
}

TEST_F(TrainingTest, TenmasBaselineStartsAtTheRealRewardOfTheGreedyPlan) {
  // Q_φ starts at 0: before any critic step the baseline is R_greedy itself (the paper's), so a
  // fresh critic cannot bias the first advantages of a trained actor.
  const TrainingConfig config = smoke();
  torch::manual_seed(7);
  Policy actor = makePolicy(config.model);
  std::vector<Scenario> scenarios;
  for (std::uint64_t k = 0; k < 3; ++k) {
    auto settings = generate::paperPreset();
    settings.n = 6 + 3 * k;
    scenarios.push_back(generate::generateScenario(settings, 40 + k));
  }
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  for (const auto& p : problems) pointers.push_back(&p);
  const InstanceBatch batch = makeBatch(pointers, config.model, torch::kCPU);
  const Encoding encoding = actor->encode(batch);
  const std::int64_t K = 2;
  Rng rng(3);
  const std::unique_ptr<DecodeSession> decodes = openDecoding(actor, batch, encoding);
  const Rollout sampled = decodes->decode({.samples = K, .rng = &rng, .record = true}), greedy = decodes->decode({});
  const Replay steps = replay(actor, batch, encoding, sampled.record, K);
  const torch::Tensor logProbability = steps.logProbability.sum(1);
  const torch::Tensor reward = (-sampled.flightMetres / batch.scale.repeat_interleave(K)).to(torch::kFloat32);
  const auto baseline = makeBaseline(config, actor->decoder->stateDim(), torch::kCPU);
  const BaselineOutput result = baseline->evaluate({actor, batch, encoding, K, sampled, steps, logProbability, reward, nullptr, *decodes});
  const double greedyReward = (-greedy.flightMetres / batch.scale).mean().item<double>();
  EXPECT_NEAR(result.baselineMean, greedyReward, 1e-5 * std::abs(greedyReward));
  EXPECT_GT(result.criticLoss.item<double>(), 0.0);  // it does have a residual to learn
}

TEST_F(TrainingTest, TenmaLowersTheGreedyValidationEnergyByTenPercent) {
  TrainingConfig config;
  config.model.embeddingDim = 32;
  config.model.layers = 2;
  config.model.heads = 4;
  config.model.feedForwardDim = 64;
  config.trainer = "tenma";
  config.minN = config.maxN = 20;
  config.poolSize = 512;
  config.batchSize = 64;
  config.epochs = 8;
  config.actorLr = config.criticLr = 1e-3;
  config.criticLayers = 1;
  config.seed = 3;
  config.validationSize = 32;
  config.validationN = 20;
  config.validationSeed = 5000;
  std::ostringstream progress;
  Trainer trainer(config, out("learn"), torch::kCPU, false);
  const EvaluationSummary before = evaluateModel(trainer.model(), "paper", 20, 32, 5000, DecodeOptions{}, torch::kCPU);
  trainer.run(progress);
  const EvaluationSummary after = evaluateModel(trainer.model(), "paper", 20, 32, 5000, DecodeOptions{}, torch::kCPU);
  EXPECT_LT(after.meanEnergyJ, 0.9 * before.meanEnergyJ) << progress.str();
}

TEST_F(TrainingTest, ImpliedReturnsImitationWithEquivalentToursLearnsAndLogsItsHeldOutLoss) {
  // The campaign's recipe in small: implied returns, the likeliest of 4 equivalent tours, the
  // square's symmetries, 4 held-out labels. The held-out cross-entropy is logged and falls, and
  // the model (its decodes split) comes near the teacher on its own labels.
  TrainingConfig config = readTrainingConfig(
      R"({"model": {"embedding_dim": 32, "layers": 2, "heads": 4, "ff_dim": 64, "returns": "implied"}, "trainer": "imitation",
          "n_min": 16, "n_max": 16, "label_pool": 12, "teacher_iterations": 20, "pool_size": 8, "batch_size": 8,
          "label_orders": 4, "label_symmetries": true, "heldout_labels": 4,
          "epochs": 60, "actor_lr": 3e-3, "lr_decay": 1.0, "seed": 5, "validation_size": 2, "validation_n": 16})",
      "implied.json");
  std::ostringstream progress;
  Trainer run(config, out("implied"), torch::kCPU, false);
  run.run(progress);
  std::istringstream log(io::readTextFile(out("implied") + "/log.csv"));
  std::string header, line;
  std::getline(log, header);
  ASSERT_EQ(header.substr(header.rfind(',') + 1), "heldout_loss");
  std::vector<double> heldout;
  while (std::getline(log, line)) heldout.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  ASSERT_EQ(heldout.size(), 60u);
  EXPECT_LT(heldout.back(), heldout.front() - 0.2) << heldout.front() << " → " << heldout.back();
  const std::vector<Label> labels = loadOrBuildLabels(config, labelsFile(config, out("implied")), progress);
  double model = 0.0, teacher = 0.0;
  for (std::size_t k = 0; k < 8; ++k) {  // the trained-on ones
    auto settings = generate::paperPreset();
    settings.n = 16;
    const Scenario scenario = generate::generateScenario(settings, labels[k].seed);
    const ProblemData p(scenario);
    const Plan plan = decodeBest(run.model(), p, {}, torch::kCPU);
    EXPECT_TRUE(verifyPlan(p.scenario(), plan).ok());
    model += evaluatePlan(p, plan).totalEnergyJ;
    teacher += labels[k].teacherEnergyJ;
  }
  EXPECT_LT(model, 1.08 * teacher) << "model " << model << ", teacher " << teacher;  // measured +5.9 %
}

TEST(ValidationCurve, AnEarlySpikeOfUpToThreeEpochsIsClippedAndSaidAndAnOrdinaryCurveIsNot) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("autowpt-curve-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto log = [](const std::vector<double>& energies) {
    std::string csv = "epoch,seconds,validation_energy_j\n";
    for (std::size_t k = 0; k < energies.size(); ++k) csv += fmt::format("{},1,{}\n", k + 1, energies[k]);
    return csv;
  };
  const std::string png = (dir / "curve.png").string();
  // A curve that falls steadily (by a tenth of what is left an epoch) is drawn whole.
  std::vector<double> falling;
  for (int k = 0; k < 30; ++k) falling.push_back(80000 + 100000 * std::pow(0.9, k));
  EXPECT_EQ(renderValidationCurve(log(falling), "t", png), "");
  EXPECT_EQ(io::readTextFile(png).substr(1, 3), "PNG");
  // The untrained first epoch far above the rest.
  EXPECT_EQ(renderValidationCurve(log({300000, 100000, 99000, 98000, 97000}), "t", png), "epoch 1 (300000 J) lies above the range drawn");
  // The first steps' spike at epoch 2 (gnn-tenma seed 16 of the trainers experiment drew its
  // last 50 epochs into a twentieth of the frame): epochs 1-2 are clipped.
  EXPECT_EQ(renderValidationCurve(log({184000, 243000, 158000, 149000, 122000, 110000, 100000, 97000, 96500}), "t", png),
            "epochs 1–2 (up to 243000 J) reach above the range drawn");
  // A spike later than epoch 3 is part of the curve.
  EXPECT_EQ(renderValidationCurve(log({100000, 99000, 98000, 97000, 300000, 96000, 95000}), "t", png), "");
  std::filesystem::remove_all(dir);
}

TEST(TrainingConfig, RefusesUnknownKeysAndBadValues) {
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "label_orders": 3})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "label_pool": 100, "pool_size": 80, "heldout_labels": 30})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "tenma", "label_symmetries": true})", "c.json"), InputError);
  const TrainingConfig imitation = readTrainingConfig(
      R"({"trainer": "imitation", "label_pool": 100, "pool_size": 80, "heldout_labels": 20, "label_orders": 8, "label_symmetries": true})", "c.json");
  const TrainingConfig again = readTrainingConfig(writeTrainingConfig(imitation), "again.json");
  EXPECT_EQ(again.heldoutLabels, 20);
  EXPECT_EQ(again.labelOrders, 8);
  EXPECT_TRUE(again.labelSymmetries);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "imitation", "label_start": "first"})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "tenma", "label_start": "likeliest"})", "c.json"), InputError);
  const TrainingConfig likeliest = readTrainingConfig(R"({"trainer": "imitation", "label_start": "likeliest", "batch_by_size": true})", "c.json");
  EXPECT_EQ(readTrainingConfig(writeTrainingConfig(likeliest), "again.json").labelStart, "likeliest");
  EXPECT_TRUE(readTrainingConfig(writeTrainingConfig(likeliest), "again.json").batchBySize);
  EXPECT_THROW(readTrainingConfig(R"({"epochs": 2, "colour": 1})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"trainer": "ppo"})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"n_min": 10, "n_max": 5})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"actor_lr": -1})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"model": {"heads": 3}})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"samples_per_instance": 0})", "c.json"), InputError);
  EXPECT_THROW(readTrainingConfig(R"({"lr_warmup_steps": -1})", "c.json"), InputError);
  EXPECT_EQ(readTrainingConfig(writeTrainingConfig(readTrainingConfig(R"({"lr_warmup_steps": 40})", "c.json")), "again.json").lrWarmupSteps, 40);
  const TrainingConfig c = readTrainingConfig(R"({"n_min": 50})", "c.json");
  EXPECT_EQ(c.maxN, 50);
  EXPECT_EQ(readTrainingConfig(writeTrainingConfig(c), "again.json").minN, 50);
  EXPECT_EQ(readTrainingConfig("{}", "c.json").actorLr, 1e-5);  // the paper's defaults
}

}  // namespace
}  // namespace autowpt::neural

namespace autowpt::neural {
namespace {

/// Runs a shell command line; its exit code and stderr.
std::pair<int, std::string> shell(const std::string& command, const std::string& errFile) {
  const int status = std::system((command + " 2> " + errFile).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, io::readTextFile(errFile)};
}

TEST(NeuralUsageEdgeCases, ASecondTrainingInAFolderInUseIsRefusedNamingTheFirst) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("autowpt-lock-run-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string config = (dir / "long.json").string(), run = (dir / "run").string();
  std::string text = io::readTextFile(AUTOWPT_SOURCE_DIR "/configs/smoke.json");
  text.replace(text.find("\"epochs\": 2"), 11, "\"epochs\": 100000");
  io::writeTextFile(config, text);
  const std::string binary = AUTOWPT_BINARY;
  // The first run trains (for good) in the background; the second, a resume, is refused.
  ASSERT_EQ(std::system((binary + " train --config " + config + " --out " + run + " > /dev/null 2>&1 & echo $! > " + (dir / "pid").string()).c_str()), 0);
  const std::string pid = io::readTextFile((dir / "pid").string()).substr(0, io::readTextFile((dir / "pid").string()).find('\n'));
  for (int k = 0; k < 200 && !std::filesystem::exists(run + "/checkpoint.pt"); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto [code, err] = shell(binary + " train --out " + run + " --resume > /dev/null", (dir / "err").string());
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find(run + ": is in use by another autowpt process (pid " + pid + ")"), std::string::npos) << err;
  // --force would have removed its files: refused the same way, and the files are still there.
  const auto [forced, forcedErr] = shell(binary + " train --config " + config + " --out " + run + " --force > /dev/null", (dir / "err").string());
  EXPECT_EQ(forced, 2) << forcedErr;
  EXPECT_TRUE(std::filesystem::exists(run + "/log.csv"));
  auto killAndWait = [](const std::string& which) {
    std::system(("kill -9 " + which + " 2> /dev/null").c_str());
    for (int k = 0; k < 100 && std::system(("kill -0 " + which + " 2> /dev/null").c_str()) == 0; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  };
  killAndWait(pid);
  // Killed, it leaves no stale lock: the run resumes (and is stopped again after 2 s).
  const std::string again = (dir / "again").string();
  std::system((binary + " train --out " + run + " --resume --epochs 100000 > /dev/null 2> " + (dir / "err2").string() +
               " & echo $! > " + again + "; sleep 2").c_str());
  killAndWait(io::readTextFile(again).substr(0, io::readTextFile(again).find('\n')));
  EXPECT_EQ(io::readTextFile((dir / "err2").string()).find("in use"), std::string::npos) << io::readTextFile((dir / "err2").string());
  std::filesystem::remove_all(dir);
}

TEST(NeuralUsageEdgeCases, ARunRefusedBeforeItsFirstEpochLeavesNothingBehind) {
  // The run's label file is being built by another process: the new run is refused, and its
  // folder holds no config.json or log.csv that would make `train` ask for a --resume that has
  // nothing to resume.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("autowpt-refused-run-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string config = (dir / "imitation.json").string(), run = (dir / "run").string(), labels = (dir / "labels.csv").string();
  std::string text = io::readTextFile(AUTOWPT_SOURCE_DIR "/configs/smoke.json");
  const std::string tenma = "\"trainer\": \"tenma\"";
  text.replace(text.find(tenma), tenma.size(), "\"trainer\": \"imitation\", \"label_pool\": 16, \"labels\": \"" + labels + "\"");
  io::writeTextFile(config, text);
  const std::string binary = AUTOWPT_BINARY;
  {
    const os::FileLock builder(labels + ".lock", labels);  // as a label builder holds it
    const auto [code, err] = shell(binary + " train --config " + config + " --out " + run + " --threads 1 > /dev/null", (dir / "err").string());
    EXPECT_EQ(code, 2) << err;
    EXPECT_NE(err.find("is in use by another autowpt process"), std::string::npos) << err;
    for (const char* name : {"config.json", "log.csv", "checkpoint.pt", "model.pt", "best.pt"})
      EXPECT_FALSE(std::filesystem::exists(run + "/" + name)) << name;
  }
  // Free again, the same command trains (no "pass --resume", no --force needed).
  const auto [code, err] = shell(binary + " train --config " + config + " --out " + run + " --threads 1 > /dev/null", (dir / "err").string());
  EXPECT_EQ(code, 0) << err;
  EXPECT_TRUE(std::filesystem::exists(run + "/checkpoint.pt"));
  std::filesystem::remove_all(dir);
}

TEST(NeuralUsageEdgeCases, ModelSetListsEveryKeyItTakesOnceAndSaysTheRange) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("autowpt-model-set-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string binary = AUTOWPT_BINARY, model = AUTOWPT_SOURCE_DIR "/models/atom-paper/model.pt";
  const std::string out = (dir / "b.pt").string(), err = (dir / "err").string();
  // --help names every key `model set` accepts, from the one list.
  std::system((binary + " model set --help > " + (dir / "help").string()).c_str());
  const std::string help = io::readTextFile((dir / "help").string());
  for (const planning::ChangeableModelKey& k : planning::kChangeableModelKeys) EXPECT_NE(help.find(std::string(k.key) + "="), std::string::npos) << k.key;
  for (const char* key : {"sparse_k", "sparse_from_n", "returns"}) EXPECT_NE(help.find(key), std::string::npos) << key;
  // A key given twice is refused, not last-wins.
  const auto [twice, twiceErr] = shell(binary + " model set " + model + " local_k=5 local_k=6 -o " + out, err);
  EXPECT_EQ(twice, 2) << twiceErr;
  EXPECT_NE(twiceErr.find("local_k: is given twice"), std::string::npos) << twiceErr;
  EXPECT_FALSE(std::filesystem::exists(out));
  // A whole number out of range says the range, not "must be an integer".
  const auto [big, bigErr] = shell(binary + " model set " + model + " local_k=1e9 -o " + out, err);
  EXPECT_EQ(big, 2) << bigErr;
  EXPECT_NE(bigErr.find("between 1 and 100000"), std::string::npos) << bigErr;
  const auto [fine, fineErr] = shell(binary + " model set " + model + " local_k=6 -o " + out + " > /dev/null", err);
  EXPECT_EQ(fine, 0) << fineErr;
  std::filesystem::remove_all(dir);
}

TEST(NeuralUsageEdgeCases, AnExperimentChecksItsModelsBeforePlanningAndBetaNoticesStayQuiet) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("autowpt-exp-check-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string config = (dir / "e.json").string(), out = (dir / "exp").string(), err = (dir / "err").string();
  io::writeTextFile(config, R"({"models": {"atom-msa-mean": "/nonexistent/model.pt"}})");
  const auto [code, message] = shell(std::string(AUTOWPT_BINARY) + " experiment attention --budget smoke --out " + out + " --config " + config + " > /dev/null", err);
  EXPECT_EQ(code, 2) << message;
  EXPECT_NE(message.find("/nonexistent/model.pt"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(out + "/cells/nearest/results.csv"));  // nothing was planned first
  // A max-pooling model (scatter_reduce, "in beta" in LibTorch 1.13) plans without that notice.
  ModelConfig c;
  c.embeddingDim = 16;
  c.heads = 2;
  c.feedForwardDim = 32;
  c.pooling = Pooling::Max;
  Policy model = makePolicy(c);
  saveModel(model, (dir / "max.pt").string());
  auto settings = generate::paperPreset();
  settings.n = 20;
  io::writeTextFile((dir / "s.json").string(), io::writeScenarioJson(generate::generateScenario(settings, 1)));
  const auto [planned, planErr] = shell(std::string(AUTOWPT_BINARY) + " plan " + (dir / "s.json").string() + " --solver atom --model " +
                                            (dir / "max.pt").string() + " -o /dev/null > /dev/null", err);
  EXPECT_EQ(planned, 0) << planErr;
  EXPECT_EQ(planErr.find("beta"), std::string::npos) << planErr;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace autowpt::neural
