#include "neural/Decoding.h"

#include <charconv>
#include <limits>

#include "neural/FastDecoder.h"
#include "system/InputError.h"

namespace autowpt::neural {

DecodeOptions parseDecode(const std::string& text) {
  DecodeOptions options;
  std::string kind = text, count;
  if (auto colon = text.find(':'); colon != std::string::npos) {
    kind = text.substr(0, colon);
    count = text.substr(colon + 1);
  }
  if (kind != "greedy" && kind != "sample" && kind != "aug")
    throw InputError("--decode", "", text, "must be greedy, sample:K, aug or aug:K");
  options.augment = kind == "aug";
  if (kind == "sample" && count.empty()) throw InputError("--decode", "", text, "sample needs a count (sample:K)");
  if (kind == "greedy" && !count.empty()) throw InputError("--decode", "", text, "greedy takes no count");
  if (!count.empty()) {
    int k = 0;
    const auto [end, error] = std::from_chars(count.data(), count.data() + count.size(), k);
    if (error != std::errc() || end != count.data() + count.size() || k < 1 || k > 100000)
      throw InputError("--decode", "", text, "the count must be a whole number from 1 to 100000");
    options.samples = k;
  }
  return options;
}

namespace {

/// Draws one node per row from exp(logp) with our own generator (portable, seeded).
torch::Tensor sample(const torch::Tensor& logp, Rng& rng) {
  const torch::Tensor probs = logp.exp().to(torch::kCPU, torch::kFloat64).contiguous();
  const auto B = probs.size(0), n = probs.size(1);
  torch::Tensor out = torch::zeros({B}, torch::kInt64);
  auto p = probs.accessor<double, 2>();
  auto o = out.accessor<std::int64_t, 1>();
  for (std::int64_t b = 0; b < B; ++b) {
    double total = 0.0;
    for (std::int64_t i = 0; i < n; ++i) total += p[b][i];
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

Rollout rollout(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding, Rng* rng, bool trace) {
  const DecoderCache cache = model->decoder->precompute(encoding.nodes);
  DecodeState state(batch);
  const auto B = batch.batchSize, d = encoding.nodes.size(2);
  torch::Tensor total = torch::zeros({B}, encoding.nodes.options());
  Rollout result;
  while (!state.allDone()) {
    const torch::Tensor mask = state.mask();
    const torch::Tensor last = encoding.nodes.gather(1, state.current().view({B, 1, 1}).expand({B, 1, d})).squeeze(1);
    const torch::Tensor decoderState = model->decoder->decoderState(encoding.graph, last, state.storageShare(), state.batteryShare());
    const torch::Tensor logp = model->decoder->logProbabilities(cache, decoderState, mask);
    const torch::Tensor action = rng ? sample(logp.detach(), *rng) : logp.argmax(1);
    // Finished rows have only the depot left (log 1 = 0), so they add nothing.
    const torch::Tensor active = state.done().logical_not();
    const torch::Tensor chosen = logp.gather(1, action.unsqueeze(1)).squeeze(1).masked_fill(state.done(), 0.0);
    total = total + chosen;
    if (trace) {
      result.steps.push_back({decoderState, chosen, -(logp.exp() * logp.masked_fill(mask.logical_not(), 0.0)).sum(1), active});
    }
    state.step(action);
  }
  result.logProbability = total;
  result.flightMetres = state.flownMetres();
  for (std::int64_t b = 0; b < B; ++b) result.plans.push_back(sequenceToPlan(state.actions(), b));
  return result;
}

Plan decodeBest(AtomModel& model, const ProblemData& problem, const DecodeOptions& options, torch::Device device) {
  torch::NoGradGuard noGrad;
  model->eval();
  const int transforms = options.augment ? 8 : 1;
  const int perTransform = std::max(1, options.samples);
  std::vector<SquareTransform> views;
  for (int t = 0; t < transforms; ++t) views.push_back(SquareTransform::fromIndex(t));
  // Encode each view once.
  const InstanceBatch viewBatch = makeBatch(std::vector<const ProblemData*>(static_cast<std::size_t>(transforms), &problem),
                                            model->config(), device, views);
  Encoding encoding = model->encoder->forward(viewBatch);
  Rng rng(options.seed);
  Rng* sampler = options.samples > 0 ? &rng : nullptr;
  std::vector<Plan> plans;
  if (device.is_cpu()) {
    // One row at a time through the allocation-free decoder, each view perTransform times
    // from the same keys: nothing is copied per sample.
    const DecoderCache cache = model->decoder->precompute(encoding.nodes);
    for (std::int64_t t = 0; t < transforms; ++t)
      for (int k = 0; k < perTransform; ++k) plans.push_back(decodeRowFast(model, viewBatch, encoding, cache, t, sampler));
  } else {
    // The batched path needs one row per decode.
    std::vector<SquareTransform> rows;
    for (int t = 0; t < transforms; ++t)
      for (int k = 0; k < perTransform; ++k) rows.push_back(views[static_cast<std::size_t>(t)]);
    const InstanceBatch batch = perTransform == 1 ? viewBatch
                                                  : makeBatch(std::vector<const ProblemData*>(rows.size(), &problem),
                                                              model->config(), device, rows);
    if (perTransform > 1) {
      encoding.nodes = encoding.nodes.repeat_interleave(perTransform, 0);
      encoding.graph = encoding.graph.repeat_interleave(perTransform, 0);
    }
    plans = rollout(model, batch, encoding, sampler).plans;
  }
  Plan best;
  double bestEnergy = std::numeric_limits<double>::infinity();
  for (const Plan& plan : plans) {
    const double energy = evaluatePlan(problem, plan).totalEnergyJ;
    if (energy < bestEnergy) {
      bestEnergy = energy;
      best = plan;
    }
  }
  return best;
}

}  // namespace autowpt::neural
