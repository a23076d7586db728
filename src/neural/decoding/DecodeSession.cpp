#include "neural/decoding/DecodeSession.h"

#include <algorithm>
#include <stdexcept>

#include "neural/decoding/FastDecoder.h"

namespace autowpt::neural {

namespace {

/// The traces of the fast path as the batched path's record: rows that finished early wait at
/// the depot with full shares and only the depot allowed, exactly as DecodeState keeps them.
DecodeRecord recordOfTraces(const std::vector<RowTrace>& traces, const std::vector<std::int64_t>& rowSizes, std::int64_t n,
                            torch::Device device) {
  const auto rows = static_cast<std::int64_t>(traces.size());
  std::int64_t T = 0;
  for (const RowTrace& t : traces) T = std::max<std::int64_t>(T, static_cast<std::int64_t>(t.action.size()));
  DecodeRecord r;
  if (T == 0) return r;
  r.current = torch::zeros({rows, T}, torch::kInt64);
  r.action = torch::zeros({rows, T}, torch::kInt64);
  r.storage = torch::ones({rows, T}, torch::kFloat64);
  r.battery = torch::ones({rows, T}, torch::kFloat64);
  r.mask = torch::zeros({rows, T, n}, torch::kBool);
  r.mask.select(2, 0).fill_(true);
  r.active = torch::zeros({rows, T}, torch::kBool);
  auto current = r.current.accessor<std::int64_t, 2>(), action = r.action.accessor<std::int64_t, 2>();
  auto storage = r.storage.accessor<double, 2>(), battery = r.battery.accessor<double, 2>();
  auto mask = r.mask.accessor<bool, 3>();
  auto active = r.active.accessor<bool, 2>();
  for (std::int64_t row = 0; row < rows; ++row) {
    const RowTrace& t = traces[static_cast<std::size_t>(row)];
    const auto rowNodes = static_cast<std::size_t>(rowSizes[static_cast<std::size_t>(row)] + 1);
    for (std::size_t k = 0; k < t.action.size(); ++k) {
      const auto step = static_cast<std::int64_t>(k);
      current[row][step] = t.current[k];
      action[row][step] = t.action[k];
      storage[row][step] = t.storage[k];
      battery[row][step] = t.battery[k];
      active[row][step] = true;
      for (std::size_t i = 0; i < rowNodes; ++i) mask[row][step][static_cast<std::int64_t>(i)] = t.mask[k * rowNodes + i] != 0;
    }
  }
  return {r.current.to(device), r.storage.to(device), r.battery.to(device), r.mask.to(device), r.action.to(device), r.active.to(device)};
}

/// The CPU's row decoder: one row at a time from the batch's one context (its projected keys),
/// so that nothing is copied per sample and every decode of the session shares the keys.
class FastSession final : public DecodeSession {
 public:
  FastSession(Policy& policy, const InstanceBatch& batch, const Encoding& encoding) : policy_(policy), batch_(batch) {
    torch::NoGradGuard noGrad;
    context_ = policy->decoder->start(batch, encoding, 1);
  }
  bool fast() const override { return true; }

  Rollout decode(const DecodeRequest& request) override {
    torch::NoGradGuard noGrad;
    const std::int64_t K = request.samples, rows = batch_.batchSize * K;
    Rollout result;
    result.flightMetres = torch::zeros({rows}, torch::kFloat64);
    std::vector<RowTrace> traces(static_cast<std::size_t>(request.record ? rows : 0));
    std::vector<std::int64_t> rowSizes;
    for (std::int64_t row = 0; row < rows; ++row) {
      const std::int64_t b = row / K;
      rowSizes.push_back(batch_.sizes[static_cast<std::size_t>(b)]);
      double flown = 0.0;
      RowDecode how;
      how.rng = request.instanceRngs ? &(*request.instanceRngs)[static_cast<std::size_t>(b)] : request.rng;
      how.flightMetres = &flown;
      how.trace = request.record ? &traces[static_cast<std::size_t>(row)] : nullptr;
      how.forcedFirst = request.forcedFirst ? (*request.forcedFirst)[static_cast<std::size_t>(row)] : -1;
      result.plans.push_back(rowSizes.back() == 0 ? Plan{} : decodeRowFast(policy_, batch_, *context_, b, how));
      result.flightMetres[row] = flown;
    }
    if (request.record) result.record = recordOfTraces(traces, rowSizes, batch_.nodes, torch::kCPU);
    return result;
  }

  std::vector<Plan> decodeFrom(const std::vector<std::int64_t>& instances, const std::vector<std::int64_t>& starts,
                               const std::atomic<bool>* stop) override {
    torch::NoGradGuard noGrad;
    std::vector<Plan> plans;
    for (std::size_t k = 0; k < starts.size() && !(stop && *stop); ++k) {
      RowDecode how;
      how.forcedFirst = starts[k];
      plans.push_back(decodeRowFast(policy_, batch_, *context_, instances[k], how));
    }
    return plans;
  }

  Route firstRoute(std::int64_t b) override {
    torch::NoGradGuard noGrad;
    RowDecode how;
    how.firstRouteOnly = true;
    return decodeRowFast(policy_, batch_, *context_, b, how).routes.front();
  }

  std::vector<std::int64_t> firstStepRanking(std::int64_t b, int K) override {
    torch::NoGradGuard noGrad;
    std::vector<float> scores;
    RowDecode how;
    how.firstStepScores = &scores;
    decodeRowFast(policy_, batch_, *context_, b, how);
    return highestScoringIotds(scores.data(), batch_.sizes[static_cast<std::size_t>(b)] + 1, K);
  }

 private:
  Policy& policy_;
  const InstanceBatch& batch_;
  std::unique_ptr<DecodeContext> context_;
};

/// The batched step loop, on any device; each decode starts its own decoder context (a step
/// advances a recurrent decoder's state).
class BatchedSession final : public DecodeSession {
 public:
  BatchedSession(Policy& policy, const InstanceBatch& batch, const Encoding& encoding) : policy_(policy), batch_(batch), encoding_(encoding) {}
  bool fast() const override { return false; }

  Rollout decode(const DecodeRequest& request) override {
    torch::NoGradGuard noGrad;
    const auto device = encoding_.nodes.device();
    const torch::Tensor forced = request.forcedFirst ? torch::tensor(*request.forcedFirst, torch::kInt64).to(device) : torch::Tensor();
    Rollout result = rollout(policy_, batch_, encoding_, request.rng, request.record, forced, request.samples, request.instanceRngs);
    result.logProbability = torch::Tensor();  // as the row decoder's: `replay` gives it
    return result;
  }

  std::vector<Plan> decodeFrom(const std::vector<std::int64_t>& instances, const std::vector<std::int64_t>& starts,
                               const std::atomic<bool>*) override {
    if (starts.empty()) return {};
    torch::NoGradGuard noGrad;
    const auto device = encoding_.nodes.device();
    const torch::Tensor index = torch::tensor(instances, torch::kInt64).to(device);
    const InstanceBatch rows = selectRows(batch_, instances);
    const Encoding rowEncoding{encoding_.nodes.index_select(0, index), encoding_.graph.index_select(0, index)};
    return rollout(policy_, rows, rowEncoding, nullptr, false, torch::tensor(starts, torch::kInt64).to(device)).plans;
  }

  Route firstRoute(std::int64_t b) override {
    torch::NoGradGuard noGrad;
    // No early stop here: the whole batch is decoded and b's first route kept.
    return rollout(policy_, batch_, encoding_, nullptr).plans[static_cast<std::size_t>(b)].routes.front();
  }

  std::vector<std::int64_t> firstStepRanking(std::int64_t b, int K) override {
    torch::NoGradGuard noGrad;
    const torch::Tensor all = firstStepLogProbabilities(policy_, batch_, encoding_);  // row b's, the others ride along
    return highestScoringIotds(all[b].data_ptr<float>(), batch_.sizes[static_cast<std::size_t>(b)] + 1, K);
  }

 private:
  Policy& policy_;
  const InstanceBatch& batch_;
  const Encoding encoding_;  // two tensors, kept: a caller may pass policy->encode(batch)
};

}  // namespace

std::unique_ptr<DecodeSession> openDecoding(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, DecodePath path) {
  if (path == DecodePath::Chosen && encoding.nodes.device().is_cpu() && policy->decoder->hasRowPath())
    return std::make_unique<FastSession>(policy, batch, encoding);
  return std::make_unique<BatchedSession>(policy, batch, encoding);
}

}  // namespace autowpt::neural
