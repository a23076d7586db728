#include "neural/ModelConfig.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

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

const std::vector<std::pair<Attention, std::string>> kAttentions = {
    {Attention::Msa, "msa"}, {Attention::Luong, "luong"}, {Attention::Area, "area"}, {Attention::Additive, "additive"}};

}  // namespace

std::vector<std::string> designerNames() {
  std::vector<std::string> names;
  for (const auto& [d, name] : planning::designerTable()) names.push_back(name);
  return names;
}
std::vector<std::string> attentionNames() {
  std::vector<std::string> names;
  for (const auto& [a, name] : kAttentions) names.push_back(name);
  return names;
}
std::string designerName(Designer designer) {
  for (const auto& [d, name] : planning::designerTable())
    if (d == designer) return name;
  return "atom";
}
std::string attentionName(Attention attention) {
  for (const auto& [a, name] : kAttentions)
    if (a == attention) return name;
  return "msa";
}
Designer designerByName(const std::string& name, const std::string& source, const std::string& field) {
  for (const auto& [d, known] : planning::designerTable())
    if (known == name) return d;
  throw InputError(source, field, name, fmt::format("is not a known designer (known: {})", fmt::join(designerNames(), ", ")));
}

namespace {

/// Options that only mean something while a feature is on, and the feature's "off" value (its
/// default when absent): a file that sets them with the feature off meant something else, and
/// they would not survive being written back (writeModelConfig leaves them out).
struct DependentOptions {
  const char* feature;
  const char* offText;  ///< how the off value reads in an error message
  io::Json offValue;
  std::vector<const char*> options;
};
const std::vector<DependentOptions>& dependentOptions() {
  static const std::vector<DependentOptions> table = {{"local_term", "none", "none", {"local_k", "local_weight"}},
                                                      {"esf_n_train", "0", 0, {"esf_decoder"}},
                                                      {"sparse_k", "0", 0, {"sparse_from_n"}}};
  return table;
}
template <typename JsonObject>
bool featureOff(const JsonObject& document, const DependentOptions& d) {
  return !document.contains(d.feature) || document[d.feature] == JsonObject(d.offValue);
}

}  // namespace

ModelConfig readModelConfig(const std::string& json, const std::string& source) {
  const io::Json document = io::parseJson(json, source);
  const io::ObjectReader r(document, source, "");
  r.allowOnly({"designer", "attention", "lstm_hidden", "embedding_dim", "layers", "heads", "ff_dim", "comm_range_m", "nearest_k", "pooling", "features",
               "glimpse_heads", "tanh_clip", "local_term", "local_k", "local_weight", "esf_n_train", "esf_decoder",
               "sparse_k", "sparse_from_n", "returns", "embedding_norm", "return_context"});
  ModelConfig c;
  if (auto designer = r.optionalString("designer")) c.designer = designerByName(*designer, source, "designer");
  // The pointer networks' own glimpse is additive (docs/model.md); everyone else's default is msa.
  if (c.pointerDecoder()) c.attention = Attention::Additive;
  if (auto attention = r.optionalString("attention")) {
    const auto known = std::find_if(kAttentions.begin(), kAttentions.end(), [&](const auto& a) { return a.second == *attention; });
    if (known == kAttentions.end())
      r.fail("attention", *attention, fmt::format("is not a known attention kind (known: {})", fmt::join(attentionNames(), ", ")));
    c.attention = known->first;
  }
  if (c.designer == Designer::Atom && c.attention == Attention::Additive)
    r.fail("attention", "additive", "is a decoder glimpse: ATOM's attention kind is its encoder's (msa, luong or area)");
  c.lstmHidden = r.integerIn("lstm_hidden", c.lstmHidden, 1, 4096);
  c.embeddingDim = r.integerIn("embedding_dim", c.embeddingDim, 1, 4096);
  c.layers = r.integerIn("layers", c.layers, 1, 64);
  c.heads = r.integerIn("heads", c.heads, 1, 64);
  c.feedForwardDim = r.integerIn("ff_dim", c.feedForwardDim, 1, 65536);
  c.glimpseHeads = r.integerIn("glimpse_heads", c.glimpseHeads, 1, 64);
  c.nearestK = r.integerIn("nearest_k", c.nearestK, 0, 1000);
  if (auto range = r.optionalNumber("comm_range_m")) {
    if (!(*range > 0.0 && *range <= 1e7)) r.fail("comm_range_m", fmt::format("{}", *range), "must be greater than 0 and at most 1e7 m");
    c.commRangeM = *range;
  }
  if (auto clip = r.optionalNumber("tanh_clip")) {
    // Scores are floats: a clip far above the paper's 10 overflows them into NaN.
    if (!(*clip > 0.0 && *clip <= 1000.0)) r.fail("tanh_clip", fmt::format("{}", *clip), "must be greater than 0 and at most 1000");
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
  if (auto term = r.optionalString("local_term")) {
    if (*term == "none") c.localTerm = LocalTerm::None;
    else if (*term == "lin") c.localTerm = LocalTerm::Linear;
    else if (*term == "log") c.localTerm = LocalTerm::Log;
    else r.fail("local_term", *term, "must be none, lin or log");
  }
  c.localK = r.integerIn("local_k", c.localK, 1, 100000);
  if (auto w = r.optionalNumber("local_weight")) {
    if (!std::isfinite(*w) || std::abs(*w) > 1000.0) r.fail("local_weight", fmt::format("{}", *w), "must be between -1000 and 1000");
    c.localWeight = *w;
  }
  c.esfTrainN = r.integerIn("esf_n_train", c.esfTrainN, 0, 10'000'000);
  c.esfDecoder = r.boolean("esf_decoder", c.esfDecoder);
  c.sparseK = r.integerIn("sparse_k", c.sparseK, 0, 4096);
  c.sparseFromN = r.integerIn("sparse_from_n", c.sparseFromN, 1, 100'000'000);
  c.embeddingNorm = r.boolean("embedding_norm", c.embeddingNorm);
  if (r.has("embedding_norm") && c.designer != Designer::PointerNetwork)
    r.fail("embedding_norm", "", "is an option of pn's linear embedding only");
  if (auto returns = r.optionalString("returns")) {
    if (*returns == "chosen") c.returns = ReturnRule::Chosen;
    else if (*returns == "forced") c.returns = ReturnRule::Forced;
    else if (*returns == "implied") c.returns = ReturnRule::Implied;
    else r.fail("returns", *returns, "must be chosen, forced or implied");
    if (c.returnsFollowTheState() && c.designer != Designer::Atom)
      r.fail("returns", *returns, "is an option of atom's trajectory decoder only");
  }
  c.returnContext = r.boolean("return_context", c.returnContext);
  if (c.returnContext && c.pointerDecoder()) r.fail("return_context", "true", "is an option of the trajectory decoder (atom, gnn) only");
  if (c.sparseK > 0 && c.sparseFromN < c.sparseK)
    r.fail("sparse_from_n", std::to_string(c.sparseFromN), fmt::format("must be at least sparse_k ({})", c.sparseK));
  for (const DependentOptions& d : dependentOptions())
    if (featureOff(document, d))
      for (const char* key : d.options)
        if (r.has(key)) r.fail(key, "", fmt::format("has no effect while {} is {}", d.feature, d.offText));
  if (c.embeddingDim % c.heads != 0)
    r.fail("heads", std::to_string(c.heads), fmt::format("must divide embedding_dim ({})", c.embeddingDim));
  if (c.embeddingDim % c.glimpseHeads != 0)
    r.fail("glimpse_heads", std::to_string(c.glimpseHeads), fmt::format("must divide embedding_dim ({})", c.embeddingDim));
  return c;
}

std::string writeModelConfig(const ModelConfig& c) {
  io::OrderedJson j;
  j["designer"] = designerName(c.designer);
  j["attention"] = attentionName(c.attention);
  j["embedding_dim"] = c.embeddingDim;
  if (c.pointerDecoder()) j["lstm_hidden"] = c.lstmHidden;
  j["layers"] = c.layers;
  j["heads"] = c.heads;
  j["ff_dim"] = c.feedForwardDim;
  j["comm_range_m"] = c.commRangeM;
  j["nearest_k"] = c.nearestK;
  j["pooling"] = poolingName(c.pooling);
  j["features"] = c.features == FeatureSet::Full ? "full" : "paper";
  j["glimpse_heads"] = c.glimpseHeads;
  j["tanh_clip"] = c.tanhClip;
  // Written only when used, so a model without them has the config (and file) it always had.
  if (c.localTerm != LocalTerm::None) {
    j["local_term"] = c.localTerm == LocalTerm::Log ? "log" : "lin";
    j["local_k"] = c.localK;
    j["local_weight"] = c.localWeight;
  }
  if (c.sparseK > 0) {
    j["sparse_k"] = c.sparseK;
    j["sparse_from_n"] = c.sparseFromN;
  }
  if (c.esfTrainN > 0) {
    j["esf_n_train"] = c.esfTrainN;
    j["esf_decoder"] = c.esfDecoder;
  }
  if (c.designer == Designer::PointerNetwork) j["embedding_norm"] = c.embeddingNorm;
  if (c.returnsFollowTheState()) j["returns"] = c.returns == ReturnRule::Forced ? "forced" : "implied";
  if (c.returnContext) j["return_context"] = true;
  return io::dumpReadable(j) + "\n";
}

double ModelConfig::esfFactor(std::int64_t iotds) const {
  if (esfTrainN <= 0) return 1.0;
  return std::max(1.0, std::log(static_cast<double>(iotds) + 1.0) / std::log(static_cast<double>(esfTrainN) + 1.0));
}

ModelConfig withAssignments(const ModelConfig& config, const std::vector<std::string>& assignments,
                            const std::string& source) {
  io::OrderedJson j = io::OrderedJson::parse(writeModelConfig(config));
  for (const std::string& assignment : assignments) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0)
      throw InputError(source, "", assignment, "must have the form key=value");
    const std::string key = assignment.substr(0, equals), text = assignment.substr(equals + 1);
    // A value that parses as JSON (a number, true, false) is taken as such, anything else as a string.
    io::OrderedJson value = io::OrderedJson::parse(text, nullptr, /*allow_exceptions=*/false);
    j[key] = value.is_discarded() || value.is_structured() || value.is_null() ? io::OrderedJson(text) : value;
  }
  // Switching a feature off (local_term=none, esf_n_train=0, sparse_k=0) drops the options it
  // had, unless this same call sets them (then readModelConfig's refusal is the right answer).
  auto assigned = [&](const char* key) {
    return std::any_of(assignments.begin(), assignments.end(), [&](const std::string& a) { return a.rfind(std::string(key) + "=", 0) == 0; });
  };
  for (const DependentOptions& d : dependentOptions())
    if (featureOff(j, d))
      for (const char* key : d.options)
        if (!assigned(key)) j.erase(key);
  return readModelConfig(j.dump(), source);
}

}  // namespace autowpt::neural
