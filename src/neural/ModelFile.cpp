#include "neural/ModelFile.h"

#include <fmt/format.h>

#include <filesystem>
#include <sstream>

#include "io/FileText.h"

#include "system/InputError.h"

namespace autowpt::neural {

namespace {
constexpr const char* kVersionKey = "autowpt.format_version";
constexpr const char* kConfigKey = "autowpt.config";

std::string firstLine(const std::string& text) {
  const auto end = text.find('\n');
  return text.substr(0, std::min<std::size_t>(end, 160));
}
}  // namespace

void saveModel(Policy& model, const std::string& path) {
  torch::serialize::OutputArchive archive;
  archive.write(kVersionKey, torch::tensor({kModelFormatVersion}, torch::kInt64));
  archive.write(kConfigKey, c10::IValue(writeModelConfig(model->config())));
  model->save(archive);
  // Serialised in memory, then written by the one safe writer (atomic for regular files,
  // through symlinks, never replacing a device or FIFO).
  std::ostringstream bytes;
  try {
    archive.save_to(bytes);
  } catch (const c10::Error& error) {
    throw InputError(path, "", "", "cannot be written: " + firstLine(error.what_without_backtrace()));
  }
  io::writeTextFile(path, bytes.str());
}

Policy loadModel(const std::string& path, torch::Device device) {
  std::string bytes;  // "-": the model comes on standard input
  if (path == "-") {
    bytes = io::readTextFile(path);
  } else {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw InputError(path, "", "", "is not a model file (not found)");
    if (std::filesystem::is_directory(status)) throw InputError(path, "", "", "is a folder, not a model file");
    if (!std::filesystem::is_regular_file(status)) throw InputError(path, "", "", "is not a model file (not a regular file)");
  }
  torch::serialize::InputArchive archive;
  try {
    if (path == "-")
      archive.load_from(bytes.data(), bytes.size(), torch::kCPU);
    else
      archive.load_from(path, torch::kCPU);
  } catch (const c10::Error& error) {
    throw InputError(path, "", "", "is not a readable model file (" + firstLine(error.what_without_backtrace()) + ")");
  }
  torch::Tensor version;
  if (!archive.try_read(kVersionKey, version) || version.numel() != 1)
    throw InputError(path, kVersionKey, "", "is missing: not an autowpt model file");
  const std::int64_t fileVersion = version.item<std::int64_t>();
  if (fileVersion < 1 || fileVersion > kModelFormatVersion)
    throw InputError(path, kVersionKey, std::to_string(fileVersion),
                     fmt::format("is not supported (this autowpt reads versions 1 to {})", kModelFormatVersion));
  c10::IValue configValue;
  if (!archive.try_read(kConfigKey, configValue) || !configValue.isString())
    throw InputError(path, kConfigKey, "", "is missing");
  // A version-1 config has no designer or attention: it reads as atom/msa.
  ModelConfig config = readModelConfig(configValue.toStringRef(), path + " (config)");
  // A pn file from before embedding_norm existed: its embeddings were not normalised.
  if (config.designer == Designer::PointerNetwork && configValue.toStringRef().find("\"embedding_norm\"") == std::string::npos)
    config.embeddingNorm = false;
  if (fileVersion == 1 && !(config.designer == Designer::Atom && config.attention == Attention::Msa))
    throw InputError(path, kConfigKey, "", "names a designer, which version-1 files cannot have");
  Policy model = makePolicy(config);
  // Module::load replaces tensors whatever their shape, so the shapes are checked here.
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> expected;
  for (const auto& named : model->named_parameters()) expected.emplace_back(named.key(), named.value().sizes().vec());
  try {
    model->load(archive);
  } catch (const c10::Error& error) {
    throw InputError(path, "weights", "", "do not fit the model config: " + firstLine(error.what_without_backtrace()));
  }
  const auto loaded = model->named_parameters();
  for (const auto& [name, sizes] : expected) {
    const torch::Tensor* tensor = loaded.find(name);
    if (!tensor || tensor->sizes().vec() != sizes)
      throw InputError(path, "weights", name,
                       fmt::format("do not fit the model config: {} has shape {}, the config needs {}", name,
                                   tensor ? fmt::format("{}", fmt::join(tensor->sizes().vec(), "×")) : "none",
                                   fmt::format("{}", fmt::join(sizes, "×"))));
  }
  // A NaN or Inf weight makes every score NaN, and no decode can choose from NaN scores.
  for (const auto& named : model->named_parameters())
    if (!torch::isfinite(named.value()).all().item<bool>())
      throw InputError(path, "weights", named.key(), "hold values that are not finite (NaN or Inf)");
  for (const auto& named : model->named_buffers())
    if (named.value().is_floating_point() && !torch::isfinite(named.value()).all().item<bool>())
      throw InputError(path, "weights", named.key(), "hold values that are not finite (NaN or Inf)");
  model->to(device);
  return model;
}

}  // namespace autowpt::neural
