#pragma once
// Everything a training run needs, in one JSON file (docs/training.md). Torch-free.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "generate/Presets.h"
#include "neural/ModelConfig.h"

namespace autowpt::neural {

struct TrainingConfig {
  ModelConfig model;
  std::string trainer = "tenma";         ///< reinforce | ac | a2c | tenma | pomo | imitation
  std::string preset = "paper";          ///< generator preset of the experience pool
  std::vector<std::string> overrides;    ///< generator --set assignments
  int minN = 500, maxN = 500;            ///< N drawn per batch from [minN, maxN]
  int poolSize = 10000;                  ///< instances per epoch
  int batchSize = 100;
  int samplesPerInstance = 1;            ///< plans sampled per instance (1: the paper's)
  /// Multi-start (POMO): > 0 decodes each instance K = min(N, starts) times, each forced to
  /// start at another IoTD (distinct, drawn at random) and sampled after; the forced first step
  /// is not trained. Needed by pomo (its baseline is the mean of the K), optional for tenma
  /// (whose greedy baseline then starts where each sample starts). Excludes samples_per_instance.
  int starts = 0;
  /// Which K IoTDs the starts are: "random" (distinct, drawn), or "top", the K the policy rates
  /// highest at the first step (its own greedy first step among them), so that training
  /// improves the decodes greedy and multistart make rather than recovery from bad first steps.
  std::string startChoice = "random";
  /// imitation: instances labelled by the teacher once (DIR/labels.csv), each epoch draws
  /// pool_size of them; the teacher is savings + local search with this many perturbations.
  int labelPool = 2000;
  int teacherIterations = 100;
  /// A model as the teacher (self-improvement): each label is that model's plan, decoded with
  /// teacher_decode, then teacher_iterations of local search from it. Labels close to what the
  /// policy itself decodes, but better. Empty: savings is the teacher.
  std::string teacherModel;
  std::string teacherDecode = "multistart:16";
  /// The label pool's sizes: each label's N is drawn from one of these ranges, picked with
  /// probability ∝ share; empty: [n_min, n_max] alone.
  struct SizeRange {
    int minN = 0, maxN = 0;
    double share = 1.0;
  };
  std::vector<SizeRange> labelSizes;
  /// The label file (a path as given, relative to the working folder); empty: DIR/labels.csv.
  /// Runs that name one file share its labels (built once, by whichever run needs them first).
  std::string labelsPath;
  /// The loss is the cross-entropy of the likeliest of this many equivalent teacher tours
  /// (equivalentTours: 1 the canonical tour alone, 2, 4, 8 or 16).
  int labelOrders = 1;
  /// Where each label's tours start: "sweep" (the route the sweep meets first) or "likeliest"
  /// (the end of a teacher route the policy's first step rates highest: likeliestStart).
  std::string labelStart = "sweep";
  /// Each label's tour: "sweep" (the canonical tour: routes by angle, each from its end nearer
  /// the depot) or "decoded" (the routes in the order and direction the teacher_model decoded
  /// them: its own visiting order, so that self-distillation trains the very steps its best
  /// decode took; needs a teacher_model, label_orders 1 and label_start sweep).
  std::string labelTour = "sweep";
  /// Which returns a label's replay takes: "state" (a return only where the next IoTD of the
  /// tour does not fit; the loss has the IoTD choices alone) or "teacher" (the teacher's own
  /// returns after each of its routes, so that every state's battery and storage are the
  /// teacher's, and each return is a labelled step of weight return_weight). "teacher" needs a
  /// model with chosen returns, label_orders 1, label_start sweep and no DAgger.
  std::string labelReturns = "state";
  double returnWeight = 1.0;
  /// DAgger: the loss is (1 − w) × the teacher tours' cross-entropy + w × the cross-entropy of
  /// the expert's choices at the states of the policy's own greedy decode (tourLikelihood); 0: off.
  double daggerWeight = 0.0;
  /// Each label instance is seen through one of the square's 8 symmetries, drawn per epoch.
  bool labelSymmetries = false;
  /// The last this many labels of the pool are never trained on: their cross-entropy is
  /// logged after each epoch (heldout_loss).
  int heldoutLabels = 0;
  /// The label pools of other imitation configs (paths as given, relative to the working
  /// folder) in place of this run's own, so that one run trains on pools of several sizes: each
  /// pool is read (or built) and checked against its own config, its held-out labels stay held
  /// out, and each epoch draws pool_size from all their training labels. The sources share this
  /// run's preset and overrides (the label instances are generated from them).
  std::vector<std::string> labelSources;
  /// Each batch holds labels of about the same N (the epoch's labels sorted by N, the batches'
  /// order drawn): a batch of mixed sizes costs as if all were the largest.
  bool batchBySize = false;
  int epochs = 500;
  double actorLr = 1e-5;
  double criticLr = 1e-3;
  double lrDecay = 0.98;                 ///< per epoch, both learning rates
  int lrWarmupSteps = 0;                 ///< actor lr ramps up linearly over the run's first steps (0: none)
  double gradClip = 1.0;                 ///< gradient norm clip
  double emaBeta = 0.8;                  ///< reinforce baseline smoothing
  double entropyBonus = 0.01;            ///< a2c
  int criticLayers = 3;                  ///< ac / tenma critic encoder depth
  /// Varied UAVs: > 0 draws each batch's battery uniformly from [min, max] mAh,
  /// so one model serves the paper's battery sweep; 0 keeps the preset's.
  double batteryMinMah = 0.0, batteryMaxMah = 0.0;
  /// Each batch's storage is the preset's × U(1 − spread, 1 + spread); 0 keeps it.
  double storageSpread = 0.0;
  std::uint64_t seed = 1;
  /// The seed of the label instances (imitation); unset: `seed`. Runs that differ in their seed
  /// share one label file by giving the same label_seed.
  std::optional<std::uint64_t> labelSeed;
  std::string initModel;                 ///< start from this model file's weights (empty: random)
  int validationSize = 100;
  int validationN = 500;
  std::uint64_t validationSeed = 1000;
  /// Several validation sets of (instances, N) in place of validation_size × validation_n: set k
  /// draws seeds validation_seed + 100000·k + i. The figure is the mean energy over all of them.
  std::vector<std::pair<int, int>> validationSets;
  /// Which epoch's model best.pt holds: "best" (least validation energy, the paper's), "average5"
  /// (the last epoch of the five-evaluation window of least mean energy: one lucky epoch of a
  /// noisy validation cannot win) or "last".
  std::string selection = "best";
  /// Training until validation stops falling: > 0 ends the run (epochs then being a cap) once
  /// the best greedy validation energy is this share of the epochs done or more behind (0.2:
  /// after epoch 50, no new best since epoch 40), from epoch stopWhenFlatFrom on; 0: all `epochs`.
  double stopWhenFlat = 0.0;
  /// The first epoch at which stop_when_flat may end a run (stop_when_flat_from): early on a
  /// fifth of the epochs is one or two, which a noisy validation set's plateau ends at once.
  int stopWhenFlatFrom = 10;
};

/// The trainers, by the names configs and --help use: generated from the registry of
/// Baselines.cpp (each name's baseline; tenma's is RealRewardBaseline, imitation has its own loss).
std::vector<std::string> trainerNames();

/// Parses a training config; unknown keys, wrong types, bad values → InputError naming the file.
TrainingConfig readTrainingConfig(const std::string& json, const std::string& source);
std::string writeTrainingConfig(const TrainingConfig& config);

/// The generator settings of `preset` with `overrides` (--set) at N = n: a run's instances.
generate::GeneratorSettings presetAt(const std::string& preset, const std::vector<std::string>& overrides, int n);
/// The seed of one random stream of a run: batch `batch` of epoch `epoch`, `item` 0 for what the
/// whole batch shares (its N, its UAV), i + 1 for its instance i. Which process plans an
/// instance changes nothing (data-parallel training draws what one process would).
std::uint64_t streamSeed(std::uint64_t seed, int epoch, int batch, int item);

}  // namespace autowpt::neural
