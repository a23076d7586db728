#include "neural/policies/Policy.h"

#include "neural/policies/decoders/Decoders.h"
#include "neural/policies/encoders/Encoders.h"

namespace autowpt::neural {

void DecoderImpl::registerLocalWeight(bool learned, double initial) {
  if (learned) localWeight_ = register_parameter("local_weight", torch::full({1}, initial));
}

torch::Tensor DecoderImpl::finish(torch::Tensor logits, const torch::Tensor& mask, const torch::Tensor& localBias) const {
  if (localWeight_.defined()) {
    TORCH_CHECK(localBias.defined(), "the model has a local term: its decoder needs the bias b_j");
    logits = logits + localWeight_ * localBias;
  }
  return torch::log_softmax(withBlockedOut(logits, mask.logical_not()), -1);
}

PolicyImpl::PolicyImpl(const ModelConfig& config, Encoder encoderModule, Decoder decoderModule) : config_(config) {
  encoder = register_module("encoder", std::move(encoderModule));
  decoder = register_module("decoder", std::move(decoderModule));
}

Encoder makeEncoder(const ModelConfig& config) {
  const EncoderOptions options = EncoderOptions::of(config);
  switch (config.designer) {
    case Designer::PointerNetwork: return makeLinearEmbeddingEncoder(options);
    case Designer::Gnn:
    case Designer::GraphPointerNetwork: return makeMessagePassingEncoder(options);
    case Designer::Atom: break;
  }
  return makeGraphTransformerEncoder(options);
}

Policy makePolicy(const ModelConfig& config) {
  Decoder decoder = config.pointerDecoder() ? makePointerDecoder(PointerDecoderOptions::of(config))
                                            : makeTrajectoryDecoder(TrajectoryDecoderOptions::of(config));
  return Policy(config, makeEncoder(config), std::move(decoder));
}

}  // namespace autowpt::neural
