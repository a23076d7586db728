#include "neural/decoding/BatchedDecoder.h"

#include <algorithm>
#include <cmath>

namespace autowpt::neural {

namespace {

/// Draws one node per row from exp(logp) with our own generator (portable, seeded): `shared`,
/// or row r's instance's own, (*perInstance)[r / K].
torch::Tensor sample(const torch::Tensor& logp, Rng* shared, std::vector<Rng>* perInstance, std::int64_t K) {
  const torch::Tensor probs = logp.exp().to(torch::kCPU, torch::kFloat64).contiguous();
  const auto B = probs.size(0), n = probs.size(1);
  torch::Tensor out = torch::zeros({B}, torch::kInt64);
  auto p = probs.accessor<double, 2>();
  auto o = out.accessor<std::int64_t, 1>();
  for (std::int64_t b = 0; b < B; ++b) {
    double total = 0.0;
    for (std::int64_t i = 0; i < n; ++i) total += p[b][i];
    Rng& rng = perInstance ? (*perInstance)[static_cast<std::size_t>(b / K)] : *shared;
    double u = rng.uniform() * total;
    std::int64_t choice = -1;
    for (std::int64_t i = 0; i < n; ++i) {
      if (p[b][i] <= 0.0) continue;
      choice = i;  // the last allowed node absorbs round-off
      if ((u -= p[b][i]) < 0.0) break;
    }
    o[b] = choice < 0 ? 0 : choice;
  }
  return out.to(logp.device());
}

}  // namespace

InstanceBatch selectRows(const InstanceBatch& batch, const std::vector<std::int64_t>& index) {
  const torch::Tensor at = torch::tensor(index, torch::kInt64).to(batch.x.device());
  auto pick = [&](const torch::Tensor& t) { return t.defined() ? t.index_select(0, at) : t; };
  InstanceBatch rows;
  rows.batchSize = static_cast<std::int64_t>(index.size());
  rows.nodes = batch.nodes;
  for (std::int64_t b : index) rows.sizes.push_back(batch.sizes[static_cast<std::size_t>(b)]);
  rows.iotdFeatures = pick(batch.iotdFeatures);
  rows.depotFeatures = pick(batch.depotFeatures);
  rows.padding = pick(batch.padding);
  rows.x = pick(batch.x);
  rows.y = pick(batch.y);
  rows.dataShare = pick(batch.dataShare);
  rows.hoverShare = pick(batch.hoverShare);
  rows.flightSharePerMetre = pick(batch.flightSharePerMetre);
  rows.scale = pick(batch.scale);
  rows.logitScale = pick(batch.logitScale);
  rows.areaMembers = pick(batch.areaMembers);
  rows.roundedDistances = batch.roundedDistances;
  rows.returns = batch.returns;  // the mask's rule travels with the rows (it was left at Chosen)
  if (!batch.rows.empty())
    for (std::int64_t b : index) rows.rows.push_back(batch.rows[static_cast<std::size_t>(b)]);
  return rows;
}

InstanceBatch repeatForDecoding(const InstanceBatch& batch, std::int64_t K) {
  if (K == 1) return batch;
  std::vector<std::int64_t> index;
  for (std::int64_t b = 0; b < batch.batchSize; ++b) index.insert(index.end(), static_cast<std::size_t>(K), b);
  return selectRows(batch, index);
}

Rollout rollout(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, Rng* rng, bool record,
                const torch::Tensor& forcedFirst, std::int64_t K, std::vector<Rng>* instanceRngs) {
  const std::unique_ptr<DecodeContext> context = policy->decoder->start(batch, encoding, K);
  const InstanceBatch rows = repeatForDecoding(batch, K);
  DecodeState state(rows);
  torch::Tensor total = torch::zeros({rows.batchSize}, encoding.nodes.options());
  std::vector<torch::Tensor> currents, storages, batteries, masks, actions, actives;
  while (!state.allDone()) {
    const torch::Tensor mask = state.mask();
    const StepInput input{state.current(), state.storageShare(), state.batteryShare(), mask,
                          localTermBias(rows, policy->config(), state.current(), mask),
                          policy->config().returnContext ? state.workShares() : torch::Tensor()};
    const torch::Tensor logp = policy->decoder->step(*context, input);
    torch::Tensor action = rng || instanceRngs ? sample(logp.detach(), rng, instanceRngs, K) : logp.argmax(1);
    if (forcedFirst.defined() && state.actions().empty())
      action = torch::where(forcedFirst >= 1, forcedFirst.to(action.device()), action);
    // Finished rows have only the depot left (log 1 = 0), so they add nothing.
    const torch::Tensor chosen = logp.gather(1, action.unsqueeze(1)).squeeze(1).masked_fill(state.done(), 0.0);
    total = total + chosen;
    if (record) {
      currents.push_back(state.current());
      storages.push_back(state.storageShare());
      batteries.push_back(state.batteryShare());
      masks.push_back(mask);
      actions.push_back(action.masked_fill(state.done(), 0));
      actives.push_back(state.done().logical_not());
    }
    state.step(action);
  }
  Rollout result;
  result.logProbability = total;
  result.flightMetres = state.flownMetres();
  for (std::int64_t b = 0; b < rows.batchSize; ++b) result.plans.push_back(sequenceToPlan(state.actions(), state.returnsBefore(), b));
  if (record && !actions.empty()) {
    result.record = {torch::stack(currents, 1), torch::stack(storages, 1), torch::stack(batteries, 1),
                     torch::stack(masks, 1),    torch::stack(actions, 1),  torch::stack(actives, 1)};
  }
  return result;
}

Replay replay(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, const DecodeRecord& record,
              std::int64_t rowsPerInstance, const torch::Tensor* targets) {
  const auto B = encoding.nodes.size(0) * rowsPerInstance, S = policy->decoder->stateDim();
  if (!record.action.defined()) {  // nothing was decoded (every instance empty)
    const auto zeros = torch::zeros({B, 0}, encoding.nodes.options());
    return {torch::zeros({B, 0, S}, encoding.nodes.options()), zeros, zeros, {}, {}};
  }
  const torch::Tensor bias = localTermBias(batch, policy->config(), record.current, record.mask, rowsPerInstance);
  const StepScores scores = policy->decoder->replay(batch, encoding, record, rowsPerInstance, bias);
  const torch::Tensor& logp = scores.logProbability;  // (B, T, n)
  Replay out;
  out.state = scores.state;
  out.active = record.active.to(logp.dtype());
  out.logProbability = logp.gather(2, (targets ? *targets : record.action).unsqueeze(2)).squeeze(2) * out.active;
  out.distribution = logp;
  out.allowed = record.mask;
  return out;
}

torch::Tensor Replay::entropy() const {
  if (!distribution.defined()) return torch::zeros_like(logProbability);
  // Masked entries are −inf: 0 · −inf must count as 0.
  return -(distribution.exp() * distribution.masked_fill(allowed.logical_not(), 0.0)).sum(2) * active;
}

torch::Tensor firstStepLogProbabilities(Policy& policy, const InstanceBatch& batch, const Encoding& encoding) {
  const std::unique_ptr<DecodeContext> fresh = policy->decoder->start(batch, encoding, 1);
  DecodeState state(batch);
  const torch::Tensor mask = state.mask();
  const torch::Tensor logp = policy->decoder->step(
      *fresh, {state.current(), state.storageShare(), state.batteryShare(), mask, localTermBias(batch, policy->config(), state.current(), mask),
               policy->config().returnContext ? state.workShares() : torch::Tensor()});
  return logp.to(torch::kCPU, torch::kFloat32).contiguous();
}

std::vector<std::int64_t> highestScoringIotds(const float* scores, std::int64_t n, int K) {
  std::vector<std::int64_t> nodes;
  for (std::int64_t i = 1; i < n; ++i)
    if (std::isfinite(scores[i])) nodes.push_back(i);
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(K), nodes.size());
  std::partial_sort(nodes.begin(), nodes.begin() + static_cast<std::ptrdiff_t>(k), nodes.end(), [&](std::int64_t a, std::int64_t c) {
    return scores[a] != scores[c] ? scores[a] > scores[c] : a < c;
  });
  nodes.resize(k);
  return nodes;
}

std::vector<std::vector<std::int64_t>> firstStepRankings(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, int K) {
  const torch::Tensor all = firstStepLogProbabilities(policy, batch, encoding);
  std::vector<std::vector<std::int64_t>> out;
  for (std::int64_t b = 0; b < batch.batchSize; ++b)
    out.push_back(highestScoringIotds(all[b].data_ptr<float>(), static_cast<std::int64_t>(batch.sizes[static_cast<std::size_t>(b)]) + 1, K));
  return out;
}

}  // namespace autowpt::neural
