#include "neural/decoding/FastDecoder.h"

#include "system/InputError.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace autowpt::neural {

namespace {

using environment::RowEnvironment;

/// The pointer's local term b_j (ModelConfig::localTerm) over the active rows, as
/// localTermBias computes it: plain Euclidean d_j, d_(k) the k-th smallest allowed one (or the
/// largest when fewer are allowed; found by nth_element).
class LocalTermRows {
 public:
  LocalTermRows(LocalTerm term, int k, std::int64_t nodes) : term_(term), k_(k), nodes_(nodes) {
    bias_.assign(static_cast<std::size_t>(nodes), 0.0f);
    allowedDistances_.reserve(static_cast<std::size_t>(nodes));
  }

  const float* compute(const RowEnvironment& env) {
    allowedDistances_.clear();
    const char* allowed = env.allowed();
    for (int r = 0; r < env.active(); ++r)
      if (allowed[r]) allowedDistances_.push_back(env.plainDistance(r));
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(k_), static_cast<std::size_t>(nodes_));
    double dk;
    if (allowedDistances_.size() >= k) {
      std::nth_element(allowedDistances_.begin(), allowedDistances_.begin() + static_cast<std::ptrdiff_t>(k - 1), allowedDistances_.end());
      dk = allowedDistances_[k - 1];
    } else {
      dk = *std::max_element(allowedDistances_.begin(), allowedDistances_.end());
    }
    dk = std::max(dk, 1e-9);
    for (int r = 0; r < env.active(); ++r) {
      const double dj = env.plainDistance(r), ratio = dj / dk;
      const bool near = allowed[r] && dj <= dk;
      bias_[static_cast<std::size_t>(r)] =
          static_cast<float>(term_ == LocalTerm::Log ? (near ? -std::log(std::max(ratio, 1e-3)) : 0.0) : (near ? -ratio : -1.0));
    }
    return bias_.data();
  }

 private:
  LocalTerm term_;
  int k_;
  std::int64_t nodes_;
  std::vector<double> allowedDistances_;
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
  RowEnvironment env(batch.rows[static_cast<std::size_t>(b)], batch.returns);
  const std::int64_t n = env.nodes();
  const ModelConfig& config = policy->config();
  LocalTermRows localTerm(config.localTerm, config.localK, n);
  std::unique_ptr<RowScorer> scorer = policy->decoder->rowScorer(context, b, n);
  if (!scorer) throw std::logic_error("decodeRowFast: the decoder has no row path");
  const torch::Tensor& weight = policy->decoder->localWeight();
  const float localWeight = weight.defined() ? weight.item<float>() : 0.0f;
  std::vector<float> u(static_cast<std::size_t>(n));
  const bool returnContext = config.returnContext;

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
    const float* bias = config.localTerm != LocalTerm::None ? localTerm.compute(env) : nullptr;
    scorer->score(env.current(), env.storage(), env.battery(), returnContext ? env.work() : nullptr, env.allowed(), M, u.data());
    if (weight.defined() && bias)
      for (int r = 0; r < M; ++r) u[static_cast<std::size_t>(r)] += localWeight * bias[r];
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
