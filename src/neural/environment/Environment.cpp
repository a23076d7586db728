#include "neural/environment/Environment.h"

#include "search/SearchData.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace autowpt::neural {

namespace {

/// Graph edges of one instance (IoTD node numbers 1 … N): pairs within range, or k nearest
/// made symmetric, plus self loops.
std::vector<std::pair<std::int64_t, std::int64_t>> graphEdges(const ProblemData& p, const ModelConfig& config) {
  const std::size_t n = p.size();
  std::vector<std::pair<std::int64_t, std::int64_t>> edges;
  for (std::size_t i = 0; i < n; ++i) edges.emplace_back(i + 1, i + 1);
  if (config.nearestK > 0) {
    // The local search's neighbour lists use the same node numbers (0 depot, i + 1 IoTD i).
    const auto lists = search::nearestNeighbours(search::SearchData(p), config.nearestK);
    std::vector<std::pair<std::int64_t, std::int64_t>> undirected;
    for (std::size_t u = 1; u < lists.size(); ++u)
      for (int v : lists[u])
        undirected.emplace_back(std::min<std::int64_t>(static_cast<std::int64_t>(u), v), std::max<std::int64_t>(static_cast<std::int64_t>(u), v));
    std::sort(undirected.begin(), undirected.end());
    undirected.erase(std::unique(undirected.begin(), undirected.end()), undirected.end());
    for (auto [a, b] : undirected) {
      edges.emplace_back(a, b);
      edges.emplace_back(b, a);
    }
  } else {
    // A grid of range-sized cells keeps this near linear in N.
    const double r = config.commRangeM;
    std::vector<std::tuple<std::int64_t, std::int64_t, std::size_t>> cells;
    cells.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      cells.emplace_back(static_cast<std::int64_t>(std::floor(p.position(i).x / r)),
                         static_cast<std::int64_t>(std::floor(p.position(i).y / r)), i);
    std::sort(cells.begin(), cells.end());
    auto cellRange = [&](std::int64_t cx, std::int64_t cy) {
      auto lo = std::lower_bound(cells.begin(), cells.end(), std::make_tuple(cx, cy, std::size_t{0}));
      auto hi = std::lower_bound(cells.begin(), cells.end(), std::make_tuple(cx, cy + 1, std::size_t{0}));
      return std::make_pair(lo, hi);
    };
    for (const auto& [cx, cy, i] : cells)
      for (std::int64_t dx = -1; dx <= 1; ++dx)
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          auto [lo, hi] = cellRange(cx + dx, cy + dy);
          for (auto it = lo; it != hi; ++it) {
            const std::size_t j = std::get<2>(*it);
            if (j != i && p.distance(i, j) <= r) edges.emplace_back(i + 1, j + 1);
          }
        }
  }
  return edges;
}

/// (B, A, nodes) membership of every real node in the cells of the area grids (kAreaGrids) over
/// the normalised square: the cell of coordinate u ∈ [0, 1] is ⌊u·g⌋ (u = 1 in the last cell).
/// features (B, nodes, F) and depot (B, 2) hold the normalised coordinates (CPU).
torch::Tensor areaMembership(const torch::Tensor& features, const torch::Tensor& depot, const std::vector<std::int64_t>& sizes) {
  const std::int64_t B = features.size(0);
  torch::Tensor members = torch::zeros({B, kAreaCells, features.size(1)});
  auto ma = members.accessor<float, 3>();
  auto fa = features.accessor<float, 3>();
  auto da = depot.accessor<float, 2>();
  for (std::int64_t b = 0; b < B; ++b)
    for (std::int64_t i = 0; i <= sizes[static_cast<std::size_t>(b)]; ++i) {
      const float u = i == 0 ? da[b][0] : fa[b][i][0], v = i == 0 ? da[b][1] : fa[b][i][1];
      std::int64_t offset = 0;
      for (const int g : kAreaGrids) {
        auto cell = [g](float w) { return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(w * g)), 0, g - 1); };
        ma[b][offset + cell(u) * g + cell(v)][i] = 1.0f;
        offset += g * g;
      }
    }
  return members;
}

/// (B, nodes, k + 2) int64: each node's depot, itself and k nearest nodes (an IoTD's from the
/// local search's grid lists, the depot's by a partial sort); rows of padding point at 0.
torch::Tensor attentionNeighbours(const std::vector<const ProblemData*>& problems, int k, std::int64_t nodes) {
  const auto B = static_cast<std::int64_t>(problems.size()), M = static_cast<std::int64_t>(k) + 2;
  torch::Tensor out = torch::zeros({B, nodes, M}, torch::kInt64);
  auto all = out.accessor<std::int64_t, 3>();
  for (std::int64_t b = 0; b < B; ++b) {
    const ProblemData& p = *problems[static_cast<std::size_t>(b)];
    const auto n = static_cast<std::int64_t>(p.size());
    auto rows = all[b];
    const search::SearchData data(p);
    const auto lists = search::nearestNeighbours(data, k);
    for (std::int64_t u = 1; u <= n; ++u) {
      rows[u][0] = 0;
      rows[u][1] = u;
      const auto& list = lists[static_cast<std::size_t>(u)];
      // Fewer than k others (a tiny instance): the rest repeat the node itself.
      for (std::int64_t j = 0; j < k; ++j) rows[u][2 + j] = j < static_cast<std::int64_t>(list.size()) ? list[static_cast<std::size_t>(j)] : u;
    }
    std::vector<std::int64_t> byDistance(static_cast<std::size_t>(n));
    for (std::int64_t i = 0; i < n; ++i) byDistance[static_cast<std::size_t>(i)] = i + 1;
    const std::int64_t depotK = std::min<std::int64_t>(k + 1, n);
    std::partial_sort(byDistance.begin(), byDistance.begin() + depotK, byDistance.end(), [&](std::int64_t a, std::int64_t c) {
      const double da = p.distanceToDepot(static_cast<std::size_t>(a - 1)), dc = p.distanceToDepot(static_cast<std::size_t>(c - 1));
      return da < dc || (da == dc && a < c);
    });
    for (std::int64_t j = 0; j + 1 < M; ++j) rows[0][1 + j] = j < depotK ? byDistance[static_cast<std::size_t>(j)] : 0;
  }
  return out;
}

/// A batch's tensors while they are filled, on the CPU.
struct HostBatch {
  torch::Tensor features, depot, padding, x, y, dataShare, hoverShare, flight, scales;
  std::vector<std::int64_t> source, target, instance;  ///< the graph's edges, node numbers over the batch
  std::vector<float> edgeCount;

  HostBatch(std::int64_t B, std::int64_t nodes, std::int64_t F) : edgeCount(static_cast<std::size_t>(B), 0.0f) {
    const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
    features = torch::zeros({B, nodes, F});
    depot = torch::zeros({B, 2});
    padding = torch::ones({B, nodes}, torch::kBool);
    x = torch::zeros({B, nodes}, f64);
    y = torch::zeros({B, nodes}, f64);
    dataShare = torch::zeros({B, nodes}, f64);
    hoverShare = torch::zeros({B, nodes}, f64);
    flight = torch::zeros({B, 1}, f64);
    scales = torch::ones({B}, f64);
  }
};

/// Instance b's row of every tensor (its features seen through `t`) and its graph's edges, from
/// its environment constants `row`.
void fillInstance(HostBatch& h, std::int64_t b, std::int64_t nodes, const ProblemData& p, const environment::RowConstants& row,
                  const ModelConfig& config, SquareTransform t) {
  const Scenario& s = p.scenario();
  const Point origin = s.frameOrigin();
  const double scale = s.scaleM();
  h.scales[b] = scale;
  auto normalised = [&](Point q) {
    double u = (q.x - origin.x) / scale, v = (q.y - origin.y) / scale;
    if (t.swapXY) std::swap(u, v);
    if (t.flipX) u = 1.0 - u;
    if (t.flipY) v = 1.0 - v;
    return std::make_pair(u, v);
  };
  auto fa = h.features.accessor<float, 3>();
  auto da = h.depot.accessor<float, 2>();
  auto pa = h.padding.accessor<bool, 2>();
  auto xa = h.x.accessor<double, 2>(), ya = h.y.accessor<double, 2>();
  auto dsa = h.dataShare.accessor<double, 2>(), hsa = h.hoverShare.accessor<double, 2>();
  const std::int64_t F = h.features.size(2);
  pa[b][0] = false;
  const auto [du, dv] = normalised(s.depot);
  da[b][0] = static_cast<float>(du);
  da[b][1] = static_cast<float>(dv);
  xa[b][0] = row.x[0];
  ya[b][0] = row.y[0];
  h.flight[b][0] = row.flightSharePerMetre;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto node = static_cast<std::int64_t>(i + 1);
    pa[b][node] = false;
    const auto [u, v] = normalised(p.position(i));
    fa[b][node][0] = static_cast<float>(u);
    fa[b][node][1] = static_cast<float>(v);
    fa[b][node][2] = static_cast<float>(row.dataShare[i + 1]);
    if (F == 4) fa[b][node][3] = static_cast<float>(row.hoverShare[i + 1]);
    xa[b][node] = row.x[i + 1];
    ya[b][node] = row.y[i + 1];
    dsa[b][node] = row.dataShare[i + 1];
    hsa[b][node] = row.hoverShare[i + 1];
  }
  const std::size_t before = h.instance.size();
  for (auto [i, j] : graphEdges(p, config)) {
    h.source.push_back(b * nodes + i);
    h.target.push_back(b * nodes + j);
    h.instance.push_back(b);
  }
  h.edgeCount[static_cast<std::size_t>(b)] = static_cast<float>(h.instance.size() - before);
}

/// The filled tensors on `device`.
void moveToDevice(HostBatch& h, InstanceBatch& batch, torch::Device device) {
  auto longTensor = [](const std::vector<std::int64_t>& v) {
    return torch::from_blob(const_cast<std::int64_t*>(v.data()), {static_cast<std::int64_t>(v.size())}, torch::kInt64).clone();
  };
  batch.iotdFeatures = h.features.to(device);
  batch.depotFeatures = h.depot.to(device);
  batch.padding = h.padding.to(device);
  batch.edgeSource = longTensor(h.source).to(device);
  batch.edgeTarget = longTensor(h.target).to(device);
  batch.edgeInstance = longTensor(h.instance).to(device);
  batch.edgeCount = torch::from_blob(h.edgeCount.data(), {batch.batchSize}, torch::kFloat32).clone().to(device);
  batch.x = h.x.to(device);
  batch.y = h.y.to(device);
  batch.dataShare = h.dataShare.to(device);
  batch.hoverShare = h.hoverShare.to(device);
  batch.flightSharePerMetre = h.flight.to(device);
  batch.scale = h.scales.to(device);
}

/// What the config's attention and size scaling need: area memberships, attention neighbours,
/// ESF's logit factors.
void addAttentionExtras(InstanceBatch& batch, const HostBatch& h, const std::vector<const ProblemData*>& problems, const ModelConfig& config,
                        torch::Device device) {
  const std::int64_t B = batch.batchSize;
  if (config.attention == Attention::Area) batch.areaMembers = areaMembership(h.features, h.depot, batch.sizes).to(device);
  if (config.sparseEncoder(batch.nodes - 1)) {
    batch.attentionNeighbours = attentionNeighbours(problems, config.sparseK, batch.nodes).to(device);
    if (config.esfTrainN > 0)
      batch.neighbourLogitScale = torch::full({B}, static_cast<float>(config.esfFactor(config.sparseK + 1)), torch::kFloat32).to(device);
  }
  if (config.esfTrainN > 0) {
    torch::Tensor factors = torch::empty({B}, torch::kFloat32);
    for (std::int64_t b = 0; b < B; ++b) factors[b] = static_cast<float>(config.esfFactor(batch.sizes[static_cast<std::size_t>(b)]));
    batch.logitScale = factors.to(device);
  }
}

}  // namespace

InstanceBatch makeBatch(const std::vector<const ProblemData*>& problems, const ModelConfig& config,
                        torch::Device device, const std::vector<SquareTransform>& transforms) {
  InstanceBatch batch;
  batch.batchSize = static_cast<std::int64_t>(problems.size());
  batch.returns = config.returns;
  std::int64_t maxN = 0;
  for (const ProblemData* p : problems) {
    batch.sizes.push_back(static_cast<std::int64_t>(p->size()));
    maxN = std::max(maxN, batch.sizes.back());
  }
  batch.nodes = maxN + 1;
  HostBatch host(batch.batchSize, batch.nodes, config.featureCount());
  for (std::int64_t b = 0; b < batch.batchSize; ++b) {
    const ProblemData& p = *problems[static_cast<std::size_t>(b)];
    batch.roundedDistances = batch.roundedDistances || p.scenario().distanceRule == DistanceRule::RoundedEuclidean;
    batch.rows.push_back(environment::rowConstants(p));
    fillInstance(host, b, batch.nodes, p, batch.rows.back(), config, transforms.empty() ? SquareTransform{} : transforms[static_cast<std::size_t>(b)]);
  }
  // DecodeState applies one distance rule to the whole batch (rounded if any instance is), and
  // so does the row form, so that the two decide alike on every batch.
  for (environment::RowConstants& row : batch.rows) row.roundedDistances = batch.roundedDistances;
  moveToDevice(host, batch, device);
  addAttentionExtras(batch, host, problems, config, device);
  return batch;
}

torch::Tensor withBlockedOut(torch::Tensor scores, const torch::Tensor& blocked) {
  if (!scores.requires_grad()) return scores.masked_fill_(blocked, -INFINITY);
  return scores + torch::where(blocked, -INFINITY, 0.0).to(scores.dtype());
}

torch::Tensor localTermBias(const InstanceBatch& batch, const ModelConfig& config, const torch::Tensor& current,
                            const torch::Tensor& mask, std::int64_t rowsPerInstance) {
  if (config.localTerm == LocalTerm::None) return {};
  const bool oneStep = current.dim() == 1;
  const torch::Tensor here = oneStep ? current.unsqueeze(1) : current;           // (R, T)
  const torch::Tensor allowed = oneStep ? mask.unsqueeze(1) : mask;              // (R, T, n)
  const auto R = here.size(0), T = here.size(1), n = batch.x.size(1);
  // Metres from each (cx, cy) (…, m) to every node (…, n) of its row → (…, m, n).
  auto metresFrom = [](const torch::Tensor& x, const torch::Tensor& y, const torch::Tensor& cx, const torch::Tensor& cy) {
    return ((x.unsqueeze(1) - cx.unsqueeze(2)).square() + (y.unsqueeze(1) - cy.unsqueeze(2)).square()).sqrt();
  };
  torch::Tensor d;  // (R, T, n) metres from each step's current node
  if (oneStep) {
    auto perRow = [&](const torch::Tensor& t) { return rowsPerInstance == 1 ? t : t.repeat_interleave(rowsPerInstance, 0); };
    const torch::Tensor x = perRow(batch.x), y = perRow(batch.y);  // (R, n)
    d = metresFrom(x, y, x.gather(1, here), y.gather(1, here));
  } else {
    // A replay's T ≈ n steps: the instances' pairwise distances (B, n, n), by the same operations
    // (so the same values), then one row per step, in place of six passes of (R, T, n) float64
    // temporaries.
    const torch::Tensor pairwise = metresFrom(batch.x, batch.y, batch.x, batch.y);
    const torch::Tensor instance = torch::arange(batch.batchSize, here.options()).repeat_interleave(rowsPerInstance).unsqueeze(1);  // (R, 1)
    d = pairwise.view({-1, n}).index_select(0, (instance * n + here).reshape({-1})).view({R, T, n});
  }
  // d_(k): the k-th smallest allowed distance, or the largest allowed one when fewer are allowed.
  const std::int64_t k = std::min<std::int64_t>(config.localK, d.size(2));
  torch::Tensor blocked = allowed.logical_not();  // becomes `far` below
  const torch::Tensor kth = std::get<0>(d.masked_fill(blocked, INFINITY).kthvalue(k, -1));
  const torch::Tensor farthest = d.masked_fill(blocked, -INFINITY).amax(-1);
  const torch::Tensor dk = torch::where(kth.isinf(), farthest, kth).clamp_min(1e-9).unsqueeze(2);  // (R, T, 1)
  const torch::Tensor far = blocked.logical_or_(d > dk);  // outside the k nearest allowed: no bias
  // −log max(d/d_k, 10⁻³) (log) or −d/d_k (linear, −1 outside), in place on the one ratio tensor.
  torch::Tensor bias = d / dk;
  if (config.localTerm == LocalTerm::Log)
    bias.clamp_min_(1e-3).log_().neg_().masked_fill_(far, 0.0);
  else
    bias.neg_().masked_fill_(far, -1.0);
  const torch::Tensor out = bias.to(torch::kFloat32);
  return oneStep ? out.squeeze(1) : out;
}

torch::Tensor planReward(const InstanceBatch& batch, const torch::Tensor& flightMetres, std::int64_t rowsPerInstance) {
  const torch::Tensor scale = rowsPerInstance == 1 ? batch.scale : batch.scale.repeat_interleave(rowsPerInstance);
  return (-flightMetres.to(scale.device()) / scale).to(torch::kFloat32);
}

DecodeState::DecodeState(const InstanceBatch& batch) : batch_(batch) {
  const auto device = batch.x.device();
  const std::int64_t B = batch.batchSize;
  current_ = torch::zeros({B}, torch::TensorOptions().dtype(torch::kInt64).device(device));
  battery_ = torch::ones({B}, torch::TensorOptions().dtype(torch::kFloat64).device(device));
  storage_ = torch::ones({B}, torch::TensorOptions().dtype(torch::kFloat64).device(device));
  flown_ = torch::zeros({B}, torch::TensorOptions().dtype(torch::kFloat64).device(device));
  real_ = batch.padding.logical_not();
  real_.select(1, 0).fill_(false);  // the depot is not an IoTD
  served_ = torch::zeros_like(batch.padding);
  done_ = real_.any(1).logical_not();  // nothing to serve: done from the start
  depotDistance_ = distanceFrom(current_);
  hereDistance_ = depotDistance_;
  freshFits_ = real_ & (batch.dataShare <= 1.0) &
               ((1.0 - (batch.flightSharePerMetre * (2.0 * depotDistance_) + batch.hoverShare)) >= 0);
  iotdCount_ = torch::tensor(batch.sizes, torch::kFloat64).to(device).clamp_min(1.0);
  const std::int64_t maxN = *std::max_element(batch.sizes.begin(), batch.sizes.end());
  maxSteps_ = 2 * maxN + 2;
}

torch::Tensor DecodeState::workShares() const {
  const torch::Tensor unserved = (real_ & served_.logical_not()).to(torch::kFloat64);  // (B, nodes)
  const torch::Tensor home = depotDistance_.gather(1, current_.unsqueeze(1)).squeeze(1) / batch_.scale;
  return torch::stack({(batch_.dataShare * unserved).sum(1), (batch_.hoverShare * unserved).sum(1), unserved.sum(1) / iotdCount_, home}, 1);
}

torch::Tensor workSharesOfRecord(const InstanceBatch& batch, const torch::Tensor& current, const torch::Tensor& action,
                                 std::int64_t K) {
  const std::int64_t R = action.size(0), T = action.size(1), n = batch.nodes;
  auto perRow = [K](const torch::Tensor& t) { return K == 1 ? t : t.repeat_interleave(K, 0); };
  const torch::Tensor real = perRow(batch.padding.logical_not()).to(torch::kFloat64);  // (R, n)
  // Served before step t: the one-hot choices of steps 0 … t − 1 (the depot's column dropped).
  torch::Tensor chosen = torch::zeros({R, T, n}, real.options());
  chosen.scatter_(2, action.unsqueeze(2), 1.0);
  chosen.select(2, 0).zero_();
  const torch::Tensor servedBefore = chosen.cumsum(1) - chosen;
  const torch::Tensor unserved = (real.unsqueeze(1) - servedBefore).clamp_min(0.0);
  unserved.select(2, 0).zero_();
  std::vector<std::int64_t> sizes;
  for (std::int64_t b = 0; b < batch.batchSize; ++b) sizes.insert(sizes.end(), static_cast<std::size_t>(K), batch.sizes[static_cast<std::size_t>(b)]);
  const torch::Tensor count = torch::tensor(sizes, torch::kFloat64).to(real.device()).clamp_min(1.0);  // (R,)
  // The distance home of the node before each step, under the scenario's distance rule.
  const torch::Tensor x = perRow(batch.x), y = perRow(batch.y);
  const torch::Tensor dx = x.gather(1, current) - x.select(1, 0).unsqueeze(1), dy = y.gather(1, current) - y.select(1, 0).unsqueeze(1);
  torch::Tensor home = (dx.square() + dy.square()).sqrt();
  if (batch.roundedDistances) home = (home + 0.5).floor();
  home = home / perRow(batch.scale).unsqueeze(1);
  return torch::stack({(unserved * perRow(batch.dataShare).unsqueeze(1)).sum(2), (unserved * perRow(batch.hoverShare).unsqueeze(1)).sum(2),
                       unserved.sum(2) / count.unsqueeze(1), home},
                      2);
}

torch::Tensor DecodeState::distanceFrom(const torch::Tensor& node) const {
  const auto cx = batch_.x.gather(1, node.unsqueeze(1)), cy = batch_.y.gather(1, node.unsqueeze(1));
  torch::Tensor d = ((batch_.x - cx).square() + (batch_.y - cy).square()).sqrt();
  return batch_.roundedDistances ? (d + 0.5).floor() : d;
}

torch::Tensor DecodeState::mask() const {
  torch::Tensor allowed;
  if (batch_.returns == ReturnRule::Implied) {
    allowed = freshFits_ & served_.logical_not();
  } else {
    const torch::Tensor needed = batch_.flightSharePerMetre * (hereDistance_ + depotDistance_) + batch_.hoverShare;
    allowed = real_ & served_.logical_not() & (batch_.dataShare <= storage_.unsqueeze(1)) & ((battery_.unsqueeze(1) - needed) >= 0);
  }
  const torch::Tensor atDepot = current_.eq(0);
  const torch::Tensor nothing = allowed.any(1).logical_not();
  // The depot: whenever away from it (when returns follow the state only when nothing fits, or
  // nothing is left), and always (as a no-op) once done or stuck.
  allowed.select(1, 0).copy_(batch_.returns != ReturnRule::Chosen ? nothing : atDepot.logical_not() | nothing);
  allowed.masked_fill_(done_.unsqueeze(1), false);
  allowed.select(1, 0).masked_fill_(done_, true);
  return allowed;
}

void DecodeState::step(const torch::Tensor& action) {
  const torch::Tensor act = action.to(torch::kInt64).masked_fill(done_, 0);
  const torch::Tensor column = act.unsqueeze(1);
  torch::Tensor hop = hereDistance_.gather(1, column).squeeze(1);
  const torch::Tensor toDepot = act.eq(0);
  const torch::Tensor flight = batch_.flightSharePerMetre.squeeze(1), hover = batch_.hoverShare.gather(1, column).squeeze(1);
  const torch::Tensor data = batch_.dataShare.gather(1, column).squeeze(1);
  torch::Tensor battery = battery_, storage = storage_, fromHere = hop;
  if (batch_.returns == ReturnRule::Implied) {
    // The mask's test of the other rules, for the chosen IoTD alone (same arithmetic, so a
    // decode replayed under another rule agrees); one that fails is reached via the depot.
    const torch::Tensor back = depotDistance_.gather(1, column).squeeze(1);
    const torch::Tensor fits = (data <= storage_) & ((battery_ - (flight * (hop + back) + hover)) >= 0);
    const torch::Tensor via = toDepot.logical_not() & fits.logical_not();
    const torch::Tensor home = hereDistance_.select(1, 0);
    fromHere = torch::where(via, back, hop);
    hop = torch::where(via, home + back, hop);
    battery = torch::where(via, torch::ones_like(battery_), battery_);
    storage = torch::where(via, torch::ones_like(storage_), storage_);
    returnsBefore_.push_back(via);
  }
  flown_ = flown_ + hop;
  battery_ = torch::where(toDepot, torch::ones_like(battery_), battery - (flight * fromHere + hover));
  storage_ = torch::where(toDepot, torch::ones_like(storage_), storage - data);
  served_.scatter_(1, act.unsqueeze(1), (act > 0).unsqueeze(1) | served_.gather(1, act.unsqueeze(1)));
  current_ = act;
  hereDistance_ = distanceFrom(current_);
  const torch::Tensor allServed = (served_ | real_.logical_not()).all(1);
  done_ = done_ | (allServed & toDepot);
  actions_.push_back(act);
  if (static_cast<std::int64_t>(actions_.size()) > maxSteps_ && !allDone())
    throw std::runtime_error("decoding did not finish within its step limit");
}

Plan sequenceToPlan(const std::vector<torch::Tensor>& actions, const std::vector<torch::Tensor>& returnsBefore, std::int64_t b) {
  Plan plan;
  Route route;
  for (std::size_t t = 0; t < actions.size(); ++t) {
    const std::int64_t node = actions[t][b].item<std::int64_t>();
    const bool via = !returnsBefore.empty() && returnsBefore[t][b].item<bool>();
    if (node == 0 || via) {
      if (!route.iotds.empty()) plan.routes.push_back(std::move(route));
      route = Route{};
    }
    if (node != 0) route.iotds.push_back(static_cast<std::size_t>(node - 1));
  }
  if (!route.iotds.empty()) plan.routes.push_back(std::move(route));
  return plan;
}

}  // namespace autowpt::neural
