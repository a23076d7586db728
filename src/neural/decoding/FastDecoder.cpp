#include "neural/decoding/FastDecoder.h"

#include "system/InputError.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace autowpt::neural {

namespace {

/// The environment of one row (float64, as DecodeState), over the rows still active: the
/// depot first, then the unserved IoTDs; a served IoTD's row is swapped out, so each step
/// scores only what can still be chosen, about half of N on average.
class RowEnvironment {
 public:
  RowEnvironment(const InstanceBatch& batch, std::int64_t b, const ModelConfig& config)
      : n_(batch.sizes[static_cast<std::size_t>(b)] + 1), x_(batch.x[b].contiguous()), y_(batch.y[b].contiguous()),
        data_(batch.dataShare[b].contiguous()), hover_(batch.hoverShare[b].contiguous()),
        flight_(batch.flightSharePerMetre[b][0].item<double>()), rounded_(batch.roundedDistances), returns_(batch.returns),
        localTerm_(config.localTerm), localK_(config.localK), left_(n_ - 1), active_(n_), scale_(batch.scale[b].item<double>()) {
    px_ = x_.data_ptr<double>();
    py_ = y_.data_ptr<double>();
    for (std::int64_t i = 1; i < n_; ++i) {
      unservedData_ += data_.data_ptr<double>()[i];
      unservedHover_ += hover_.data_ptr<double>()[i];
    }
    for (std::int64_t i = 0; i < n_; ++i) {
      nodeAt_.push_back(i);
      rowOf_.push_back(i);
      depotDistance_.push_back(distance(0, i));
      freshFits_.push_back(i > 0 && fits(i, 1.0, 1.0, depotDistance_.back()));
    }
    allowed_.assign(static_cast<std::size_t>(n_), 0);
    hereDistance_.assign(static_cast<std::size_t>(n_), 0.0);
    bias_.assign(static_cast<std::size_t>(n_), 0.0f);
    allowedDistances_.reserve(static_cast<std::size_t>(n_));
  }

  std::int64_t nodes() const { return n_; }
  bool finished() const { return left_ == 0 && current_ == 0; }
  std::int64_t current() const { return current_; }
  double storage() const { return storage_; }
  double battery() const { return battery_; }
  int active() const { return static_cast<int>(active_); }
  std::int64_t nodeAt(int row) const { return nodeAt_[static_cast<std::size_t>(row)]; }
  std::int64_t rowOf(std::int64_t node) const { return rowOf_[static_cast<std::size_t>(node)]; }
  const char* allowed() const { return allowed_.data(); }
  const float* bias() const { return bias_.data(); }
  /// DecodeState::workShares of this row now: unserved data, hover energy and count as shares,
  /// and the distance home / S.
  const double* work() {
    work_[0] = unservedData_;
    work_[1] = unservedHover_;
    work_[2] = static_cast<double>(left_) / static_cast<double>(std::max<std::int64_t>(1, n_ - 1));
    work_[3] = depotDistance_[static_cast<std::size_t>(current_)] / scale_;
    return work_;
  }

  /// The mask (docs/system-model.md) over the active rows, and the local term's b_j when there is one.
  void computeMask() {
    bool anyIotd = false;
    for (std::int64_t r = 1; r < active_; ++r) {
      const std::int64_t i = nodeAt_[static_cast<std::size_t>(r)];
      // One square root per row: the plain distance is kept for the local term, the mask uses
      // it under the scenario's distance rule (as distance() does).
      const double dx = px_[current_] - px_[i], dy = py_[current_] - py_[i], plain = std::sqrt(dx * dx + dy * dy);
      hereDistance_[static_cast<std::size_t>(r)] = plain;
      const double here = rounded_ ? std::floor(plain + 0.5) : plain;
      const bool ok = returns_ == ReturnRule::Implied ? freshFits_[static_cast<std::size_t>(i)] : fits(i, storage_, battery_, here);
      allowed_[static_cast<std::size_t>(r)] = ok;
      anyIotd = anyIotd || ok;
    }
    allowed_[0] = (current_ != 0 && returns_ == ReturnRule::Chosen) || !anyIotd;
    if (current_ == 0 && !anyIotd) throw std::runtime_error("decoding is stuck at the depot");
    if (localTerm_ != LocalTerm::None) computeLocalBias();
  }

  /// Whether moving to `node` goes through the depot first (implied returns, DecodeState::step).
  bool returnsBefore(std::int64_t node) const {
    return returns_ == ReturnRule::Implied && node != 0 && current_ != 0 && !fits(node, storage_, battery_, distance(current_, node));
  }

  /// Moves to `node` (0: back to the depot, the UAV starts full; through the depot when `via`,
  /// which is returnsBefore(node), asked once by the caller); `retire` is told which row leaves
  /// the active set. Returns the distance flown.
  template <typename Retire>
  double step(std::int64_t node, bool via, Retire&& retire) {
    double hop = distance(current_, node), fromHere = hop;
    if (via) {
      fromHere = depotDistance_[static_cast<std::size_t>(node)];
      hop = distance(current_, 0) + fromHere;
      battery_ = storage_ = 1.0;
    }
    if (node == 0) {
      battery_ = storage_ = 1.0;
    } else {
      battery_ -= flight_ * fromHere + hover_.data_ptr<double>()[node];
      storage_ -= data_.data_ptr<double>()[node];
      unservedData_ -= data_.data_ptr<double>()[node];
      unservedHover_ -= hover_.data_ptr<double>()[node];
      const std::int64_t row = rowOf_[static_cast<std::size_t>(node)], last = active_ - 1;
      const std::int64_t moved = nodeAt_[static_cast<std::size_t>(last)];
      retire(static_cast<int>(last), static_cast<int>(row));
      nodeAt_[static_cast<std::size_t>(row)] = moved;
      rowOf_[static_cast<std::size_t>(moved)] = row;
      --active_;
      --left_;
    }
    current_ = node;
    return hop;
  }

 private:
  /// The mask's test (docs/system-model.md) of IoTD i from a node `here` metres away, with these shares left.
  bool fits(std::int64_t i, double storage, double battery, double here) const {
    return data_.data_ptr<double>()[i] <= storage &&
           battery - (flight_ * (here + depotDistance_[static_cast<std::size_t>(i)]) + hover_.data_ptr<double>()[i]) >= 0;
  }

  double distance(std::int64_t i, std::int64_t j) const {
    const double dx = px_[i] - px_[j], dy = py_[i] - py_[j];
    const double d = std::sqrt(dx * dx + dy * dy);
    return rounded_ ? std::floor(d + 0.5) : d;
  }

  /// As localTermBias: plain Euclidean d_j, d_(k) the k-th smallest allowed one (or the largest
  /// when fewer are allowed; found by nth_element), then b_j.
  void computeLocalBias() {
    allowedDistances_.clear();
    const double dx = px_[0] - px_[current_], dy = py_[0] - py_[current_];
    hereDistance_[0] = std::sqrt(dx * dx + dy * dy);  // the depot's row; the IoTDs' came with the mask
    for (std::int64_t r = 0; r < active_; ++r)
      if (allowed_[static_cast<std::size_t>(r)]) allowedDistances_.push_back(hereDistance_[static_cast<std::size_t>(r)]);
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(localK_), static_cast<std::size_t>(n_));
    double dk;
    if (allowedDistances_.size() >= k) {
      std::nth_element(allowedDistances_.begin(), allowedDistances_.begin() + static_cast<std::ptrdiff_t>(k - 1), allowedDistances_.end());
      dk = allowedDistances_[k - 1];
    } else {
      dk = *std::max_element(allowedDistances_.begin(), allowedDistances_.end());
    }
    dk = std::max(dk, 1e-9);
    for (std::int64_t r = 0; r < active_; ++r) {
      const double dj = hereDistance_[static_cast<std::size_t>(r)], ratio = dj / dk;
      const bool near = allowed_[static_cast<std::size_t>(r)] && dj <= dk;
      bias_[static_cast<std::size_t>(r)] =
          static_cast<float>(localTerm_ == LocalTerm::Log ? (near ? -std::log(std::max(ratio, 1e-3)) : 0.0) : (near ? -ratio : -1.0));
    }
  }

  std::int64_t n_;
  torch::Tensor x_, y_, data_, hover_;
  const double* px_ = nullptr;
  const double* py_ = nullptr;
  double flight_;
  bool rounded_;
  ReturnRule returns_;
  LocalTerm localTerm_;
  int localK_;
  std::int64_t left_, active_, current_ = 0;
  double battery_ = 1.0, storage_ = 1.0;
  double scale_, unservedData_ = 0.0, unservedHover_ = 0.0;
  double work_[4] = {0.0, 0.0, 0.0, 0.0};
  std::vector<std::int64_t> nodeAt_, rowOf_;
  std::vector<double> depotDistance_, hereDistance_, allowedDistances_;
  std::vector<char> allowed_, freshFits_;
  std::vector<float> bias_;
};

/// A model whose finite weights still overflow its scores on a scenario: bad input, not a crash.
InputError nonFiniteScores() {
  return InputError("the model", "", "", "gives scores that are not finite (NaN or Inf) on this scenario: its weights overflow");
}

/// The node chosen from the scores u (+ w·b) of the active rows: the best (ties to the lower
/// node, as argmax over the full row does) or, with `rng`, a sample.
std::int64_t choose(const RowEnvironment& env, float* u, Rng* rng) {
  const int M = env.active();
  const char* allowed = env.allowed();
  std::int64_t choice = -1;
  float best = -std::numeric_limits<float>::infinity();
  if (!rng) {
    for (int r = 0; r < M; ++r) {
      if (!allowed[r]) continue;
      const std::int64_t node = env.nodeAt(r);
      if (u[r] > best || (u[r] == best && node < choice)) {
        best = u[r];
        choice = node;
      }
    }
    if (choice < 0) throw nonFiniteScores();
    return choice;
  }
  for (int r = 0; r < M; ++r)
    if (allowed[r]) best = std::max(best, u[r]);
  if (!std::isfinite(best)) throw nonFiniteScores();
  double total = 0.0;
  for (int r = 0; r < M; ++r) total += allowed[r] ? std::exp(static_cast<double>(u[r] - best)) : 0.0;
  double draw = rng->uniform() * total;
  for (int r = 0; r < M; ++r) {
    if (!allowed[r]) continue;
    choice = env.nodeAt(r);
    if ((draw -= std::exp(static_cast<double>(u[r] - best))) < 0.0) break;
  }
  return choice;
}

}  // namespace

Plan decodeRowFast(Policy& policy, const InstanceBatch& batch, const DecodeContext& context, std::int64_t b, const RowDecode& how) {
  RowEnvironment env(batch, b, policy->config());
  const std::int64_t n = env.nodes();
  std::unique_ptr<RowScorer> scorer = policy->decoder->rowScorer(context, b, n);
  if (!scorer) throw std::logic_error("decodeRowFast: the decoder has no row path");
  const torch::Tensor& weight = policy->decoder->localWeight();
  const float localWeight = weight.defined() ? weight.item<float>() : 0.0f;
  std::vector<float> u(static_cast<std::size_t>(n));
  const bool returnContext = policy->config().returnContext;

  Plan plan;
  Route route;
  double flown = 0.0;
  for (std::int64_t steps = 1; !env.finished(); ++steps) {
    if (steps > 2 * n + 2) throw std::runtime_error("decoding did not finish within its step limit");
    env.computeMask();
    const int M = env.active();
    if (how.trace) {
      RowTrace& t = *how.trace;
      t.current.push_back(env.current());
      t.storage.push_back(env.storage());
      t.battery.push_back(env.battery());
      const std::size_t offset = t.mask.size();
      t.mask.resize(offset + static_cast<std::size_t>(n), 0);
      for (int r = 0; r < M; ++r) t.mask[offset + static_cast<std::size_t>(env.nodeAt(r))] = env.allowed()[r];
    }
    scorer->score(env.current(), env.storage(), env.battery(), returnContext ? env.work() : nullptr, env.allowed(), M, u.data());
    if (weight.defined())
      for (int r = 0; r < M; ++r) u[static_cast<std::size_t>(r)] += localWeight * env.bias()[r];
    if (how.firstStepScores) {
      how.firstStepScores->assign(static_cast<std::size_t>(n), -std::numeric_limits<float>::infinity());
      for (int r = 0; r < M; ++r)
        if (env.allowed()[r]) (*how.firstStepScores)[static_cast<std::size_t>(env.nodeAt(r))] = u[static_cast<std::size_t>(r)];
      return Plan{};
    }
    std::int64_t choice;
    if (steps == 1 && how.forcedFirst >= 1) {
      if (how.forcedFirst >= n || !env.allowed()[env.rowOf(how.forcedFirst)]) throw std::logic_error("a forced first IoTD that is not allowed");
      choice = how.forcedFirst;
    } else {
      choice = choose(env, u.data(), how.rng);
    }
    const bool via = env.returnsBefore(choice);
    if (via) {  // implied returns: the route ends before this IoTD
      plan.routes.push_back(std::move(route));
      route = Route{};
      if (how.firstRouteOnly) break;
    }
    if (how.trace) how.trace->action.push_back(choice);
    flown += env.step(choice, via, [&](int from, int to) { scorer->moveRow(from, to); });
    if (choice == 0) {
      plan.routes.push_back(std::move(route));
      route = Route{};
      if (how.firstRouteOnly) break;
    } else {
      route.iotds.push_back(static_cast<std::size_t>(choice - 1));
    }
  }
  if (how.flightMetres) *how.flightMetres = flown;
  return plan;
}

}  // namespace autowpt::neural
