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
#include "io/Csv.h"
#include "io/FileText.h"
#include "neural/training/Imitation.h"
#include "neural/Memory.h"
#include "neural/ModelFile.h"
#include "render/LineChart.h"
#include "search/Improver.h"
#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt::neural {

namespace {

using Clock = std::chrono::steady_clock;

generate::GeneratorSettings presetWith(const std::string& preset, const std::vector<std::string>& overrides, int n) {
  generate::GeneratorSettings settings = generate::presetByName(preset);
  generate::applyOverrides(settings, overrides);
  settings.n = static_cast<std::size_t>(n);
  return settings;
}

/// Validation instances: fixed by the config, independent of training.
std::vector<Scenario> validationSet(const TrainingConfig& c) {
  std::vector<Scenario> set;
  if (c.validationSets.empty()) {
    const auto settings = presetWith(c.preset, c.overrides, c.validationN);
    for (int k = 0; k < c.validationSize; ++k) set.push_back(generate::generateScenario(settings, c.validationSeed + static_cast<std::uint64_t>(k)));
    return set;
  }
  for (std::size_t k = 0; k < c.validationSets.size(); ++k) {
    const auto [size, n] = c.validationSets[k];
    const auto settings = presetWith(c.preset, c.overrides, n);
    for (int i = 0; i < size; ++i)
      set.push_back(generate::generateScenario(settings, c.validationSeed + 100000 * k + static_cast<std::uint64_t>(i)));
  }
  return set;
}

void setLearningRate(torch::optim::Adam& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

/// SplitMix64's finaliser: a well-mixed 64-bit function of x.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// The seed of one stream of a run: batch `batch` of epoch `epoch`, `item` 0 for what the
/// whole batch shares (its N, its UAV), i + 1 for its instance i.
std::uint64_t streamSeed(std::uint64_t seed, int epoch, int batch, int item) {
  return mix(mix(mix(mix(seed) ^ static_cast<std::uint64_t>(epoch)) ^ static_cast<std::uint64_t>(batch)) ^ static_cast<std::uint64_t>(item));
}

const char* kLogHeader =
    "epoch,seconds,actor_lr,mean_reward,baseline,actor_loss,critic_loss,grad_norm,skipped_steps,validation_energy_j,validation_uavs,"
    "heldout_loss\n";

/// Field `column` (named in the log's header) of one log row; logs written before a column
/// existed lack it (NaN). Columns are found by name, so either layout resumes.
double logField(const std::string& header, const std::string& row, const std::string& column) {
  const std::vector<std::string> names = io::splitPlainCsv(header), fields = io::splitPlainCsv(row);
  for (std::size_t k = 0; k < names.size() && k < fields.size(); ++k)
    if (names[k] == column) return std::stod(fields[k]);
  return NAN;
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
  if (resume) {
    loadCheckpoint(checkpoint);
  } else {
    if (!config_.initModel.empty()) startFrom(config_.initModel);
    if (leader()) {
      io::writeTextFile(outDir_ + "/config.json", writeTrainingConfig(config_));
      io::writeTextFile(outDir_ + "/log.csv", kLogHeader);
    }
  }
}

std::string readCheckpointBytes(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, "", "", "does not exist: nothing to resume");
  return io::readTextFile(path);
}

TrainingConfig trainingConfigOfCheckpoint(const std::string& bytes, const std::string& source) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(bytes.data(), bytes.size(), torch::kCPU);
  } catch (const c10::Error& e) {
    throw InputError(source, "", "", std::string("is not a readable checkpoint (") + e.what_without_backtrace() + ")");
  }
  c10::IValue stored;
  if (!archive.try_read("training.config", stored) || !stored.isString()) throw InputError(source, "training.config", "", "is missing");
  return readTrainingConfig(stored.toStringRef(), source + " (config)");
}

TrainingConfig storedTrainingConfig(const std::string& outDir) {
  const std::string checkpoint = outDir + "/checkpoint.pt";
  return trainingConfigOfCheckpoint(readCheckpointBytes(checkpoint), checkpoint);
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
    checkRanksAgree();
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

BaselineOutput Trainer::policyLoss(int batchIndex, int first, int last, torch::Tensor& reward) {
  // What the whole batch shares, from its own stream (the same on every rank).
  Rng shared(streamSeed(config_.seed, epoch_, batchIndex, 0));
  const int n = config_.minN + static_cast<int>(shared.below(static_cast<std::uint64_t>(config_.maxN - config_.minN + 1)));
  auto settings = presetWith(config_.preset, config_.overrides, n);
  // Varied UAVs, one draw per batch (drawn only when asked, so other runs keep their streams).
  if (config_.batteryMaxMah > 0.0)
    settings.uav.batteryMah = config_.batteryMinMah + (config_.batteryMaxMah - config_.batteryMinMah) * shared.uniform();
  if (config_.storageSpread > 0.0) settings.uav.storageMb *= 1.0 + config_.storageSpread * (2.0 * shared.uniform() - 1.0);
  // This rank's instances of the global batch, each with its own stream: the instance, its
  // multi-start IoTDs and its samples.
  std::vector<Rng> instanceRngs;
  std::vector<Scenario> scenarios;
  for (int i = first; i < last; ++i) {
    instanceRngs.emplace_back(streamSeed(config_.seed, epoch_, batchIndex, i + 1));
    scenarios.push_back(generate::generateScenario(settings, instanceRngs.back().next()));
  }
  const int size = last - first;
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  for (const auto& p : problems) pointers.push_back(&p);
  const InstanceBatch batch = makeBatch(pointers, config_.model, device_);

  // Each instance is encoded once and sampled K times (rows b·K + k): the encoder, most of a
  // step's work, is shared by the K plans.
  // With multi-start, the K rows of an instance start at K distinct IoTDs (rows b·K + k): drawn at
  // random, or the K the policy rates highest at the first step (start_choice top).
  const std::int64_t K = config_.starts > 0 ? std::max<std::int64_t>(1, std::min<std::int64_t>(n, config_.starts))
                                            : config_.samplesPerInstance;
  const Encoding encoding = actor_->encode(batch);
  std::vector<std::int64_t> starts;
  if (config_.starts > 0 && config_.startChoice == "top") {
    torch::NoGradGuard noGrad;
    const Encoding fixed{encoding.nodes.detach(), encoding.graph.detach()};
    const std::vector<std::vector<std::int64_t>> top = firstStepRankings(actor_, batch, fixed, static_cast<int>(K));
    for (int b = 0; b < size && n > 0; ++b) {
      starts.insert(starts.end(), top[static_cast<std::size_t>(b)].begin(), top[static_cast<std::size_t>(b)].end());
      starts.resize(static_cast<std::size_t>((b + 1) * K), top[static_cast<std::size_t>(b)].front());  // fewer allowed than K: the best again
    }
  } else if (config_.starts > 0) {
    std::vector<std::int64_t> nodes(static_cast<std::size_t>(n));
    for (int b = 0; b < size && n > 0; ++b) {
      for (std::int64_t i = 0; i < n; ++i) nodes[static_cast<std::size_t>(i)] = i + 1;
      for (std::int64_t k = 0; k < K; ++k) {  // a partial Fisher–Yates shuffle
        const auto pick = k + static_cast<std::int64_t>(instanceRngs[static_cast<std::size_t>(b)].below(static_cast<std::uint64_t>(n - k)));
        std::swap(nodes[static_cast<std::size_t>(k)], nodes[static_cast<std::size_t>(pick)]);
        starts.push_back(nodes[static_cast<std::size_t>(k)]);
      }
    }
  }
  if (config_.starts > 0 && n == 0) starts.assign(static_cast<std::size_t>(size * K), -1);  // nothing to start at
  const std::vector<std::int64_t>* forced = starts.empty() ? nullptr : &starts;
  // Sample without gradients (the fast path where it can), then recompute every step's
  // log-probability in one batched pass: the same gradient as back-propagating through the
  // step loop, far less autograd work.
  const Encoding fixed{encoding.nodes.detach(), encoding.graph.detach()};
  // One session: the samples and tenma's greedy references decode on one path, from the same
  // projected keys.
  const std::unique_ptr<DecodeSession> decodes = openDecoding(actor_, batch, fixed);
  const Rollout sampled = decodes->decode({.samples = K, .instanceRngs = &instanceRngs, .forcedFirst = forced, .record = true});
  const Replay perStep = replay(actor_, batch, encoding, sampled.record, K);
  // A forced first step was not the policy's choice: it takes no part in the gradient.
  const torch::Tensor logProbability =
      forced ? perStep.logProbability.narrow(1, 1, std::max<std::int64_t>(0, perStep.logProbability.size(1) - 1)).sum(1)
             : perStep.logProbability.sum(1);
  reward = planReward(batch, sampled.flightMetres, K);
  // The global batch's mean reward (reinforce's moving average follows it): one process's own.
  double meanReward = reward.mean().item<double>();
  if (ranks_->worldSize() > 1 && config_.trainer == "reinforce") {
    std::vector<torch::Tensor> sum{torch::tensor({meanReward * size, static_cast<double>(size)}, torch::kFloat64)};
    ranks_->allReduceSum(sum);
    meanReward = sum[0][0].item<double>() / sum[0][1].item<double>();
  }
  return baseline_->evaluate({actor_, batch, encoding, K, sampled, perStep, logProbability, reward, forced, *decodes, meanReward});
}

void Trainer::drawLabelOrder(std::ostream& progress) {
  if (labels_.empty()) {
    RunLabels run = loadRunLabels(config_, outDir_, progress);
    labels_ = std::move(run.labels);
    trainableLabels_ = run.trainable;
  }
  // This epoch's pool: pool_size labels in an order drawn from the run's generator (never the
  // held-out ones at the end).
  labelOrder_.resize(trainableLabels_);
  for (std::size_t i = 0; i < labelOrder_.size(); ++i) labelOrder_[i] = i;
  for (std::size_t i = 0; i + 1 < labelOrder_.size(); ++i)
    std::swap(labelOrder_[i], labelOrder_[i + static_cast<std::size_t>(rng_.below(labelOrder_.size() - i))]);
  if (static_cast<int>(labelOrder_.size()) < config_.poolSize)
    throw InputError("pool_size", "", std::to_string(config_.poolSize),
                     fmt::format("is larger than the {} training labels: imitation draws each epoch from them", trainableLabels_));
  if (config_.batchBySize)
    groupBatchesBySize(labelOrder_, static_cast<std::size_t>(config_.poolSize), labels_, static_cast<std::size_t>(config_.batchSize), rng_);
}

TourLikelihood Trainer::labelLikelihood(const std::vector<const Label*>& labels, bool augment) {
  std::vector<Scenario> scenarios;
  for (const Label* label : labels)
    scenarios.push_back(generate::generateScenario(presetWith(config_.preset, config_.overrides, label->n), label->seed));
  std::vector<ProblemData> problems(scenarios.begin(), scenarios.end());
  std::vector<const ProblemData*> pointers;
  for (const auto& p : problems) pointers.push_back(&p);
  std::vector<SquareTransform> views;
  if (augment && config_.labelSymmetries)
    for (std::size_t b = 0; b < labels.size(); ++b) views.push_back(SquareTransform::fromIndex(static_cast<int>(rng_.below(8))));
  // The expert along the policy's own decodes in training only: the held-out loss stays the teacher's.
  return tourLikelihood(actor_, pointers, labels, config_.labelOrders, config_.labelStart == "likeliest",
                        /*rollouts=*/augment && config_.daggerWeight > 0.0, views, device_,
                        config_.labelReturns == "teacher" ? std::optional<double>(config_.returnWeight) : std::nullopt);
}

BaselineOutput Trainer::imitationLoss(int batchIndex, int first, int last, torch::Tensor& reward) {
  // The labelled instances of this batch, in the epoch's shuffled order.
  std::vector<const Label*> labels;
  for (int b = first; b < last; ++b) labels.push_back(&labels_[labelOrder_[static_cast<std::size_t>(batchIndex * config_.batchSize + b)]]);
  const TourLikelihood l = labelLikelihood(labels, /*augment=*/true);
  const torch::Tensor teacher = l.teacher.sum() / std::max(1.0, l.teacherSteps);  // per IoTD step
  reward = teacher.detach().reshape({1});  // mean_reward in the log: the teacher's tours, as without DAgger
  BaselineOutput out;
  out.actorLoss = -teacher;
  if (l.rollout.defined())
    out.actorLoss = -(1.0 - config_.daggerWeight) * teacher - config_.daggerWeight * l.rollout.sum() / std::max(1.0, l.rolloutSteps);
  return out;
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
  if (config_.trainer == "imitation") drawLabelOrder(progress);
  // The ETA counts from the first batch: the first epoch loads (or builds) the labels above, which
  // took minutes at N 400-600 and made its estimates 2 h for an epoch of 12 minutes.
  const auto batchesStart = Clock::now();
  const bool terminal = ::isatty(STDOUT_FILENO) && &progress == &std::cout;
  auto lastLine = start;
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
    const BaselineOutput out = config_.trainer == "imitation" ? imitationLoss(k, first, last, reward) : policyLoss(k, first, last, reward);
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
    const std::vector<double> summed = synchroniseStep(
        share, {reward.mean().item<double>() * share, out.baselineMean * share, actorLoss * share, criticLoss * share, finite ? 0.0 : 1.0});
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
    showProgress(progress, terminal, s.epoch, k, batches, batchesStart, lastLine, summed[0], summed[2]);
  }
  if (terminal) progress << "\n";
  if (steps > 0) {
    s.actorLoss /= steps;
    s.criticLoss /= steps;
    s.gradNorm /= steps;
  }
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return s;
}

void Trainer::showProgress(std::ostream& progress, bool terminal, int epoch, int batch, int batches, Clock::time_point start,
                           Clock::time_point& lastLine, double reward, double loss) const {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  const double eta = elapsed / (batch + 1) * (batches - batch - 1);
  if (terminal) {
    const int width = 30, filled = width * (batch + 1) / batches;
    progress << fmt::format("\repoch {} [{}{}] {}/{} reward {:.4f} loss {:.4g} ETA {:.0f} s   ", epoch,
                            std::string(static_cast<std::size_t>(filled), '#'), std::string(static_cast<std::size_t>(width - filled), '.'),
                            batch + 1, batches, reward, loss, eta)
             << std::flush;
  } else if (std::chrono::duration<double>(Clock::now() - lastLine).count() >= 30.0 && batch + 1 < batches) {
    // Redirected output gets a plain line now and then, so a long epoch is never silent.
    lastLine = Clock::now();
    progress << fmt::format("epoch {}: batch {}/{}, ETA {:.0f} s\n", epoch, batch + 1, batches, eta) << std::flush;
  }
}

std::vector<double> Trainer::synchroniseStep(double share, std::vector<double> figures) {
  if (ranks_->worldSize() == 1) return figures;  // one process: its gradients are the batch's
  std::vector<torch::Tensor> parameters = actor_->parameters();
  for (const torch::Tensor& p : baseline_->parameters()) parameters.push_back(p);
  // One flat buffer of every gradient, weighted by this rank's share (zero after a non-finite
  // loss), and the step's figures beside it: two tensors summed over the ranks.
  const bool finite = figures.back() == 0.0;
  std::vector<torch::Tensor> flat;
  for (torch::Tensor& p : parameters) {
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    flat.push_back(finite ? p.grad().reshape({-1}) * share : torch::zeros({p.numel()}, p.options()));
  }
  std::vector<torch::Tensor> buffers{torch::cat(flat), torch::tensor(figures, torch::kFloat64)};
  ranks_->allReduceSum(buffers);
  std::int64_t offset = 0;
  for (torch::Tensor& p : parameters) {
    p.mutable_grad().copy_(buffers[0].narrow(0, offset, p.numel()).view_as(p));
    offset += p.numel();
  }
  std::vector<double> summed(figures.size());
  for (std::size_t i = 0; i < summed.size(); ++i) summed[i] = buffers[1][static_cast<std::int64_t>(i)].item<double>();
  return summed;
}

void Trainer::checkRanksAgree() {
  if (ranks_->worldSize() == 1) return;
  // Each rank's weight checksum c, and c²: the ranks agree when W·Σc² = (Σc)², i.e. every c is the same.
  torch::NoGradGuard noGrad;
  double c = 0.0;
  for (const torch::Tensor& p : actor_->parameters()) {
    const torch::Tensor wide = p.to(torch::kFloat64);
    c += wide.square().sum().item<double>() + wide.sum().item<double>();
  }
  std::vector<torch::Tensor> sums{torch::tensor({c, c * c}, torch::kFloat64)};
  ranks_->allReduceSum(sums);
  const double W = ranks_->worldSize(), total = sums[0][0].item<double>(), squares = sums[0][1].item<double>();
  if (W * squares - total * total > 1e-12 * (W * squares + 1.0))
    throw std::logic_error(fmt::format("rank {}: the ranks' weights differ after epoch {} (a bug: please report it)", ranks_->rank(), epoch_));
}

void Trainer::validate(EpochSummary& s) {
  const EvaluationSummary v = evaluateModel(actor_, validation_, DecodeOptions{}, device_);
  s.validationEnergyJ = v.meanEnergyJ;
  s.validationUavs = v.meanUavs;
  if (config_.trainer != "imitation" || trainableLabels_ == labels_.size()) return;
  // The held-out labels' cross-entropy per IoTD step, the loss the run trains (no symmetry).
  torch::NoGradGuard noGrad;
  actor_->eval();
  double sum = 0.0, steps = 0.0;
  for (std::size_t k = trainableLabels_; k < labels_.size();) {
    std::vector<const Label*> batch;
    for (; k < labels_.size() && batch.size() < static_cast<std::size_t>(config_.batchSize); ++k) batch.push_back(&labels_[k]);
    const TourLikelihood part = labelLikelihood(batch, /*augment=*/false);
    sum += part.teacher.sum().item<double>();
    steps += part.teacherSteps;
  }
  s.heldoutLoss = -sum / std::max(1.0, steps);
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
    log << fmt::format("{},{:.3f},{:.6g},{:.6f},{:.6f},{:.6g},{:.6g},{:.6g},{},{:.3f},{:.3f},{:.6g}\n", s.epoch, s.seconds, s.actorLr,
                     s.meanReward, s.meanBaseline, s.actorLoss, s.criticLoss, s.gradNorm, s.skippedSteps,
                     s.validationEnergyJ, s.validationUavs, s.heldoutLoss);
  }
  // The validation curve so far, from the log itself (so a resumed run draws every epoch).
  renderValidationCurve(io::readTextFile(outDir_ + "/log.csv"), fmt::format("validation energy per epoch ({}, {})", config_.trainer, config_.preset),
                        outDir_ + "/validation.png", {validationDescription(config_), config_.selection, 0.0, ""});
}

int selectedEpoch(const std::vector<double>& validation, const std::string& selection) {
  if (validation.empty()) return 0;
  if (selection == "last") return static_cast<int>(validation.size());
  if (selection == "average5") {
    int chosen = 0;
    double least = INFINITY;
    for (std::size_t end = 5; end <= validation.size(); ++end) {
      double mean = 0.0;
      for (std::size_t k = end - 5; k < end; ++k) mean += validation[k] / 5;
      if (mean < least) least = mean, chosen = static_cast<int>(end);
    }
    return chosen;
  }
  return static_cast<int>(std::min_element(validation.begin(), validation.end()) - validation.begin()) + 1;
}

std::string validationDescription(const TrainingConfig& c) {
  if (c.validationSets.empty()) return fmt::format("validation: {} instances of N = {}", c.validationSize, c.validationN);
  std::vector<std::string> sets;
  for (const auto& [count, n] : c.validationSets) sets.push_back(fmt::format("{} × N = {}", count, n));
  return fmt::format("validation: {}", fmt::join(sets, ", "));
}

std::string renderValidationCurve(const std::string& logCsv, const std::string& title, const std::string& path,
                                  const CurveMarks& marks) {
  render::LineChart chart{title, "epoch", "mean total energy, greedy (J)", {}, {}, {}, "", 0.0, 0.0};
  std::istringstream rows(logCsv);
  std::string line, header;
  std::getline(rows, header);
  while (std::getline(rows, line)) {
    chart.x.push_back(logField(header, line, "epoch"));
    chart.y.push_back(logField(header, line, "validation_energy_j"));
  }
  // The shortest lead of at most 3 epochs (4 points left after it at least) whose highest value
  // lies more than the rest's whole range above the rest.
  for (std::size_t lead = 1; lead <= 3 && lead + 4 <= chart.y.size(); ++lead) {
    const auto [lo, hi] = std::minmax_element(chart.y.begin() + static_cast<std::ptrdiff_t>(lead), chart.y.end());
    const double range = std::max(*hi - *lo, 1e-9 * std::abs(*hi));
    const double leadHigh = *std::max_element(chart.y.begin(), chart.y.begin() + static_cast<std::ptrdiff_t>(lead));
    if (leadHigh <= *hi + range) continue;
    chart.yLo = *lo - 0.08 * range;
    chart.yHi = *hi + 0.08 * range;
    chart.note = lead == 1 ? fmt::format("epoch {:g} ({:.0f} J) lies above the range drawn", chart.x.front(), chart.y.front())
                           : fmt::format("epochs {:g}–{:g} (up to {:.0f} J) reach above the range drawn", chart.x.front(),
                                         chart.x[lead - 1], leadHigh);
    break;
  }
  const std::string clipped = chart.note;
  if (!marks.validation.empty()) chart.note = marks.validation + (clipped.empty() ? "" : "; " + clipped);
  if (const int epoch = marks.selection.empty() ? 0 : selectedEpoch(chart.y, marks.selection); epoch > 0) {
    chart.markX = chart.x[static_cast<std::size_t>(epoch - 1)];
    chart.markLabel = fmt::format("best.pt: epoch {:g} ({})", chart.markX, marks.selection);
  }
  if (marks.yardstickJ > 0.0) chart.references.push_back({marks.yardstickLabel, marks.yardstickJ});
  render::renderLineChart(chart, path);
  return clipped;
}

EvaluationSummary evaluateModel(Policy& model, const std::vector<Scenario>& scenarios, const DecodeOptions& decode,
                                torch::Device device, std::optional<double> timeLimitSeconds) {
  EvaluationSummary s;
  s.instances = static_cast<int>(scenarios.size());
  if (scenarios.empty()) return s;
  std::vector<double> energies;
  double uavs = 0.0, ms = 0.0;
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    const ProblemData problem(scenarios[k]);
    const auto start = Clock::now();
    DecodeOptions options = decode;
    options.seed = decode.seed + k;
    Plan plan = decodeBest(model, problem, options, device);
    if (timeLimitSeconds) {
      // What the decode left of the limit goes to local search, as `plan --time-limit` spends it.
      const double left = *timeLimitSeconds - std::chrono::duration<double>(Clock::now() - start).count();
      if (left > 0.0) {
        search::ImproveOptions improve;
        improve.timeLimitSeconds = left;
        improve.seed = options.seed;
        plan = search::improvePlan(problem, plan, improve);
      }
    }
    ms += std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    const Verification v = verifyPlan(scenarios[k], plan);
    if (!v.ok()) throw std::logic_error("the model produced a plan the verifier rejects: " + v.violations.front());
    const PlanReport report = evaluatePlan(problem, plan);
    energies.push_back(report.totalEnergyJ);
    uavs += report.uavCount;
  }
  double sum = 0.0, squares = 0.0;
  for (double e : energies) sum += e;
  s.meanEnergyJ = sum / s.instances;
  for (double e : energies) squares += (e - s.meanEnergyJ) * (e - s.meanEnergyJ);
  s.stdEnergyJ = std::sqrt(squares / s.instances);
  s.minEnergyJ = *std::min_element(energies.begin(), energies.end());
  s.meanUavs = uavs / s.instances;
  s.meanMs = ms / s.instances;
  return s;
}

EvaluationSummary evaluateModel(Policy& model, const std::string& preset, int n, int instances, std::uint64_t seed,
                                const DecodeOptions& decode, torch::Device device, std::optional<double> timeLimitSeconds) {
  const auto settings = presetWith(preset, {}, n);
  std::vector<Scenario> scenarios;
  for (int k = 0; k < instances; ++k) scenarios.push_back(generate::generateScenario(settings, seed + static_cast<std::uint64_t>(k)));
  DecodeOptions seeded = decode;
  seeded.seed = seed;
  return evaluateModel(model, scenarios, seeded, device, timeLimitSeconds);
}

}  // namespace autowpt::neural
