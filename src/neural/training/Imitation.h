#pragma once
// Imitation: learn from the project's own classical plans first, then go on
// with pomo or tenma via init_model. A teacher plan (savings + local search, a fixed number of
// ruin-and-recreate iterations, so the same seed gives the same labels on any machine) becomes
// one "giant tour": its routes in the order of their centroids' polar angle about the depot,
// each route starting at its end nearer the depot (where the decoder, at the depot, looks
// first). The tour is replayed through the decoding mask: each next IoTD in tour order if it
// fits, else a return to the depot, so the route boundaries follow from the state the model
// sees. The loss is the cross-entropy of the tour's IoTD choices only: the teacher's returns
// are not a function of that state (docs/history/size-generalisation.md), and imitating
// them taught a model to return everywhere.

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "neural/decoding/Decoding.h"
#include "neural/training/TrainingConfig.h"
#include "system/Random.h"

namespace autowpt::neural {

/// One labelled instance: the generator seed and size it comes from, and its teacher tour.
struct Label {
  std::uint64_t seed = 0;
  int n = 0;
  double teacherEnergyJ = 0.0;
  std::vector<std::vector<std::size_t>> routes;  ///< the teacher's routes (IoTD indices)
  std::vector<std::size_t> tour;                 ///< their canonical tour, every IoTD once
};

/// The teacher's plan of `problem` and its canonical tour (see the header comment).
Plan teacherPlan(const ProblemData& problem, int iterations, std::uint64_t seed);
/// A model as the teacher (teacher_model): its plan decoded with `decode` (seeded with `seed`),
/// then `iterations` of local search from it (none for 0). Self-improvement: a label the
/// policy's own decodes are close to, where the savings teacher's tours are often far from them.
Plan modelTeacherPlan(Policy& teacher, const ProblemData& problem, const std::string& decode, int iterations, std::uint64_t seed);
std::vector<std::size_t> canonicalTour(const ProblemData& problem, const Plan& plan);
std::vector<std::size_t> canonicalTour(const ProblemData& problem, const std::vector<std::vector<std::size_t>>& routes);
/// The label of `problem` (generated from `seed`) with the teacher's `plan`: its energy, its
/// non-empty routes and their canonical tour.
Label labelOf(const ProblemData& problem, const Plan& plan, std::uint64_t seed);

/// The teacher's equivalent visiting orders: its routes in sweep order both ways
/// round the depot × the directions of the first routes the sweep meets, at most `count`
/// (1, 2, 4, 8 or 16) distinct tours, the canonical tour first. With count = 2^k the sweep is
/// taken both ways (k ≥ 1) and each of the first k − 1 routes both ways round; later routes
/// start at their end nearer the depot, as in the canonical tour. A label without routes (the
/// first file format) has its canonical tour alone. With `first` (an end of one of the routes)
/// every tour starts there: the route that ends there comes first, from that end, then the
/// others round the sweep both ways, × the directions of the next routes met.
std::vector<std::vector<std::size_t>> equivalentTours(const ProblemData& problem, const Label& label, int count,
                                                      std::optional<std::size_t> first = std::nullopt);

/// The end of one of the label's routes whose first step `firstStepScores` (indexed by node:
/// IoTD i is node i + 1) rates highest, ties to the lower IoTD; none when every end is masked.
/// Imitation with label_start "likeliest" starts the label's tours there: which route the
/// teacher's tour begins with is arbitrary (the sweep's angle origin, hidden further by the
/// square's symmetries), so a fixed start teaches a first step the model cannot predict.
std::optional<std::size_t> likeliestStart(const Label& label, const float* firstStepScores);

/// Where a run's labels live: the config's `labels` file, else DIR/labels.csv.
std::string labelsFile(const TrainingConfig& config, const std::string& outDir);

/// The label pool of a run: config.labelPool instances (seeds and sizes drawn from the run's
/// seed), labelled by the teacher once and kept in `path` (labelsFile), one line per instance in
/// index order as it is built, so an interrupted build continues where it stopped. `jobs`
/// instances are labelled side by side (one thread each); the file is the same for any number.
/// A model teacher's file has its teacher beside it (PATH.teacher: the model's digest, decode
/// and search budget), and a file of another teacher is refused, never extended or rewritten.
/// Progress on `progress`.
std::vector<Label> loadOrBuildLabels(const TrainingConfig& config, const std::string& path, std::ostream& progress, int jobs = 1);

/// The labels a run trains on: its training labels first, then the held-out ones, whose
/// cross-entropy is logged after each epoch (heldout_loss) and which are never trained on.
struct RunLabels {
  std::vector<Label> labels;
  std::size_t trainable = 0;  ///< labels[0, trainable) are trained on
};

/// The run's own pool (loadOrBuildLabels on labelsFile(config, outDir), its last heldout_labels
/// held out), or with label_sources the pools of those configs, each read or built and checked
/// against its own config: their training labels in source order, then their held-out ones.
/// A source that is not an imitation config with a pool and a "labels" file of its own, or whose
/// preset or overrides differ from the run's, is refused (InputError naming it).
RunLabels loadRunLabels(const TrainingConfig& config, const std::string& outDir, std::ostream& progress, int jobs = 1);

/// Makes the first `count` entries of `order` (indices into `labels`) batches of `batchSize`
/// labels of about the same N, since a batch costs what its largest instance costs (the others
/// are padded to it): sorted by N, then the full batches in an order drawn from `rng`, the
/// partial one, if any, last. The same labels, only regrouped.
void groupBatchesBySize(std::vector<std::size_t>& order, std::size_t count, const std::vector<Label>& labels, std::size_t batchSize, Rng& rng);

/// The record a decode following each row's tour would leave (for `replay`); rows of `batch`
/// are the instances of `tours`. `iotdStep` (B, T) float: 1 where the step chose an IoTD.
/// The tour is followed under the batch's mask: its next IoTD when that fits, else a return;
/// with forced returns the first unserved IoTD of the tour that fits, and a return only when
/// none does, as the model itself would decode; with implied returns the tour unchanged (its
/// returns are implied where the next IoTD does not fit).
/// A tour may hold kReturnStep between routes (tourWithReturns): there the replay returns to
/// the depot as the teacher did, a labelled step of weight `returnWeight` in *iotdStep (the
/// IoTD steps weigh 1, the state's own returns 0).
DecodeRecord tourRecord(const InstanceBatch& batch, const std::vector<const std::vector<std::size_t>*>& tours,
                        torch::Tensor* iotdStep, double returnWeight = 0.0);

/// The marker of a teacher's return in a tour (tourWithReturns).
inline constexpr std::size_t kReturnStep = static_cast<std::size_t>(-1);
/// The label's tour with a kReturnStep after each of its routes (the routes in the tour's order
/// and direction): a replay of it is the teacher's plan, its real returns included, so that the
/// battery and storage of every state are the teacher's. InputError for a label without routes.
std::vector<std::size_t> tourWithReturns(const Label& label);

/// The imitation loss's likelihoods, per label.
struct TourLikelihood {
  torch::Tensor teacher;      ///< (B,) Σ w·log p over the labelled steps of the label's chosen tour (w: 1, or the return weight)
  double teacherSteps = 0.0;  ///< Σ w over those steps of all the chosen tours
  torch::Tensor rollout;      ///< (B,) Σ log p of the expert's choices along the policy's own greedy decode (with rollouts)
  double rolloutSteps = 0.0;
};

/// The imitation loss's likelihood: for each label (of `problems`, seen through `views` when
/// given), Σ log p over the IoTD steps of its likeliest of `orders` equivalent tours
/// (equivalentTours; 1: the canonical tour), with the graph for training, and the number of IoTD
/// steps in all. The likeliest tour is found by a replay of all of them without gradients (the
/// maximum's gradient is the argmax tour's), then replayed alone. With `likeliestStarts` every
/// tour of a label starts at its likeliestStart (one batched step). With `rollouts` (DAgger:
/// the states a model that imitated only the teacher's would never see) the policy also decodes
/// each instance greedily, and at each state of that decode the expert's choice is the first IoTD
/// of the chosen tour not yet visited after the one visited last (cyclically); `rollout` is
/// Σ log p of those choices, differentiable. With `teacherReturnWeight` w each label's tour
/// carries the teacher's returns (tourWithReturns: the states are the teacher's own) and each
/// return is a labelled step of weight w; it needs orders 1, no likeliestStarts, no rollouts
/// and a model with chosen returns.
TourLikelihood tourLikelihood(Policy& actor, const std::vector<const ProblemData*>& problems, const std::vector<const Label*>& labels,
                              int orders, bool likeliestStarts, bool rollouts, const std::vector<SquareTransform>& views,
                              torch::Device device, std::optional<double> teacherReturnWeight = std::nullopt);

}  // namespace autowpt::neural
