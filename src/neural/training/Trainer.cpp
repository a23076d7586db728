#include "neural/training/Trainer.h"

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
#include "io/FileText.h"
#include "neural/Memory.h"
#include "neural/ModelFile.h"
#include "neural/training/RlBatch.h"
#include "system/InputError.h"

namespace autowpt::neural {

namespace {

/// Validation instances: fixed by the config, independent of training.
std::vector<Scenario> validationSet(const TrainingConfig& c) {
  std::vector<Scenario> set;
  if (c.validationSets.empty()) {
    const auto settings = presetAt(c.preset, c.overrides, c.validationN);
    for (int k = 0; k < c.validationSize; ++k) set.push_back(generate::generateScenario(settings, c.validationSeed + static_cast<std::uint64_t>(k)));
    return set;
  }
  for (std::size_t k = 0; k < c.validationSets.size(); ++k) {
    const auto [size, n] = c.validationSets[k];
    const auto settings = presetAt(c.preset, c.overrides, n);
    for (int i = 0; i < size; ++i)
      set.push_back(generate::generateScenario(settings, c.validationSeed + 100000 * k + static_cast<std::uint64_t>(i)));
  }
  return set;
}

void setLearningRate(torch::optim::Adam& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

}  // namespace

Trainer::Trainer(TrainingConfig config, std::string outDir, torch::Device device, bool resume, Communicator* ranks)
    : alone_(ranks ? nullptr : std::make_unique<Communicator>()),
      ranks_(ranks ? ranks : alone_.get()),
      config_(std::move(config)),
      outDir_(std::move(outDir)),
      device_(device),
      rng_(config_.seed) {
  keepFreedMemoryWarm();
  if (leader()) {
    std::error_code ec;
    std::filesystem::create_directories(outDir_, ec);
    if (ec) throw InputError(outDir_, "", "", "cannot be created: " + ec.message());
  }
  // Rank 0 reads the checkpoint and hands it to the others: ranks on other machines need no
  // copy of the run folder. An error there stops every rank with rank 0's message.
  std::string checkpoint;
  const std::string checkpointPath = outDir_ + "/checkpoint.pt";
  if (resume) {
    std::string shared;
    if (leader()) {
      try {
        shared = "ok\n" + readCheckpointBytes(checkpointPath);
      } catch (const InputError& e) {
        shared = std::string("error\n") + e.what();
        ranks_->shareFromRankZero(shared, "checkpoint");
        throw;
      }
    }
    shared = ranks_->shareFromRankZero(shared, "checkpoint");
    if (shared.rfind("error\n", 0) == 0) throw InputError(checkpointPath, "", "", "on rank 0: " + shared.substr(6));
    checkpoint = shared.substr(3);
    config_ = trainingConfigOfCheckpoint(checkpoint, checkpointPath);
  }
  if (ranks_->worldSize() > 1) {
    // Every rank needs rows in every batch (the last, shorter one included): a rank without
    // any would skip its baseline's update and the ranks' states would part.
    const int last = config_.poolSize % config_.batchSize;
    if (std::min(config_.batchSize, config_.poolSize) < ranks_->worldSize() || (last > 0 && last < ranks_->worldSize()))
      throw InputError("batch_size", "", std::to_string(config_.batchSize),
                       fmt::format("gives some of the {} ranks no instance in a batch (pool_size {}): every batch needs at "
                                   "least one instance per rank",
                                   ranks_->worldSize(), config_.poolSize));
  }
  validation_ = validationSet(config_);  // fixed for the whole run
  torch::manual_seed(config_.seed);      // the same initial weights on every rank
  actor_ = makePolicy(config_.model);
  actor_->to(device_);
  actorOptimizer_ = std::make_unique<torch::optim::Adam>(actor_->parameters(), torch::optim::AdamOptions(config_.actorLr));
  baseline_ = makeBaseline(config_, actor_->decoder->stateDim(), device_);
  if (!baseline_->parameters().empty())
    criticOptimizer_ = std::make_unique<torch::optim::Adam>(baseline_->parameters(), torch::optim::AdamOptions(config_.criticLr));
  if (config_.trainer == "imitation") imitation_ = std::make_unique<ImitationPool>(config_, outDir_, actor_, device_, rng_);
  if (resume) {
    loadCheckpoint(checkpoint);
  } else {
    if (!config_.initModel.empty()) startFrom(config_.initModel);
    if (leader()) {
      io::writeTextFile(outDir_ + "/config.json", writeTrainingConfig(config_));
      io::writeTextFile(outDir_ + "/log.csv", trainingLogHeader());
    }
  }
}

void Trainer::extendTo(int epochs) {
  if (epochs < epoch_)
    throw InputError("--epochs", "", std::to_string(epochs), fmt::format("is below the {} epochs this run has done", epoch_));
  config_.epochs = epochs;
  if (leader()) io::writeTextFile(outDir_ + "/config.json", writeTrainingConfig(config_));
}

int Trainer::epochsSinceBestValidation() const {
  const auto best = std::min_element(validationHistory_.begin(), validationHistory_.end());
  return epoch_ - (static_cast<int>(best - validationHistory_.begin()) + 1);
}

bool Trainer::validationIsFlat() const {
  if (config_.stopWhenFlat <= 0.0 || epoch_ < config_.stopWhenFlatFrom || validationHistory_.empty()) return false;
  return epochsSinceBestValidation() >= std::max(1, static_cast<int>(std::ceil(config_.stopWhenFlat * epoch_)));
}

void Trainer::run(std::ostream& progress, int maxEpochs) {
  for (int done = 0; epoch_ < config_.epochs && (maxEpochs < 0 || done < maxEpochs); ++done) {
    EpochSummary summary = trainEpoch(progress);
    ++epoch_;
    checkRanksAgree(*ranks_, actor_->parameters(), epoch_);
    if (leader()) validateAndSave(summary, progress);
    if (config_.stopWhenFlat <= 0.0) continue;
    // Rank 0 alone validates: its verdict on stopping is every rank's.
    const bool flat = ranks_->shareFromRankZero(leader() && validationIsFlat() ? "1" : "0", fmt::format("flat-{}", epoch_)) == "1";
    if (!flat) continue;
    config_.epochs = epoch_;  // the cap becomes the run's length: a resume has nothing left to do
    if (leader()) {
      io::writeTextFile(outDir_ + "/config.json", writeTrainingConfig(config_));
      saveCheckpoint();
      progress << fmt::format("validation has not improved for {} of {} epochs (stop_when_flat {:g}): the run ends here\n",
                              epochsSinceBestValidation(), epoch_, config_.stopWhenFlat)
               << std::flush;
    }
    break;
  }
}

void Trainer::validateAndSave(EpochSummary& summary, std::ostream& progress) {
  validate(summary);
  // best.pt: the epoch the config's selection names (its criterion kept in the checkpoint).
  validationHistory_.push_back(summary.validationEnergyJ);
  double criterion = summary.validationEnergyJ;  // "best"
  if (config_.selection == "last") criterion = -static_cast<double>(epoch_);
  if (config_.selection == "average5") {
    const std::size_t window = std::min<std::size_t>(5, validationHistory_.size());
    criterion = 0.0;
    for (std::size_t k = validationHistory_.size() - window; k < validationHistory_.size(); ++k) criterion += validationHistory_[k] / window;
    if (window < 5) criterion = INFINITY;  // no full window yet: the first five epochs cannot be chosen alone
  }
  if (criterion < bestValidation_ || (bestValidation_ == INFINITY && epoch_ == 1)) {
    bestValidation_ = criterion;
    saveModel(actor_, outDir_ + "/best.pt");
  }
  saveModel(actor_, outDir_ + "/model.pt");
  // The log row first: a crash between the two leaves a row ahead of the checkpoint, which
  // --resume drops, rather than a checkpoint ahead of the log, whose row would be lost.
  appendLog(summary);
  saveCheckpoint();
  progress << fmt::format("epoch {}/{}: reward {:.4f}, baseline {:.4f}, actor loss {:.4g}, critic loss {:.4g}, "
                          "validation {:.1f} J with {:.2f} UAVs, {:.1f} s{}\n",
                          summary.epoch, config_.epochs, summary.meanReward, summary.meanBaseline, summary.actorLoss,
                          summary.criticLoss, summary.validationEnergyJ, summary.validationUavs, summary.seconds,
                          summary.skippedSteps ? fmt::format(", {} non-finite steps skipped", summary.skippedSteps) : "")
           << std::flush;  // every line out at once, even into a pipe or a file
}

EpochSummary Trainer::trainEpoch(std::ostream& progress) {
  const auto start = Clock::now();
  EpochSummary s;
  s.epoch = epoch_ + 1;
  const double decay = std::pow(config_.lrDecay, epoch_);
  s.actorLr = config_.actorLr * decay;
  if (criticOptimizer_) setLearningRate(*criticOptimizer_, config_.criticLr * decay);
  actor_->train();

  const int batches = (config_.poolSize + config_.batchSize - 1) / config_.batchSize;
  if (imitation_) imitation_->drawEpochOrder(progress);
  // The ETA counts from the first batch: the first epoch loads (or builds) the labels above, which
  // took minutes at N 400-600 and made its estimates 2 h for an epoch of 12 minutes.
  EpochProgress bar(progress, ::isatty(STDOUT_FILENO) && &progress == &std::cout, s.epoch, batches, start);
  int steps = 0;
  for (int k = 0; k < batches; ++k) {
    // The actor's rate: the epoch's decayed rate, ramped up over the run's first steps. A fresh
    // Adam's first steps are full-size whatever the gradient's noise, which knocks a trained
    // actor (init_model) off its optimum. The step index is this run's, also after --resume.
    const long step = static_cast<long>(epoch_) * batches + k;
    const double warmUp = step < config_.lrWarmupSteps ? static_cast<double>(step + 1) / config_.lrWarmupSteps : 1.0;
    setLearningRate(*actorOptimizer_, s.actorLr * warmUp);
    const int size = std::min(config_.batchSize, config_.poolSize - k * config_.batchSize);
    torch::Tensor reward;  // (rows,) what the log reports as the reward
    const auto [first, last] = shardOf(size, ranks_->rank(), ranks_->worldSize());  // this rank's instances
    const BaselineOutput out = imitation_ ? imitation_->batchLoss(k, first, last, reward)
                                          : rlBatchLoss({actor_, *baseline_, config_, *ranks_, device_, epoch_, k, first, last}, reward);
    const double share = static_cast<double>(last - first) / size;  // this rank's part of the global batch

    const double actorLoss = out.actorLoss.item<double>();
    const double criticLoss = out.criticLoss.defined() ? out.criticLoss.item<double>() : 0.0;
    const bool finite = std::isfinite(actorLoss) && std::isfinite(criticLoss);
    actorOptimizer_->zero_grad();
    if (criticOptimizer_) criticOptimizer_->zero_grad();
    if (finite) {
      if (criticOptimizer_ && out.criticLoss.defined()) out.criticLoss.backward();
      out.actorLoss.backward();
    }
    // Every rank learns whether any had a non-finite loss, so all skip the same steps.
    // The ranks sum the actor's and the baseline's gradients (one process: nothing to gather).
    std::vector<torch::Tensor> parameters;
    if (ranks_->worldSize() > 1) {
      parameters = actor_->parameters();
      for (const torch::Tensor& p : baseline_->parameters()) parameters.push_back(p);
    }
    const std::vector<double> summed = sumStepOverRanks(
        *ranks_, parameters, share, {reward.mean().item<double>() * share, out.baselineMean * share, actorLoss * share, criticLoss * share, finite ? 0.0 : 1.0});
    double norm = 0.0;
    if (summed[4] == 0.0) {
      if (criticOptimizer_ && out.criticLoss.defined()) {
        torch::nn::utils::clip_grad_norm_(baseline_->parameters(), config_.gradClip);
        criticOptimizer_->step();
      }
      norm = torch::nn::utils::clip_grad_norm_(actor_->parameters(), config_.gradClip);
      if (std::isfinite(norm)) actorOptimizer_->step();
    }
    if (summed[4] != 0.0 || !std::isfinite(norm)) {
      ++s.skippedSteps;
      actorOptimizer_->zero_grad();
    } else {
      ++steps;
      s.actorLoss += summed[2];
      s.criticLoss += summed[3];
      s.gradNorm += norm;
    }
    s.meanReward += summed[0] / batches;
    s.meanBaseline += summed[1] / batches;
    bar.batchDone(k, summed[0], summed[2]);
  }
  bar.finish();
  if (steps > 0) {
    s.actorLoss /= steps;
    s.criticLoss /= steps;
    s.gradNorm /= steps;
  }
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return s;
}

void Trainer::validate(EpochSummary& s) {
  const EvaluationSummary v = evaluateModel(actor_, validation_, DecodeOptions{}, device_);
  s.validationEnergyJ = v.meanEnergyJ;
  s.validationUavs = v.meanUavs;
  if (imitation_ && imitation_->hasHeldOut()) s.heldoutLoss = imitation_->heldOutLoss();
}

void Trainer::startFrom(const std::string& path) {
  // Fine-tuning: the weights of a trained model (same model config), fresh optimizer state.
  const Policy init = loadModel(path, device_);
  // Decode-time options (forced returns, neighbour attention, the local term's initial weight)
  // do not change the weights' shapes: a model with other ones may start a run.
  ModelConfig initConfig = init->config();
  initConfig.returns = config_.model.returns;
  initConfig.sparseK = config_.model.sparseK;
  initConfig.sparseFromN = config_.model.sparseFromN;
  initConfig.localWeight = config_.model.localWeight;
  // return_context may be added: its map starts at zero, so the run starts from the model's plans.
  const bool addsReturnContext = config_.model.returnContext && !initConfig.returnContext;
  initConfig.returnContext = config_.model.returnContext;
  if (!(initConfig == config_.model))
    throw InputError(path, "autowpt.config", "", "differs from the training config's model (init_model needs the same model)");
  torch::NoGradGuard noGrad;
  const auto source = init->named_parameters();
  for (auto& p : actor_->named_parameters()) {
    const torch::Tensor* from = source.find(p.key());
    if (!from && addsReturnContext && p.key().find("return_context") != std::string::npos) continue;  // zero, as built
    if (!from) throw InputError(path, p.key(), "", "is missing from the init_model");
    p.value().copy_(*from);
  }
}

void Trainer::saveCheckpoint() const {
  torch::serialize::OutputArchive archive, model, actorOptimizer;
  actor_->save(model);
  archive.write("model", model);
  actorOptimizer_->save(actorOptimizer);
  archive.write("actor_optimizer", actorOptimizer);
  if (criticOptimizer_) {
    torch::serialize::OutputArchive criticOptimizer;
    criticOptimizer_->save(criticOptimizer);
    archive.write("critic_optimizer", criticOptimizer);
  }
  baseline_->save(archive);
  archive.write("training.config", c10::IValue(writeTrainingConfig(config_)));
  archive.write("training.epoch", torch::tensor({static_cast<std::int64_t>(epoch_)}, torch::kInt64));
  archive.write("training.rng", c10::IValue(rng_.state()));
  archive.write("training.best", torch::tensor({bestValidation_}, torch::kFloat64));
  std::ostringstream bytes;
  archive.save_to(bytes);
  io::writeTextFile(outDir_ + "/checkpoint.pt", bytes.str());  // atomic: a crash leaves the previous checkpoint
}

void Trainer::loadCheckpoint(const std::string& bytes) {
  const std::string path = outDir_ + "/checkpoint.pt";
  torch::serialize::InputArchive archive, model, actorOptimizer;
  try {
    archive.load_from(bytes.data(), bytes.size(), device_);
    archive.read("model", model);
    actor_->load(model);
    archive.read("actor_optimizer", actorOptimizer);
    actorOptimizer_->load(actorOptimizer);
    if (criticOptimizer_) {
      torch::serialize::InputArchive criticOptimizer;
      archive.read("critic_optimizer", criticOptimizer);
      criticOptimizer_->load(criticOptimizer);
    }
    baseline_->load(archive);
    torch::Tensor epoch, best;
    c10::IValue rng;
    archive.read("training.epoch", epoch);
    archive.read("training.best", best);
    archive.read("training.rng", rng);
    epoch_ = static_cast<int>(epoch.item<std::int64_t>());
    bestValidation_ = best.item<double>();
    rng_.setState(rng.toStringRef());
  } catch (const c10::Error& e) {
    throw InputError(path, "", "", std::string("is not a usable checkpoint (") + e.what_without_backtrace() + ")");
  }
  if (!leader()) return;
  // Log rows of epochs after the checkpoint (written before a crash) are dropped.
  std::istringstream rows(io::readTextFile(outDir_ + "/log.csv"));
  std::string kept, line, header;
  for (int row = -1; std::getline(rows, line) && row < epoch_; ++row) {
    kept += line + "\n";
    // The validation figures so far, for the selection's moving window.
    if (row < 0) header = line;
    else validationHistory_.push_back(logField(header, line, "validation_energy_j"));
  }
  io::writeTextFile(outDir_ + "/log.csv", kept);
}

void Trainer::appendLog(const EpochSummary& s) const {
  {
    std::ofstream log(outDir_ + "/log.csv", std::ios::app);
    log << trainingLogRow(s);
  }
  // The validation curve so far, from the log itself (so a resumed run draws every epoch).
  renderValidationCurve(io::readTextFile(outDir_ + "/log.csv"), fmt::format("validation energy per epoch ({}, {})", config_.trainer, config_.preset),
                        outDir_ + "/validation.png", {validationDescription(config_), config_.selection, 0.0, ""});
}

}  // namespace autowpt::neural
