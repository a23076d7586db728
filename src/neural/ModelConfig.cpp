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

}  // namespace

ModelConfig readModelConfig(const std::string& json, const std::string& source) {
  const io::Json document = io::parseJson(json, source);
  const io::ObjectReader r(document, source, "");
  r.allowOnly({"embedding_dim", "layers", "heads", "ff_dim", "comm_range_m", "nearest_k", "pooling", "features",
               "glimpse_heads", "tanh_clip"});
  ModelConfig c;
  c.embeddingDim = r.integerIn("embedding_dim", c.embeddingDim, 1, 4096);
  c.layers = r.integerIn("layers", c.layers, 1, 64);
  c.heads = r.integerIn("heads", c.heads, 1, 64);
  c.feedForwardDim = r.integerIn("ff_dim", c.feedForwardDim, 1, 65536);
  c.glimpseHeads = r.integerIn("glimpse_heads", c.glimpseHeads, 1, 64);
  c.nearestK = r.integerIn("nearest_k", c.nearestK, 0, 1000);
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
