// area: Area attention (Li et al. 2019). Each query attends over the single nodes and over
// areas, the cells of 2×2, 4×4 and 8×8 grids over the instance's square (InstanceBatch::
// areaMembers, built once per instance by the environment): an area's key is the mean of its
// members' keys, its value the sum of their values; an empty area is masked. Multi-head as msa.
// In a glimpse an area may be attended while any of its members may be chosen.

#include <cmath>
#include <vector>

#include "neural/policies/attention/Attention.h"

namespace autowpt::neural {

namespace nn = torch::nn;

namespace {

/// (B, H, A, dh) area keys (member mean) and values (member sum) of per-head keys and values
/// (B, H, n, dh), with members (B, A, n).
std::pair<torch::Tensor, torch::Tensor> areaKeysValues(const torch::Tensor& k, const torch::Tensor& v, const torch::Tensor& members) {
  const torch::Tensor m = members.unsqueeze(1).to(k.dtype());                   // (B, 1, A, n)
  const torch::Tensor count = m.sum(-1, /*keepdim=*/true).clamp_min(1.0);       // (B, 1, A, 1)
  return {torch::matmul(m, k) / count, torch::matmul(m, v)};
}

/// msa over the nodes and the areas.
class AreaLayerImpl : public MultiHeadLayerImpl {
 public:
  using MultiHeadLayerImpl::MultiHeadLayerImpl;

 protected:
  void extraKeys(torch::Tensor& k, torch::Tensor& v, torch::Tensor& blocked, const InstanceBatch& batch) override {
    TORCH_CHECK(batch.areaMembers.defined(), "area attention needs the batch's areas (makeBatch with attention area)");
    const auto [areaK, areaV] = areaKeysValues(k, v, batch.areaMembers);
    k = torch::cat({k, areaK}, 2);  // (B, H, n + A, dh)
    v = torch::cat({v, areaV}, 2);
    blocked = torch::cat({blocked, batch.areaMembers.sum(-1).eq(0)}, 1);  // an empty area is masked
  }
};

class AreaGlimpseImpl : public GlimpseImpl {
 public:
  explicit AreaGlimpseImpl(const GlimpseOptions& options) : heads_(options.heads), esf_(options.esf) {
    const int d = options.dim, queryDim = options.queryDim;
    query_ = register_module("query", nn::Linear(nn::LinearOptions(queryDim, d).bias(false)));
    key_ = register_module("key", nn::Linear(nn::LinearOptions(d, d).bias(false)));
    value_ = register_module("value", nn::Linear(nn::LinearOptions(d, d).bias(false)));
    if (heads_ > 1) out_ = register_module("out", nn::Linear(nn::LinearOptions(d, d).bias(false)));
  }
  GlimpseKeys precompute(const torch::Tensor& nodes, const InstanceBatch& batch) override {
    TORCH_CHECK(batch.areaMembers.defined(), "area attention needs the batch's areas (makeBatch with attention area)");
    GlimpseKeys keys;
    keys.keys = key_(nodes);
    keys.values = value_(nodes);
    keys.areaMembers = batch.areaMembers;
    const torch::Tensor count = batch.areaMembers.sum(-1, /*keepdim=*/true).clamp_min(1.0);  // (B, A, 1)
    keys.areaKeys = torch::matmul(batch.areaMembers, keys.keys) / count;
    keys.areaValues = torch::matmul(batch.areaMembers, keys.values);
    if (esf_) keys.scale = batch.logitScale;
    return keys;
  }
  torch::Tensor forward(const GlimpseKeys& keys, const torch::Tensor& query, const torch::Tensor& mask) override {
    const auto R = query.size(0), T = query.size(1), d = keys.values.size(2), dh = d / heads_;
    const auto heads = [&](const torch::Tensor& t) { return t.view({R, t.size(1), heads_, dh}).transpose(1, 2); };
    const torch::Tensor k = torch::cat({heads(keys.keys), heads(keys.areaKeys)}, 2);      // (R, H, n + A, dh)
    const torch::Tensor v = torch::cat({heads(keys.values), heads(keys.areaValues)}, 2);
    const torch::Tensor q = query_(query).view({R, T, heads_, dh}).transpose(1, 2);       // (R, H, T, dh)
    torch::Tensor scores = torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(static_cast<double>(dh));  // (R, H, T, n + A)
    if (keys.scale.defined()) scores = scores * keys.scale.view({R, 1, 1, 1});
    // An area is open while any member may be chosen: (R, T, n) · (R, n, A).
    const torch::Tensor areaOpen = torch::matmul(mask.to(keys.areaMembers.dtype()), keys.areaMembers.transpose(1, 2)) > 0;
    const torch::Tensor allowed = torch::cat({mask, areaOpen}, 2);  // (R, T, n + A)
    scores = scores.masked_fill(allowed.logical_not().unsqueeze(1), -INFINITY);
    torch::Tensor context = torch::matmul(torch::softmax(scores, -1), v).transpose(1, 2).reshape({R, T, d});
    return heads_ > 1 ? out_(context) : context;
  }

 private:
  int heads_;
  bool esf_;
  nn::Linear query_{nullptr}, key_{nullptr}, value_{nullptr}, out_{nullptr};
};

}  // namespace

EncoderLayer makeAreaLayer(const EncoderLayerOptions& options) { return holderOf<EncoderLayer, AreaLayerImpl>(options); }
Glimpse makeAreaGlimpse(const GlimpseOptions& options) {
  return holderOf<Glimpse, AreaGlimpseImpl>(options);
}

}  // namespace autowpt::neural
