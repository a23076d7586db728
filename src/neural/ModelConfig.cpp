#include "neural/ModelConfig.h"

#include <fmt/format.h>

#include "io/JsonFields.h"
#include "system/InputError.h"

namespace autowpt::neural {

namespace {

const char* poolingName(Pooling p) {
  switch (p) {
    case Pooling::Mean: return "mean";
    case Pooling::Sum: return "sum";
    case Pooling::Max: return "max";
  }
  return "mean";
}

int positiveInt(const io::ObjectReader& r, std::string_view key, int fallback, int most) {
  if (!r.has(key)) return fallback;
  const std::int64_t v = r.integer(key);
  if (v < 1 || v > most) r.fail(key, std::to_string(v), fmt::format("must be between 1 and {}", most));
  return static_cast<int>(v);
}

}  // namespace

ModelConfig readModelConfig(const std::string& json, const std::string& source) {
  const io::Json document = io::parseJson(json, source);
  const io::ObjectReader r(document, source, "");
  r.allowOnly({"embedding_dim", "layers", "heads", "ff_dim", "comm_range_m", "nearest_k", "pooling", "features",
               "glimpse_heads", "tanh_clip"});
  ModelConfig c;
  c.embeddingDim = positiveInt(r, "embedding_dim", c.embeddingDim, 4096);
  c.layers = positiveInt(r, "layers", c.layers, 64);
  c.heads = positiveInt(r, "heads", c.heads, 64);
  c.feedForwardDim = positiveInt(r, "ff_dim", c.feedForwardDim, 65536);
  c.glimpseHeads = positiveInt(r, "glimpse_heads", c.glimpseHeads, 64);
  if (r.has("nearest_k")) {
    const auto k = r.integer("nearest_k");
    if (k < 0 || k > 1000) r.fail("nearest_k", std::to_string(k), "must be between 0 and 1000");
    c.nearestK = static_cast<int>(k);
  }
  if (auto range = r.optionalNumber("comm_range_m")) {
    if (!(*range > 0.0)) r.fail("comm_range_m", fmt::format("{}", *range), "must be greater than 0");
    c.commRangeM = *range;
  }
  if (auto clip = r.optionalNumber("tanh_clip")) {
    if (!(*clip > 0.0)) r.fail("tanh_clip", fmt::format("{}", *clip), "must be greater than 0");
    c.tanhClip = *clip;
  }
  if (auto pooling = r.optionalString("pooling")) {
    if (*pooling == "mean") c.pooling = Pooling::Mean;
    else if (*pooling == "sum") c.pooling = Pooling::Sum;
    else if (*pooling == "max") c.pooling = Pooling::Max;
    else r.fail("pooling", *pooling, "must be mean, sum or max");
  }
  if (auto features = r.optionalString("features")) {
    if (*features == "full") c.features = FeatureSet::Full;
    else if (*features == "paper") c.features = FeatureSet::Paper;
    else r.fail("features", *features, "must be full (x, y, data, hover energy) or paper (x, y, data)");
  }
  if (c.embeddingDim % c.heads != 0)
    r.fail("heads", std::to_string(c.heads), fmt::format("must divide embedding_dim ({})", c.embeddingDim));
  if (c.embeddingDim % c.glimpseHeads != 0)
    r.fail("glimpse_heads", std::to_string(c.glimpseHeads), fmt::format("must divide embedding_dim ({})", c.embeddingDim));
  return c;
}

std::string writeModelConfig(const ModelConfig& c) {
  io::OrderedJson j;
  j["embedding_dim"] = c.embeddingDim;
  j["layers"] = c.layers;
  j["heads"] = c.heads;
  j["ff_dim"] = c.feedForwardDim;
  j["comm_range_m"] = c.commRangeM;
  j["nearest_k"] = c.nearestK;
  j["pooling"] = poolingName(c.pooling);
  j["features"] = c.features == FeatureSet::Full ? "full" : "paper";
  j["glimpse_heads"] = c.glimpseHeads;
  j["tanh_clip"] = c.tanhClip;
  return io::dumpReadable(j) + "\n";
}

}  // namespace autowpt::neural
