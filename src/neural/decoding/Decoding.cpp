#include "neural/decoding/Decoding.h"

#include "search/Split.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string_view>

#include "neural/decoding/FastDecoder.h"
#include "system/InputError.h"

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

bool useFastPath(Policy& policy, torch::Device device) { return device.is_cpu() && policy->decoder->hasRowPath(); }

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

}  // namespace

Rollout decodeRows(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, Rng* rng, bool record, std::int64_t K,
                   const std::vector<std::int64_t>* forcedFirst, const DecodeContext* given, std::vector<Rng>* instanceRngs) {
  torch::NoGradGuard noGrad;
  const auto device = encoding.nodes.device();
  if (!useFastPath(policy, device)) {
    const torch::Tensor forced = forcedFirst ? torch::tensor(*forcedFirst, torch::kInt64).to(device) : torch::Tensor();
    Rollout result = rollout(policy, batch, encoding, rng, record, forced, K, instanceRngs);
    result.logProbability = torch::Tensor();  // as the fast path: use replay
    return result;
  }
  // One row at a time from the instance's one context (its keys), so nothing is copied per sample.
  std::unique_ptr<DecodeContext> started;
  if (!given) started = policy->decoder->start(batch, encoding, 1);
  const DecodeContext& context = given ? *given : *started;
  const std::int64_t rows = batch.batchSize * K;
  Rollout result;
  result.flightMetres = torch::zeros({rows}, torch::kFloat64);
  std::vector<RowTrace> traces(static_cast<std::size_t>(record ? rows : 0));
  std::vector<std::int64_t> rowSizes;
  for (std::int64_t row = 0; row < rows; ++row) {
    const std::int64_t b = row / K;
    rowSizes.push_back(batch.sizes[static_cast<std::size_t>(b)]);
    double flown = 0.0;
    RowDecode how;
    how.rng = instanceRngs ? &(*instanceRngs)[static_cast<std::size_t>(b)] : rng;
    how.flightMetres = &flown;
    how.trace = record ? &traces[static_cast<std::size_t>(row)] : nullptr;
    how.forcedFirst = forcedFirst ? (*forcedFirst)[static_cast<std::size_t>(row)] : -1;
    result.plans.push_back(rowSizes.back() == 0 ? Plan{} : decodeRowFast(policy, batch, context, b, how));
    result.flightMetres[row] = flown;
  }
  result.flightMetres = result.flightMetres.to(device);
  if (record) result.record = recordOfTraces(traces, rowSizes, batch.nodes, device);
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

namespace {

/// The K nodes ≥ 1 of `scores` (n entries) with the highest finite scores, best first; ties to
/// the lower node, as greedy's argmax.
std::vector<std::int64_t> bestNodes(const float* scores, std::int64_t n, int K) {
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

}  // namespace

std::vector<std::int64_t> firstStepRanking(Policy& policy, const InstanceBatch& batch, const Encoding& encoding,
                                           const DecodeContext* context, std::int64_t b, int K) {
  const auto n = static_cast<std::int64_t>(batch.sizes[static_cast<std::size_t>(b)]) + 1;
  if (useFastPath(policy, encoding.nodes.device())) {
    if (!context) throw std::logic_error("firstStepRanking: the fast path needs a started context");
    std::vector<float> scores;
    RowDecode how;
    how.firstStepScores = &scores;
    decodeRowFast(policy, batch, *context, b, how);
    return bestNodes(scores.data(), n, K);
  }
  const torch::Tensor all = firstStepLogProbabilities(policy, batch, encoding);  // row b's, the others ride along
  return bestNodes(all[b].data_ptr<float>(), n, K);
}

std::vector<std::vector<std::int64_t>> firstStepRankings(Policy& policy, const InstanceBatch& batch, const Encoding& encoding, int K) {
  const torch::Tensor all = firstStepLogProbabilities(policy, batch, encoding);
  std::vector<std::vector<std::int64_t>> out;
  for (std::int64_t b = 0; b < batch.batchSize; ++b)
    out.push_back(bestNodes(all[b].data_ptr<float>(), static_cast<std::int64_t>(batch.sizes[static_cast<std::size_t>(b)]) + 1, K));
  return out;
}

namespace {

/// The IoTDs `iotds` of `whole` as an instance of their own that keeps the whole instance's
/// frame, so their features do not change when the frame is their bounding box (docs/model.md):
/// shifted to the frame's corner, in an S × S area. Distances, and so energies, are unchanged.
Scenario subsetInWholeFrame(const Scenario& whole, const std::vector<std::size_t>& iotds) {
  const Point origin = whole.frameOrigin();
  const double side = whole.scaleM();
  auto shifted = [&](Point q) { return Point{q.x - origin.x, q.y - origin.y}; };
  Scenario part = whole;
  part.area = Area{side, side};
  part.depot = shifted(whole.depot);
  part.iotds.clear();
  for (std::size_t i : iotds) {
    part.iotds.push_back(whole.iotds[i]);
    part.iotds.back().position = shifted(whole.iotds[i].position);
  }
  return part;
}

struct Candidates {
  std::vector<Plan> plans;
  std::vector<std::size_t> greedyOfView;  ///< index in `plans` of each view's greedy plan
};

/// The whole instance encoded once per view; `perTransform` decodes of each view (sampled with
/// `sampler`, else greedy), plus each view's greedy plan when sampling, plus `multistart`
/// greedy plans per view forced to start at the IoTDs the view's policy rates highest (on the
/// fast path each its own pass, so that a `stop` request ends them between passes).
Candidates decodeWhole(Policy& policy, const ProblemData& problem, const std::vector<SquareTransform>& views,
                       int perTransform, Rng* sampler, int multistart, torch::Device device, const std::atomic<bool>* stop) {
  const InstanceBatch viewBatch = makeBatch(std::vector<const ProblemData*>(views.size(), &problem), policy->config(), device, views);
  const Encoding encoding = policy->encode(viewBatch);
  Candidates out;
  std::vector<Plan>& plans = out.plans;
  // On the fast path every decode below shares one context: the keys are projected once.
  const bool fast = useFastPath(policy, device);
  const std::unique_ptr<DecodeContext> context = fast ? policy->decoder->start(viewBatch, encoding, 1) : nullptr;
  // Each view perTransform times (rows t·K + k), from the view's one encoding.
  plans = decodeRows(policy, viewBatch, encoding, sampler, false, perTransform, nullptr, context.get()).plans;
  if (sampler) {  // each view's greedy plan is a candidate too, so sampling is never worse than greedy
    const Rollout greedy = decodeRows(policy, viewBatch, encoding, nullptr, false, 1, nullptr, context.get());
    plans.insert(plans.end(), greedy.plans.begin(), greedy.plans.end());
  }
  for (std::size_t t = 0; t < views.size(); ++t) out.greedyOfView.push_back(sampler ? plans.size() - views.size() + t : t);
  if (multistart == 0 || problem.size() == 0) return out;

  std::vector<std::int64_t> starts, rows;  // per forced decode: its first IoTD and its view
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(views.size()); ++t) {
    // The view's greedy plan already is the decode forced to start where greedy starts.
    const Plan& greedy = plans[out.greedyOfView[static_cast<std::size_t>(t)]];
    const std::int64_t greedyFirst = greedy.routes.empty() ? -1 : static_cast<std::int64_t>(greedy.routes.front().iotds.front()) + 1;
    for (std::int64_t first : firstStepRanking(policy, viewBatch, encoding, context.get(), t, multistart))
      if (first != greedyFirst) {
        starts.push_back(first);
        rows.push_back(t);
      }
  }
  if (starts.empty()) return out;  // multistart:1, or fewer IoTDs than starts: greedy's plan is all there is
  if (fast) {
    // From the views' one context: the keys are not projected again per start.
    for (std::size_t k = 0; k < starts.size() && !(stop && *stop); ++k) {
      RowDecode how;
      how.forcedFirst = starts[k];
      plans.push_back(decodeRowFast(policy, viewBatch, *context, rows[k], how));
    }
  } else {
    const torch::Tensor index = torch::tensor(rows, torch::kInt64).to(device);
    const InstanceBatch batch = selectRows(viewBatch, rows);
    const Encoding rowEncoding{encoding.nodes.index_select(0, index), encoding.graph.index_select(0, index)};
    const Rollout forced = rollout(policy, batch, rowEncoding, nullptr, false, torch::tensor(starts, torch::kInt64).to(device));
    plans.insert(plans.end(), forced.plans.begin(), forced.plans.end());
  }
  return out;
}

}  // namespace

Plan decodeRouteByRoute(Policy& policy, const ProblemData& problem, SquareTransform view, torch::Device device,
                        const Route* firstRoute) {
  torch::NoGradGuard noGrad;
  policy->eval();
  const Scenario& whole = problem.scenario();

  std::vector<std::size_t> left(problem.size());  // IoTDs of `problem` not served yet
  for (std::size_t i = 0; i < left.size(); ++i) left[i] = i;
  Plan plan;
  auto serve = [&](const Route& route) {  // route: indices into `left`
    plan.routes.emplace_back();
    std::vector<char> served(left.size(), 0);
    for (std::size_t k : route.iotds) {
      plan.routes.back().iotds.push_back(left[k]);
      served[k] = 1;
    }
    std::vector<std::size_t> next;
    for (std::size_t k = 0; k < left.size(); ++k)
      if (!served[k]) next.push_back(left[k]);
    left = std::move(next);
  };
  if (firstRoute && !left.empty()) serve(*firstRoute);  // `left` is still every IoTD
  while (!left.empty()) {
    const Scenario rest = subsetInWholeFrame(whole, left);
    const ProblemData restProblem(rest);
    const InstanceBatch batch = makeBatch({&restProblem}, policy->config(), device, {view});
    const Encoding encoding = policy->encode(batch);
    if (useFastPath(policy, device)) {
      RowDecode how;
      how.firstRouteOnly = true;
      serve(decodeRowFast(policy, batch, *policy->decoder->start(batch, encoding, 1), 0, how).routes.front());
    } else {
      // The batched path has no early stop: it decodes the rest whole and keeps the first route.
      serve(rollout(policy, batch, encoding, nullptr).plans.front().routes.front());
    }
  }
  return plan;
}

Plan decodeBest(Policy& policy, const ProblemData& problem, const DecodeOptions& options, torch::Device device) {
  torch::NoGradGuard noGrad;
  policy->eval();
  const int transforms = options.augment ? 8 : 1;
  const int perTransform = std::max(1, options.samples);
  std::vector<SquareTransform> views;
  for (int t = 0; t < transforms; ++t) views.push_back(SquareTransform::fromIndex(t));
  Rng rng(options.seed);
  Rng* sampler = options.samples > 0 ? &rng : nullptr;
  Candidates candidates = decodeWhole(policy, problem, views, perTransform, sampler, options.multistart, device, options.stop);
  std::vector<Plan>& plans = candidates.plans;
  if (options.reencode)  // candidates too, so +reencode is never worse
    for (std::size_t t = 0; t < views.size() && !(options.stop && *options.stop); ++t) {
      // Its first route is the view's greedy one (the first UAV sees the whole instance).
      const Plan& greedy = plans[candidates.greedyOfView[t]];
      const Route* first = greedy.routes.empty() ? nullptr : &greedy.routes.front();
      Plan byRoute = decodeRouteByRoute(policy, problem, views[t], device, first);
      plans.push_back(std::move(byRoute));
    }
  // A decode's visiting order cut again where the order says (forced returns leave every route
  // full): each candidate is split before the candidates are compared.
  const bool split = options.split || policy->config().returnsFollowTheState();
  Plan best;
  double bestEnergy = std::numeric_limits<double>::infinity();
  for (Plan& plan : plans) {
    if (split) plan = search::splitPlan(problem, plan);
    const double energy = evaluatePlan(problem, plan).totalEnergyJ;
    if (energy < bestEnergy) {
      bestEnergy = energy;
      best = plan;
    }
  }
  if (options.resolveIterations > 0 || options.resolveSeconds > 0.0) best = resolveRoutes(policy, problem, std::move(best), options, device);
  return best;
}

Plan resolveRoutes(Policy& policy, const ProblemData& problem, Plan plan, const DecodeOptions& options, torch::Device device,
                   int* groupsDecoded) {
  constexpr std::size_t kGroupIotds = 100;  // where the model plans best (trained at N 80–250)
  if (groupsDecoded) *groupsDecoded = 0;
  // Without sampling a group's decode is a function of the group alone, and the group of a seed
  // route a function of the plan: a seed tried since the plan last changed would give what it
  // gave, so it is not decoded again, and once every seed has been tried nothing can change.
  const bool deterministic = options.samples == 0;
  std::vector<char> triedSinceChange(plan.routes.size(), 0);
  std::size_t tried = 0;
  const auto start = std::chrono::steady_clock::now();
  auto outOfTime = [&](int done) {
    if (options.stop && *options.stop) return true;
    if (options.resolveIterations > 0) return done >= options.resolveIterations;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= options.resolveSeconds;
  };
  DecodeOptions inner = options;  // the same decode for each group, without resolving again
  inner.resolveIterations = 0;
  inner.resolveSeconds = 0.0;
  Rng rng(options.seed ^ 0x5e501feULL);
  const Scenario& whole = problem.scenario();
  for (int done = 0; !outOfTime(done) && plan.routes.size() > 0; ++done) {
    // A random route and the routes whose centroids are nearest to its centroid.
    const std::size_t seed = static_cast<std::size_t>(rng.below(plan.routes.size()));
    if (deterministic) {
      if (triedSinceChange[seed]) {
        rng.next();  // the draw the decode's seed would take: the same plans as decoding it again
        continue;
      }
      triedSinceChange[seed] = 1;
      ++tried;
    }
    std::vector<Point> centroids;
    for (const Route& r : plan.routes) {
      Point c{0.0, 0.0};
      for (std::size_t i : r.iotds) c = {c.x + problem.position(i).x / r.iotds.size(), c.y + problem.position(i).y / r.iotds.size()};
      centroids.push_back(c);
    }
    std::vector<std::size_t> order(plan.routes.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    auto gap = [&](std::size_t k) { return std::hypot(centroids[k].x - centroids[seed].x, centroids[k].y - centroids[seed].y); };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return gap(a) != gap(b) ? gap(a) < gap(b) : a < b; });
    std::vector<std::size_t> group, members;  // route numbers; their IoTDs
    for (std::size_t k : order) {
      if (members.size() >= kGroupIotds) break;
      group.push_back(k);
      members.insert(members.end(), plan.routes[k].iotds.begin(), plan.routes[k].iotds.end());
    }
    // The group as an instance of its own in the whole instance's frame: same depot, UAV, radio.
    const Scenario part = subsetInWholeFrame(whole, members);
    const ProblemData partProblem(part);
    Plan before;
    std::size_t next = 0;
    for (std::size_t k : group) {
      before.routes.emplace_back();
      for (std::size_t m = 0; m < plan.routes[k].iotds.size(); ++m) before.routes.back().iotds.push_back(next++);
    }
    inner.seed = rng.next();
    const Plan after = decodeBest(policy, partProblem, inner, device);
    if (groupsDecoded) ++*groupsDecoded;
    if (!(evaluatePlan(partProblem, after).totalEnergyJ < evaluatePlan(partProblem, before).totalEnergyJ - 1e-9)) {
      if (deterministic && tried == plan.routes.size()) break;
      continue;
    }
    // Accepted: the group's routes replaced by the new ones, in the whole instance's numbering.
    std::vector<char> inGroup(plan.routes.size(), 0);
    for (std::size_t k : group) inGroup[k] = 1;
    Plan improved;
    improved.solver = plan.solver;
    improved.model = plan.model;
    for (std::size_t k = 0; k < plan.routes.size(); ++k)
      if (!inGroup[k]) improved.routes.push_back(plan.routes[k]);
    for (const Route& r : after.routes) {
      improved.routes.emplace_back();
      for (std::size_t i : r.iotds) improved.routes.back().iotds.push_back(members[i]);
    }
    plan = std::move(improved);
    triedSinceChange.assign(plan.routes.size(), 0);
    tried = 0;
  }
  return plan;
}

}  // namespace autowpt::neural
