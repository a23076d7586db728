#include "neural/FastDecoder.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace autowpt::neural {

namespace {

/// y = A·x into preallocated y (A: rows × cols, contiguous or a strided view).
void matVec(const torch::Tensor& a, const torch::Tensor& x, torch::Tensor& y) { torch::mv_out(y, a, x); }

}  // namespace

Plan decodeRowFast(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding, const DecoderCache& cache,
                   std::int64_t b, Rng* rng) {
  const ModelConfig& config = model->config();
  const std::int64_t n = batch.sizes[static_cast<std::size_t>(b)] + 1;  // nodes of this row, depot first
  const std::int64_t d = config.embeddingDim, stateDim = 2 * d + 2;
  const int heads = config.glimpseHeads;
  const std::int64_t dh = d / heads;
  auto rows = [&](const torch::Tensor& t) { return t[b].narrow(0, 0, n).contiguous(); };
  const torch::Tensor nodes = rows(encoding.nodes), keys = rows(cache.glimpseKeys), values = rows(cache.glimpseValues),
                      pointerKeys = rows(cache.pointerKeys);
  const torch::Tensor graph = encoding.graph[b].contiguous();
  const auto parameters = model->decoder->named_parameters();
  const torch::Tensor wq = parameters["glimpse_query.weight"];
  const torch::Tensor wc = parameters["pointer_query.weight"];
  const torch::Tensor* woPtr = parameters.find("glimpse_out.weight");

  // Buffers, allocated once.
  torch::Tensor state = torch::empty({stateDim}), query = torch::empty({d}), context = torch::empty({d}),
                mixed = torch::empty({d}), pointerIn = torch::empty({d + stateDim}), pointerQuery = torch::empty({d}),
                scores = torch::empty({n}), weights = torch::empty({n}), logits = torch::empty({n});
  float* s = state.data_ptr<float>();
  std::copy(graph.data_ptr<float>(), graph.data_ptr<float>() + d, s);
  const float* nodeRows = nodes.data_ptr<float>();

  // Environment (float64, as DecodeState).
  const auto x = batch.x[b].contiguous(), y = batch.y[b].contiguous(), dataShare = batch.dataShare[b].contiguous(),
             hoverShare = batch.hoverShare[b].contiguous();
  const double* px = x.data_ptr<double>();
  const double* py = y.data_ptr<double>();
  const double* data = dataShare.data_ptr<double>();
  const double* hover = hoverShare.data_ptr<double>();
  const double flight = batch.flightSharePerMetre[b][0].item<double>();
  const bool rounded = batch.roundedDistances;
  auto distance = [&](std::int64_t i, std::int64_t j) {
    const double dx = px[i] - px[j], dy = py[i] - py[j];
    const double dd = std::sqrt(dx * dx + dy * dy);
    return rounded ? std::floor(dd + 0.5) : dd;
  };
  std::vector<double> depotDistance(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) depotDistance[static_cast<std::size_t>(i)] = distance(0, i);
  std::vector<char> served(static_cast<std::size_t>(n), 0), allowed(static_cast<std::size_t>(n), 0);
  std::int64_t current = 0, left = n - 1, steps = 0;
  double battery = 1.0, storage = 1.0;
  const float scale = 1.0f / std::sqrt(static_cast<float>(d)), headScale = 1.0f / std::sqrt(static_cast<float>(dh));
  const float clip = static_cast<float>(config.tanhClip);

  Plan plan;
  Route route;
  while (left > 0 || current != 0) {
    if (++steps > 2 * n + 2) throw std::runtime_error("decoding did not finish within its step limit");
    // Mask (SPEC §1).
    bool anyIotd = false;
    for (std::int64_t i = 1; i < n; ++i) {
      const bool ok = !served[static_cast<std::size_t>(i)] && data[i] <= storage &&
                      battery - (flight * (distance(current, i) + depotDistance[static_cast<std::size_t>(i)]) + hover[i]) >= 0;
      allowed[static_cast<std::size_t>(i)] = ok;
      anyIotd = anyIotd || ok;
    }
    allowed[0] = current != 0 || !anyIotd;
    if (current == 0 && !anyIotd) throw std::runtime_error("decoding is stuck at the depot");

    // h_s = [h_sa ; h_last ; C_t/C_max ; E_t/E_max]
    std::copy(nodeRows + current * d, nodeRows + (current + 1) * d, s + d);
    s[2 * d] = static_cast<float>(storage);
    s[2 * d + 1] = static_cast<float>(battery);

    // Glimpse over allowed nodes.
    matVec(wq, state, query);
    for (int h = 0; h < heads; ++h) {
      const torch::Tensor keyHead = keys.narrow(1, h * dh, dh), valueHead = values.narrow(1, h * dh, dh);
      torch::Tensor queryHead = query.narrow(0, h * dh, dh), contextHead = context.narrow(0, h * dh, dh);
      matVec(keyHead, queryHead, scores);
      const float* sc = scores.data_ptr<float>();
      float* w = weights.data_ptr<float>();
      float best = -std::numeric_limits<float>::infinity();
      for (std::int64_t i = 0; i < n; ++i)
        if (allowed[static_cast<std::size_t>(i)]) best = std::max(best, sc[i] * headScale);
      float total = 0.0f;
      for (std::int64_t i = 0; i < n; ++i) {
        w[i] = allowed[static_cast<std::size_t>(i)] ? std::exp(sc[i] * headScale - best) : 0.0f;
        total += w[i];
      }
      for (std::int64_t i = 0; i < n; ++i) w[i] /= total;
      torch::mv_out(contextHead, valueHead.t(), weights);
    }
    const torch::Tensor& glimpse = woPtr ? (matVec(*woPtr, context, mixed), mixed) : context;

    // Pointer.
    float* pin = pointerIn.data_ptr<float>();
    std::copy(glimpse.data_ptr<float>(), glimpse.data_ptr<float>() + d, pin);
    std::copy(s, s + stateDim, pin + d);
    matVec(wc, pointerIn, pointerQuery);
    matVec(pointerKeys, pointerQuery, logits);
    float* lg = logits.data_ptr<float>();
    std::int64_t choice = -1;
    if (!rng) {
      float best = -std::numeric_limits<float>::infinity();
      for (std::int64_t i = 0; i < n; ++i) {
        if (!allowed[static_cast<std::size_t>(i)]) continue;
        const float u = clip * std::tanh(lg[i] * scale);
        if (u > best) {
          best = u;
          choice = i;
        }
      }
    } else {
      float best = -std::numeric_limits<float>::infinity();
      for (std::int64_t i = 0; i < n; ++i)
        if (allowed[static_cast<std::size_t>(i)]) best = std::max(best, lg[i] = clip * std::tanh(lg[i] * scale));
      double total = 0.0;
      for (std::int64_t i = 0; i < n; ++i) total += allowed[static_cast<std::size_t>(i)] ? std::exp(static_cast<double>(lg[i] - best)) : 0.0;
      double u = rng->uniform() * total;
      for (std::int64_t i = 0; i < n; ++i) {
        if (!allowed[static_cast<std::size_t>(i)]) continue;
        choice = i;
        if ((u -= std::exp(static_cast<double>(lg[i] - best))) < 0.0) break;
      }
    }

    // Step.
    if (choice == 0) {
      plan.routes.push_back(std::move(route));
      route = Route{};
      battery = storage = 1.0;
    } else {
      battery -= flight * distance(current, choice) + hover[choice];
      storage -= data[choice];
      served[static_cast<std::size_t>(choice)] = 1;
      --left;
      route.iotds.push_back(static_cast<std::size_t>(choice - 1));
    }
    current = choice;
  }
  return plan;
}

}  // namespace autowpt::neural
