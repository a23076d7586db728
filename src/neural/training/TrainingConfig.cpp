#include "neural/training/TrainingConfig.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "generate/Presets.h"
#include "io/JsonFields.h"
#include "planning/DecodeOptions.h"
#include "system/InputError.h"

namespace autowpt::neural {

namespace {


double positive(const io::ObjectReader& r, std::string_view key, double fallback, double most) {
  const auto v = r.optionalNumber(key);
  if (!v) return fallback;
  if (!(*v > 0.0) || *v > most) r.fail(key, fmt::format("{}", *v), fmt::format("must be greater than 0 and at most {}", most));
  return *v;
}

}  // namespace

namespace {

/// The model, the trainer, the preset and its overrides, the instances' sizes, samples and starts.
void readRunKeys(const io::ObjectReader& r, TrainingConfig& c, const std::string& source) {
  if (r.has("model")) c.model = readModelConfig(r.required("model").dump(), source + " (model)");
  if (auto trainer = r.optionalString("trainer")) {
    const std::vector<std::string> known = trainerNames();
    if (std::find(known.begin(), known.end(), *trainer) == known.end())
      r.fail("trainer", *trainer, fmt::format("is not a known trainer (known: {})", fmt::join(known, ", ")));
    c.trainer = *trainer;
  }
  if (auto preset = r.optionalString("preset")) {
    // The presets with a battery: the model learns to charge and fly within one (cvrp-x has none).
    std::vector<std::string> known;
    for (const std::string& name : generate::presetNames())
      if (std::isfinite(generate::presetByName(name).uav.batteryMah)) known.push_back(name);
    if (std::find(known.begin(), known.end(), *preset) == known.end())
      r.fail("preset", *preset, fmt::format("is not a known preset to train on (known: {})", fmt::join(known, ", ")));
    c.preset = *preset;
  }
  if (r.has("overrides")) {
    const io::Json& list = r.array("overrides");
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!list[i].is_string()) r.fail(fmt::format("overrides[{}]", i), list[i].dump(), "must be a string key=value");
      c.overrides.push_back(list[i].get<std::string>());
      // Checked now, against the preset, so that a bad one names this file and entry.
      generate::GeneratorSettings settings = generate::presetByName(c.preset);
      generate::applyOverride(settings, c.overrides.back(), fmt::format("{}: overrides[{}]", source, i));
    }
    generate::GeneratorSettings settings = generate::presetByName(c.preset);
    generate::applyOverrides(settings, c.overrides, fmt::format("{}: overrides", source));
  }
  c.minN = r.integerIn("n_min", c.minN, 1, 100000);
  c.maxN = r.has("n_max") ? r.integerIn("n_max", c.maxN, 1, 100000) : (r.has("n_min") ? c.minN : c.maxN);
  if (c.maxN < c.minN) r.fail("n_max", std::to_string(c.maxN), fmt::format("must be at least n_min ({})", c.minN));
  c.poolSize = r.integerIn("pool_size", c.poolSize, 1, 100'000'000);
  c.batchSize = r.integerIn("batch_size", c.batchSize, 1, 1'000'000);
  c.samplesPerInstance = r.integerIn("samples_per_instance", c.samplesPerInstance, 1, 1024);
  c.starts = r.integerIn("starts", c.starts, 0, 1024);
  if (auto choice = r.optionalString("start_choice")) {
    if (*choice != "random" && *choice != "top") r.fail("start_choice", *choice, "must be random or top");
    if (c.starts == 0) r.fail("start_choice", *choice, "needs starts (the number of starts per instance)");
    c.startChoice = *choice;
  }
  if (c.starts > 0 && c.samplesPerInstance > 1)
    r.fail("starts", std::to_string(c.starts), "cannot be combined with samples_per_instance > 1 (the starts are the samples)");
}

/// Epochs, learning rates and their schedule, clipping, the critic, the seed, init_model.
void readOptimiserKeys(const io::ObjectReader& r, TrainingConfig& c) {
  c.epochs = r.integerIn("epochs", c.epochs, 1, 1'000'000);
  c.actorLr = positive(r, "actor_lr", c.actorLr, 1.0);
  c.criticLr = positive(r, "critic_lr", c.criticLr, 1.0);
  c.lrDecay = positive(r, "lr_decay", c.lrDecay, 1.0);
  c.lrWarmupSteps = r.integerIn("lr_warmup_steps", c.lrWarmupSteps, 0, 100'000'000);
  c.gradClip = positive(r, "grad_clip", c.gradClip, 1e6);
  c.emaBeta = positive(r, "ema_beta", c.emaBeta, 1.0);
  if (auto e = r.optionalNumber("entropy_bonus")) {
    if (*e < 0.0 || *e > 10.0) r.fail("entropy_bonus", fmt::format("{}", *e), "must be between 0 and 10");
    c.entropyBonus = *e;
  }
  c.criticLayers = r.integerIn("critic_layers", c.criticLayers, 1, 64);
  if (r.has("seed")) c.seed = static_cast<std::uint64_t>(r.integerIn("seed", 1, 0, 2'000'000'000));
  if (auto init = r.optionalString("init_model")) c.initModel = *init;
}

/// The validation set(s), best.pt's selection and stop_when_flat.
void readValidationKeys(const io::ObjectReader& r, TrainingConfig& c) {
  c.validationSize = r.integerIn("validation_size", c.validationSize, 1, 1'000'000);
  c.validationN = r.integerIn("validation_n", c.validationN, 1, 100000);
  if (r.has("validation_seed")) c.validationSeed = static_cast<std::uint64_t>(r.integerIn("validation_seed", 1, 0, 2'000'000'000));
  if (r.has("validation_sets")) {
    if (r.has("validation_size") || r.has("validation_n"))
      r.fail("validation_sets", "", "replaces validation_size and validation_n: give one or the other");
    const io::Json& list = r.array("validation_sets");
    if (list.empty()) r.fail("validation_sets", "[]", "must list at least one [instances, n]");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const io::Json& e = list[i];
      const std::string key = fmt::format("validation_sets[{}]", i);
      if (!e.is_array() || e.size() != 2 || !e[0].is_number_integer() || !e[1].is_number_integer())
        r.fail(key, e.dump().substr(0, 60), "must be [instances, n] (two integers)");
      const int size = e[0].get<int>(), n = e[1].get<int>();
      if (size < 1 || size > 100000 || n < 1 || n > 100000) r.fail(key, e.dump().substr(0, 60), "must have 1 ≤ instances, n ≤ 100000");
      c.validationSets.emplace_back(size, n);
    }
  }
  if (auto flat = r.optionalNumber("stop_when_flat")) {
    if (!(*flat >= 0.0 && *flat <= 1.0)) r.fail("stop_when_flat", fmt::format("{}", *flat), "must be a share of the epochs done, from 0 to 1");
    c.stopWhenFlat = *flat;
  }
  c.stopWhenFlatFrom = r.integerIn("stop_when_flat_from", c.stopWhenFlatFrom, 1, 10'000'000);
  if (auto selection = r.optionalString("selection")) {
    if (*selection != "best" && *selection != "average5" && *selection != "last")
      r.fail("selection", *selection, "must be best, average5 or last");
    c.selection = *selection;
  }
}

/// Varied UAVs: battery_mah_range, storage_spread.
void readUavSpreadKeys(const io::ObjectReader& r, TrainingConfig& c) {
  if (r.has("battery_mah_range")) {
    const io::Json& range = r.required("battery_mah_range");
    if (!range.is_array() || range.size() != 2 || !range[0].is_number() || !range[1].is_number())
      r.fail("battery_mah_range", range.dump().substr(0, 60), "must be [min, max] in mAh");
    c.batteryMinMah = range[0].get<double>();
    c.batteryMaxMah = range[1].get<double>();
    if (!(c.batteryMinMah >= 1.0 && c.batteryMinMah <= c.batteryMaxMah && c.batteryMaxMah <= 1e9))
      r.fail("battery_mah_range", range.dump().substr(0, 60), "must be [min, max] with 1 ≤ min ≤ max ≤ 1e9 mAh");
  }
  if (auto spread = r.optionalNumber("storage_spread")) {
    if (!(*spread >= 0.0 && *spread < 1.0)) r.fail("storage_spread", fmt::format("{}", *spread), "must be at least 0 and below 1");
    c.storageSpread = *spread;
  }
}

/// imitation's labels, teacher and loss.
void readImitationKeys(const io::ObjectReader& r, TrainingConfig& c) {
  c.labelPool = r.integerIn("label_pool", c.labelPool, 1, 10'000'000);
  c.teacherIterations = r.integerIn("teacher_iterations", c.teacherIterations, 0, 1'000'000);
  if (auto teacher = r.optionalString("teacher_model")) {
    if (teacher->empty()) r.fail("teacher_model", "\"\"", "must name a model file (leave it out for the savings teacher)");
    c.teacherModel = *teacher;
  }
  if (auto decode = r.optionalString("teacher_decode")) {
    if (c.teacherModel.empty()) r.fail("teacher_decode", *decode, "needs teacher_model");
    try {
      planning::parseDecode(*decode);
    } catch (const InputError&) {
      r.fail("teacher_decode", *decode, "is not a decode (the forms of plan --decode: greedy, sample:K, aug, aug:K, multistart:K, …)");
    }
    c.teacherDecode = *decode;
  }
  if (r.has("label_sizes")) {
    const io::Json& list = r.array("label_sizes");
    if (list.empty()) r.fail("label_sizes", "[]", "must list at least one [n_min, n_max, share]");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const io::Json& e = list[i];
      const std::string key = fmt::format("label_sizes[{}]", i);
      if (!e.is_array() || e.size() != 3 || !e[0].is_number_integer() || !e[1].is_number_integer() || !e[2].is_number())
        r.fail(key, e.dump().substr(0, 60), "must be [n_min, n_max, share] (two integers and a number)");
      const TrainingConfig::SizeRange range{e[0].get<int>(), e[1].get<int>(), e[2].get<double>()};
      if (!(range.minN >= 1 && range.minN <= range.maxN && range.maxN <= 100000))
        r.fail(key, e.dump().substr(0, 60), "must have 1 ≤ n_min ≤ n_max ≤ 100000");
      if (!(range.share > 0.0 && range.share <= 1e6)) r.fail(key, e.dump().substr(0, 60), "must have a share greater than 0 (and at most 1e6)");
      c.labelSizes.push_back(range);
    }
  }
  if (auto labels = r.optionalString("labels")) {
    if (labels->empty()) r.fail("labels", "\"\"", "must name a file (leave it out for DIR/labels.csv)");
    c.labelsPath = *labels;
  }
  if (r.has("label_seed")) c.labelSeed = static_cast<std::uint64_t>(r.integerIn("label_seed", 1, 0, 2'000'000'000));
  c.labelOrders = r.integerIn("label_orders", c.labelOrders, 1, 16);
  if ((c.labelOrders & (c.labelOrders - 1)) != 0) r.fail("label_orders", std::to_string(c.labelOrders), "must be 1, 2, 4, 8 or 16");
  if (auto start = r.optionalString("label_start")) {
    if (*start != "sweep" && *start != "likeliest") r.fail("label_start", *start, "must be sweep or likeliest");
    c.labelStart = *start;
  }
  if (auto tour = r.optionalString("label_tour")) {
    if (*tour != "sweep" && *tour != "decoded") r.fail("label_tour", *tour, "must be sweep or decoded");
    if (*tour == "decoded" && (c.teacherModel.empty() || c.labelOrders != 1 || c.labelStart != "sweep"))
      r.fail("label_tour", *tour, "needs a teacher_model of the run's own pool, label_orders 1 and label_start sweep (they reorder the teacher's routes)");
    c.labelTour = *tour;
  }
  if (auto w = r.optionalNumber("dagger_weight")) {
    if (!(*w >= 0.0 && *w < 1.0)) r.fail("dagger_weight", fmt::format("{}", *w), "must be at least 0 and less than 1");
    c.daggerWeight = *w;
  }
  if (auto returns = r.optionalString("label_returns")) {
    if (*returns != "state" && *returns != "teacher") r.fail("label_returns", *returns, "must be state or teacher");
    if (*returns == "teacher" && (c.labelOrders != 1 || c.labelStart != "sweep" || c.daggerWeight > 0.0 || c.model.returnsFollowTheState()))
      r.fail("label_returns", *returns,
             "needs a model with chosen returns, label_orders 1, label_start sweep and no dagger_weight (the teacher's routes replayed as they are)");
    c.labelReturns = *returns;
  }
  if (auto w = r.optionalNumber("return_weight")) {
    if (!(*w >= 0.0 && *w <= 100.0)) r.fail("return_weight", fmt::format("{}", *w), "must be from 0 to 100");
    if (c.labelReturns != "teacher") r.fail("return_weight", fmt::format("{}", *w), "needs label_returns teacher");
    c.returnWeight = *w;
  }
  c.labelSymmetries = r.boolean("label_symmetries", c.labelSymmetries);
  c.batchBySize = r.boolean("batch_by_size", c.batchBySize);
  c.heldoutLabels = r.integerIn("heldout_labels", c.heldoutLabels, 0, 10'000'000);
  if (c.trainer == "imitation" && c.heldoutLabels > 0 && c.heldoutLabels + c.poolSize > c.labelPool)
    r.fail("heldout_labels", std::to_string(c.heldoutLabels),
           fmt::format("leaves fewer than pool_size ({}) of the label_pool ({}) to train on", c.poolSize, c.labelPool));
  if (r.has("label_sources")) {
    const io::Json& list = r.array("label_sources");
    if (list.empty()) r.fail("label_sources", "[]", "must name at least one imitation config (leave it out for the run's own labels)");
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!list[i].is_string() || list[i].get<std::string>().empty())
        r.fail(fmt::format("label_sources[{}]", i), list[i].dump().substr(0, 60), "must be the path of an imitation config");
      c.labelSources.push_back(list[i].get<std::string>());
    }
    // The pool is the sources': a pool of the run's own beside them would be ambiguous.
    for (const char* key : {"label_pool", "label_sizes", "labels", "label_seed", "teacher_iterations", "teacher_model", "teacher_decode", "heldout_labels"})
      if (r.has(key)) r.fail(key, "", "belongs to the label sources' configs when label_sources is given");
  }
}

/// What the keys allow only together (or never).
void checkCombinations(const io::ObjectReader& r, const TrainingConfig& c) {
  if (c.trainer != "imitation")
    for (const char* key : {"label_orders", "label_start", "label_tour", "label_returns", "return_weight", "dagger_weight", "label_symmetries", "heldout_labels", "label_sources", "batch_by_size"})
      if (r.has(key)) r.fail(key, "", "is an option of the imitation trainer");
  if (c.trainer == "imitation" && (c.batteryMaxMah > 0.0 || c.storageSpread > 0.0))
    r.fail("trainer", c.trainer, "labels the preset's UAV: it cannot be combined with battery_mah_range or storage_spread");
  if (c.trainer == "pomo" && c.starts < 2)
    r.fail("starts", std::to_string(c.starts), "must be at least 2 for pomo (its baseline is the mean over the starts)");
  if (c.starts > 0 && c.trainer != "pomo" && c.trainer != "tenma")
    r.fail("starts", std::to_string(c.starts), "applies to pomo and tenma only");
}

}  // namespace

TrainingConfig readTrainingConfig(const std::string& json, const std::string& source) {
  const io::Json document = io::parseJson(json, source);
  const io::ObjectReader r(document, source, "");
  r.allowOnly({"model", "trainer", "preset", "overrides", "n_min", "n_max", "pool_size", "batch_size", "samples_per_instance", "starts", "start_choice", "battery_mah_range", "storage_spread", "label_pool", "teacher_iterations", "teacher_model", "teacher_decode", "label_sizes", "labels", "label_seed", "label_orders", "label_start", "label_tour", "label_returns", "return_weight", "dagger_weight", "label_symmetries", "heldout_labels", "label_sources", "batch_by_size", "epochs", "actor_lr",
               "critic_lr", "lr_decay", "lr_warmup_steps", "grad_clip", "ema_beta", "entropy_bonus", "critic_layers", "seed", "init_model",
               "validation_size", "validation_n", "validation_seed", "validation_sets", "selection", "stop_when_flat",
               "stop_when_flat_from"});
  TrainingConfig c;
  readRunKeys(r, c, source);
  readOptimiserKeys(r, c);
  readValidationKeys(r, c);
  readUavSpreadKeys(r, c);
  readImitationKeys(r, c);
  checkCombinations(r, c);
  return c;
}

std::string writeTrainingConfig(const TrainingConfig& c) {
  io::OrderedJson j;
  j["model"] = io::OrderedJson::parse(writeModelConfig(c.model));
  j["trainer"] = c.trainer;
  j["preset"] = c.preset;
  j["overrides"] = c.overrides;
  j["n_min"] = c.minN;
  j["n_max"] = c.maxN;
  j["pool_size"] = c.poolSize;
  j["batch_size"] = c.batchSize;
  j["samples_per_instance"] = c.samplesPerInstance;
  if (c.starts > 0) j["starts"] = c.starts;
  if (c.startChoice != "random") j["start_choice"] = c.startChoice;
  if (c.batteryMaxMah > 0.0) j["battery_mah_range"] = {c.batteryMinMah, c.batteryMaxMah};
  if (c.storageSpread > 0.0) j["storage_spread"] = c.storageSpread;
  if (c.trainer == "imitation") {
    if (!c.labelSources.empty()) {
      j["label_sources"] = c.labelSources;
    } else {
      j["label_pool"] = c.labelPool;
      j["teacher_iterations"] = c.teacherIterations;
      if (!c.teacherModel.empty()) {
        j["teacher_model"] = c.teacherModel;
        j["teacher_decode"] = c.teacherDecode;
      }
      if (!c.labelSizes.empty()) {
        io::OrderedJson sizes = io::OrderedJson::array();
        for (const auto& range : c.labelSizes) sizes.push_back({range.minN, range.maxN, range.share});
        j["label_sizes"] = sizes;
      }
      if (!c.labelsPath.empty()) j["labels"] = c.labelsPath;
      if (c.labelSeed) j["label_seed"] = *c.labelSeed;
    }
    if (c.labelOrders != 1) j["label_orders"] = c.labelOrders;
    if (c.labelStart != "sweep") j["label_start"] = c.labelStart;
    if (c.labelTour != "sweep") j["label_tour"] = c.labelTour;
    if (c.labelReturns != "state") {
      j["label_returns"] = c.labelReturns;
      j["return_weight"] = c.returnWeight;
    }
    if (c.daggerWeight > 0.0) j["dagger_weight"] = c.daggerWeight;
    if (c.labelSymmetries) j["label_symmetries"] = true;
    if (c.batchBySize) j["batch_by_size"] = true;
    if (c.heldoutLabels > 0) j["heldout_labels"] = c.heldoutLabels;
  }
  j["epochs"] = c.epochs;
  j["actor_lr"] = c.actorLr;
  j["critic_lr"] = c.criticLr;
  j["lr_decay"] = c.lrDecay;
  j["lr_warmup_steps"] = c.lrWarmupSteps;
  j["grad_clip"] = c.gradClip;
  j["ema_beta"] = c.emaBeta;
  j["entropy_bonus"] = c.entropyBonus;
  j["critic_layers"] = c.criticLayers;
  j["seed"] = c.seed;
  if (!c.initModel.empty()) j["init_model"] = c.initModel;
  if (c.validationSets.empty()) {
    j["validation_size"] = c.validationSize;
    j["validation_n"] = c.validationN;
  } else {
    io::OrderedJson sets = io::OrderedJson::array();
    for (const auto& [size, n] : c.validationSets) sets.push_back({size, n});
    j["validation_sets"] = sets;
  }
  j["validation_seed"] = c.validationSeed;
  if (c.selection != "best") j["selection"] = c.selection;
  if (c.stopWhenFlat > 0.0) j["stop_when_flat"] = c.stopWhenFlat;
  if (c.stopWhenFlat > 0.0 && c.stopWhenFlatFrom != TrainingConfig{}.stopWhenFlatFrom) j["stop_when_flat_from"] = c.stopWhenFlatFrom;
  return io::dumpReadable(j) + "\n";
}

generate::GeneratorSettings presetAt(const std::string& preset, const std::vector<std::string>& overrides, int n) {
  generate::GeneratorSettings settings = generate::presetByName(preset);
  generate::applyOverrides(settings, overrides);
  settings.n = static_cast<std::size_t>(n);
  return settings;
}

namespace {

/// SplitMix64's finaliser: a well-mixed 64-bit function of x.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

std::uint64_t streamSeed(std::uint64_t seed, int epoch, int batch, int item) {
  return mix(mix(mix(mix(seed) ^ static_cast<std::uint64_t>(epoch)) ^ static_cast<std::uint64_t>(batch)) ^ static_cast<std::uint64_t>(item));
}

}  // namespace autowpt::neural
