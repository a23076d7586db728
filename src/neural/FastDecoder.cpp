#include "neural/FastDecoder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace autowpt::neural {

// CBLAS from the system BLAS (OpenBLAS through Debian's alternatives), called directly: a
// decoding step is a handful of small products, and LibTorch's per-call dispatch would cost
// more than the arithmetic. Declared here because Debian ships no cblas.h with libblas-dev.
extern "C" void cblas_sgemv(int order, int trans, int m, int n, float alpha, const float* a, int lda, const float* x,
                            int incX, float beta, float* y, int incY);

namespace {

constexpr int kRowMajor = 101, kNoTrans = 111, kTrans = 112;

/// y = A·x for a row-major A (rows × cols, rows lda apart).
void matVec(const float* a, int rows, int cols, int lda, const float* x, float* y) {
  cblas_sgemv(kRowMajor, kNoTrans, rows, cols, 1.0f, a, lda, x, 1, 0.0f, y, 1);
}
/// y = Aᵀ·x.
void matTVec(const float* a, int rows, int cols, int lda, const float* x, float* y) {
  cblas_sgemv(kRowMajor, kTrans, rows, cols, 1.0f, a, lda, x, 1, 0.0f, y, 1);
}

}  // namespace

Plan decodeRowFast(AtomModel& model, const InstanceBatch& batch, const Encoding& encoding, const DecoderCache& cache,
                   std::int64_t b, Rng* rng, double* flightMetres, RowTrace* trace, bool firstRouteOnly,
                   std::int64_t forcedFirst, std::vector<float>* firstStepScores) {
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
  const torch::Tensor wq = parameters["glimpse_query.weight"].contiguous();   // (d, 2d + 2)
  const torch::Tensor wc = parameters["pointer_query.weight"].contiguous();   // (d, 3d + 2)
  const torch::Tensor* woPtr = parameters.find("glimpse_out.weight");
  const torch::Tensor wo = woPtr ? woPtr->contiguous() : torch::Tensor();    // (d, d), multi-head only

  // Buffers, allocated once.
  const auto D = static_cast<int>(d), S = static_cast<int>(stateDim), N = static_cast<int>(n), Dh = static_cast<int>(dh);
  std::vector<float> state(static_cast<std::size_t>(S)), query(static_cast<std::size_t>(D)), context(static_cast<std::size_t>(D)),
      pointerIn(static_cast<std::size_t>(D + S)), pointerQuery(static_cast<std::size_t>(D)), scores(static_cast<std::size_t>(N)),
      weights(static_cast<std::size_t>(N)), logits(static_cast<std::size_t>(N));
  float* s = state.data();
  std::copy(graph.data_ptr<float>(), graph.data_ptr<float>() + d, s);
  const float* nodeRows = nodes.data_ptr<float>();
  // Unserved nodes only (the depot stays first): served rows are swapped out, so every step
  // multiplies only the rows that can still be chosen, about half of N on average.
  std::vector<float> keyRows(keys.data_ptr<float>(), keys.data_ptr<float>() + n * d),
      valueRows(values.data_ptr<float>(), values.data_ptr<float>() + n * d),
      pointerRows(pointerKeys.data_ptr<float>(), pointerKeys.data_ptr<float>() + n * d);
  std::vector<std::int64_t> nodeAt(static_cast<std::size_t>(n)), rowOf(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) nodeAt[static_cast<std::size_t>(i)] = rowOf[static_cast<std::size_t>(i)] = i;
  std::int64_t active = n;
  auto retire = [&](std::int64_t node) {
    const std::int64_t row = rowOf[static_cast<std::size_t>(node)], last = active - 1;
    const std::int64_t moved = nodeAt[static_cast<std::size_t>(last)];
    for (std::vector<float>* m : {&keyRows, &valueRows, &pointerRows})
      std::copy(m->begin() + last * d, m->begin() + (last + 1) * d, m->begin() + row * d);
    nodeAt[static_cast<std::size_t>(row)] = moved;
    rowOf[static_cast<std::size_t>(moved)] = row;
    --active;
  };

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
  std::vector<char> allowed(static_cast<std::size_t>(n), 0);  // per active row
  std::int64_t current = 0, left = n - 1, steps = 0;
  double battery = 1.0, storage = 1.0, flown = 0.0;
  const float scale = 1.0f / std::sqrt(static_cast<float>(d));
  float headScale = 1.0f / std::sqrt(static_cast<float>(dh));
  if (cache.glimpseScale.defined()) headScale *= cache.glimpseScale[b].item<float>();  // ESF
  const float clip = static_cast<float>(config.tanhClip);
  // The local term (ModelConfig::localTerm): w and, per step, b_j over the active rows from the
  // distances the mask computes anyway (the k-th nearest allowed found by nth_element).
  const LocalTerm localTerm = config.localTerm;
  const float localWeight = localTerm == LocalTerm::None ? 0.0f : model->decoder->localWeight().item<float>();
  std::vector<double> hereDistance(static_cast<std::size_t>(n)), allowedDistances;
  std::vector<float> bias(static_cast<std::size_t>(n), 0.0f);
  allowedDistances.reserve(static_cast<std::size_t>(n));

  Plan plan;
  Route route;
  while (left > 0 || current != 0) {
    if (++steps > 2 * n + 2) throw std::runtime_error("decoding did not finish within its step limit");
    // Mask (SPEC §1) over the active rows; row 0 is the depot.
    bool anyIotd = false;
    for (std::int64_t r = 1; r < active; ++r) {
      const std::int64_t i = nodeAt[static_cast<std::size_t>(r)];
      // One square root per row: the plain distance is kept for the local term, the mask uses
      // it under the scenario's distance rule (as distance() does).
      const double dx = px[current] - px[i], dy = py[current] - py[i], plain = std::sqrt(dx * dx + dy * dy);
      hereDistance[static_cast<std::size_t>(r)] = plain;
      const double here = rounded ? std::floor(plain + 0.5) : plain;
      const bool ok = data[i] <= storage &&
                      battery - (flight * (here + depotDistance[static_cast<std::size_t>(i)]) + hover[i]) >= 0;
      allowed[static_cast<std::size_t>(r)] = ok;
      anyIotd = anyIotd || ok;
    }
    allowed[0] = current != 0 || !anyIotd;
    if (current == 0 && !anyIotd) throw std::runtime_error("decoding is stuck at the depot");
    const int M = static_cast<int>(active);
    if (localTerm != LocalTerm::None) {
      // As localTermBias: plain Euclidean d_j, d_(k) the k-th smallest allowed one (or the
      // largest when fewer are allowed), then b_j.
      allowedDistances.clear();
      const double dx = px[0] - px[current], dy = py[0] - py[current];
      hereDistance[0] = std::sqrt(dx * dx + dy * dy);  // the depot's row; the IoTDs' came with the mask
      for (int r = 0; r < M; ++r)
        if (allowed[static_cast<std::size_t>(r)]) allowedDistances.push_back(hereDistance[static_cast<std::size_t>(r)]);
      const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(config.localK), static_cast<std::size_t>(n));
      double dk;
      if (allowedDistances.size() >= k) {
        std::nth_element(allowedDistances.begin(), allowedDistances.begin() + static_cast<std::ptrdiff_t>(k - 1), allowedDistances.end());
        dk = allowedDistances[k - 1];
      } else {
        dk = *std::max_element(allowedDistances.begin(), allowedDistances.end());
      }
      dk = std::max(dk, 1e-9);
      for (int r = 0; r < M; ++r) {
        const double dj = hereDistance[static_cast<std::size_t>(r)], ratio = dj / dk;
        const bool near = allowed[static_cast<std::size_t>(r)] && dj <= dk;
        bias[static_cast<std::size_t>(r)] = static_cast<float>(
            localTerm == LocalTerm::Log ? (near ? -std::log(std::max(ratio, 1e-3)) : 0.0) : (near ? -ratio : -1.0));
      }
    }
    if (trace) {
      trace->current.push_back(current);
      trace->storage.push_back(storage);
      trace->battery.push_back(battery);
      const std::size_t offset = trace->mask.size();
      trace->mask.resize(offset + static_cast<std::size_t>(n), 0);
      for (std::int64_t r = 0; r < active; ++r)
        trace->mask[offset + static_cast<std::size_t>(nodeAt[static_cast<std::size_t>(r)])] = allowed[static_cast<std::size_t>(r)];
    }

    // h_s = [h_sa ; h_last ; C_t/C_max ; E_t/E_max]
    std::copy(nodeRows + current * d, nodeRows + (current + 1) * d, s + d);
    s[2 * d] = static_cast<float>(storage);
    s[2 * d + 1] = static_cast<float>(battery);

    // Glimpse over allowed nodes, head by head (columns h·dh … of the keys and values).
    matVec(wq.data_ptr<float>(), D, S, S, s, query.data());
    for (int h = 0; h < heads; ++h) {
      matVec(keyRows.data() + h * Dh, M, Dh, D, query.data() + h * Dh, scores.data());
      const float* sc = scores.data();
      float* w = weights.data();
      float best = -std::numeric_limits<float>::infinity();
      for (int i = 0; i < M; ++i)
        if (allowed[static_cast<std::size_t>(i)]) best = std::max(best, sc[i] * headScale);
      float total = 0.0f;
      for (int i = 0; i < M; ++i) {
        w[i] = allowed[static_cast<std::size_t>(i)] ? std::exp(sc[i] * headScale - best) : 0.0f;
        total += w[i];
      }
      for (int i = 0; i < M; ++i) w[i] /= total;
      matTVec(valueRows.data() + h * Dh, M, Dh, D, w, context.data() + h * Dh);
    }
    // Pointer query W_c [c ; h_s] (multi-head glimpses first mix their heads).
    float* pin = pointerIn.data();
    if (wo.defined()) matVec(wo.data_ptr<float>(), D, D, D, context.data(), pin);
    else std::copy(context.begin(), context.end(), pin);
    std::copy(s, s + stateDim, pin + d);
    matVec(wc.data_ptr<float>(), D, D + S, D + S, pin, pointerQuery.data());
    matVec(pointerRows.data(), M, D, D, pointerQuery.data(), logits.data());
    float* lg = logits.data();
    std::int64_t choice = -1;
    if (firstStepScores) {
      firstStepScores->assign(static_cast<std::size_t>(n), -std::numeric_limits<float>::infinity());
      for (int r = 0; r < M; ++r)
        if (allowed[static_cast<std::size_t>(r)])
          (*firstStepScores)[static_cast<std::size_t>(nodeAt[static_cast<std::size_t>(r)])] =
              clip * std::tanh(lg[r] * scale) + localWeight * bias[static_cast<std::size_t>(r)];
      return Plan{};
    }
    if (steps == 1 && forcedFirst >= 1) {
      if (forcedFirst >= n || !allowed[static_cast<std::size_t>(rowOf[static_cast<std::size_t>(forcedFirst)])])
        throw std::logic_error("a forced first IoTD that is not allowed");
      choice = forcedFirst;
    } else if (!rng) {
      // Ties go to the lower node number, as argmax over the full row does.
      float best = -std::numeric_limits<float>::infinity();
      for (int r = 0; r < M; ++r) {
        if (!allowed[static_cast<std::size_t>(r)]) continue;
        const float u = clip * std::tanh(lg[r] * scale) + localWeight * bias[static_cast<std::size_t>(r)];
        const std::int64_t node = nodeAt[static_cast<std::size_t>(r)];
        if (u > best || (u == best && node < choice)) {
          best = u;
          choice = node;
        }
      }
    } else {
      float best = -std::numeric_limits<float>::infinity();
      for (int r = 0; r < M; ++r)
        if (allowed[static_cast<std::size_t>(r)])
          best = std::max(best, lg[r] = clip * std::tanh(lg[r] * scale) + localWeight * bias[static_cast<std::size_t>(r)]);
      double total = 0.0;
      for (int r = 0; r < M; ++r) total += allowed[static_cast<std::size_t>(r)] ? std::exp(static_cast<double>(lg[r] - best)) : 0.0;
      double u = rng->uniform() * total;
      for (int r = 0; r < M; ++r) {
        if (!allowed[static_cast<std::size_t>(r)]) continue;
        choice = nodeAt[static_cast<std::size_t>(r)];
        if ((u -= std::exp(static_cast<double>(lg[r] - best))) < 0.0) break;
      }
    }

    // Step.
    if (trace) trace->action.push_back(choice);
    flown += distance(current, choice);
    if (choice == 0) {
      plan.routes.push_back(std::move(route));
      route = Route{};
      battery = storage = 1.0;
      if (firstRouteOnly) break;
    } else {
      battery -= flight * distance(current, choice) + hover[choice];
      storage -= data[choice];
      retire(choice);
      --left;
      route.iotds.push_back(static_cast<std::size_t>(choice - 1));
    }
    current = choice;
  }
  if (flightMetres) *flightMetres = flown;
  return plan;
}

}  // namespace autowpt::neural
