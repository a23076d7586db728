#include "neural/decoding/Decoding.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "search/Split.h"

namespace autowpt::neural {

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

/// The plans a decode compares, and where each view's greedy plan is among them.
struct Candidates {
  std::vector<Plan> plans;
  std::vector<std::size_t> greedyOfView;  ///< index in `plans` of each view's greedy plan
};

/// Batch → encode → rollouts: the whole instance as one batch of its views, encoded once, and
/// from that one session `perTransform` decodes of each view (sampled with `sampler`, else
/// greedy), each view's greedy plan when sampling, and `multistart` greedy decodes per view
/// forced to start at the IoTDs the view's policy rates highest (on the fast path each its own
/// pass, so that a `stop` request ends them between passes).
Candidates decodeCandidates(Policy& policy, const ProblemData& problem, const std::vector<SquareTransform>& views, int perTransform,
                            Rng* sampler, int multistart, torch::Device device, const std::atomic<bool>* stop) {
  const InstanceBatch viewBatch = makeBatch(std::vector<const ProblemData*>(views.size(), &problem), policy->config(), device, views);
  const Encoding encoding = policy->encode(viewBatch);
  const std::unique_ptr<DecodeSession> session = openDecoding(policy, viewBatch, encoding);
  Candidates out;
  std::vector<Plan>& plans = out.plans;
  plans = session->decode({.samples = perTransform, .rng = sampler}).plans;  // rows t·K + k
  if (sampler) {  // each view's greedy plan is a candidate too, so sampling is never worse than greedy
    const std::vector<Plan> greedy = session->decode({}).plans;
    plans.insert(plans.end(), greedy.begin(), greedy.end());
  }
  for (std::size_t t = 0; t < views.size(); ++t) out.greedyOfView.push_back(sampler ? plans.size() - views.size() + t : t);
  if (multistart == 0 || problem.size() == 0) return out;

  std::vector<std::int64_t> startViews, starts;  // per forced decode: its view and its first IoTD
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(views.size()); ++t) {
    // The view's greedy plan already is the decode forced to start where greedy starts.
    const Plan& greedy = plans[out.greedyOfView[static_cast<std::size_t>(t)]];
    const std::int64_t greedyFirst = greedy.routes.empty() ? -1 : static_cast<std::int64_t>(greedy.routes.front().iotds.front()) + 1;
    for (std::int64_t first : session->firstStepRanking(t, multistart))
      if (first != greedyFirst) {
        startViews.push_back(t);
        starts.push_back(first);
      }
  }
  // multistart:1, or fewer IoTDs than starts, decode nothing more: greedy's plan is all there is.
  const std::vector<Plan> forced = session->decodeFrom(startViews, starts, stop);
  plans.insert(plans.end(), forced.begin(), forced.end());
  return out;
}

/// Split → evaluate: each candidate's visiting order cut again where the order says when
/// `split` (forced returns leave every route full), the plan of least total energy kept.
Plan leastEnergy(const ProblemData& problem, std::vector<Plan>& plans, bool split) {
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
  return best;
}

/// The pipeline without re-solving: candidates of every view (and with `reencode` each view's
/// route-by-route plan, whose first route is the view's greedy one), the best after the split.
Plan decodeOnce(Policy& policy, const ProblemData& problem, const DecodeOptions& options, torch::Device device) {
  std::vector<SquareTransform> views;
  for (int t = 0; t < (options.augment ? 8 : 1); ++t) views.push_back(SquareTransform::fromIndex(t));
  Rng rng(options.seed);
  Rng* sampler = options.samples > 0 ? &rng : nullptr;
  Candidates candidates =
      decodeCandidates(policy, problem, views, std::max(1, options.samples), sampler, options.multistart, device, options.stop);
  if (options.reencode)  // candidates too, so +reencode is never worse
    for (std::size_t t = 0; t < views.size() && !(options.stop && *options.stop); ++t) {
      const Plan& greedy = candidates.plans[candidates.greedyOfView[t]];
      const Route* first = greedy.routes.empty() ? nullptr : &greedy.routes.front();
      candidates.plans.push_back(decodeRouteByRoute(policy, problem, views[t], device, first));
    }
  return leastEnergy(problem, candidates.plans, options.split || policy->config().returnsFollowTheState());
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
    serve(openDecoding(policy, batch, policy->encode(batch))->firstRoute(0));
  }
  return plan;
}

Plan decodeBest(Policy& policy, const ProblemData& problem, const DecodeOptions& options, torch::Device device) {
  torch::NoGradGuard noGrad;
  policy->eval();
  Plan best = decodeOnce(policy, problem, options, device);
  if (options.resolveIterations > 0 || options.resolveSeconds > 0.0) best = resolveRoutes(policy, problem, std::move(best), options, device);
  return best;
}

Plan resolveRoutes(Policy& policy, const ProblemData& problem, Plan plan, const DecodeOptions& options, torch::Device device,
                   int* groupsDecoded) {
  constexpr std::size_t kGroupIotds = 100;  // where the model plans best (trained at N 80–250)
  torch::NoGradGuard noGrad;
  policy->eval();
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
    const Plan after = decodeOnce(policy, partProblem, inner, device);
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
