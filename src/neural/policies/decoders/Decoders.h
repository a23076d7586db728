#pragma once
// The designers' decoders (docs/model.md), one file each: ATOM's trajectory decoder (glimpse and
// pointer over the node embeddings, Trajectory.cpp; also gnn's) and the LSTM pointer decoder of
// pn and gpn (Pointer.cpp).

#include "neural/policies/Holder.h"
#include "neural/policies/Policy.h"
#include "neural/policies/attention/Attention.h"

namespace autowpt::neural {

/// The learned weight w of the local term (ModelConfig::localTerm), when the model has one.
struct LocalWeightOptions {
  bool learned = false;  ///< the model has a local term
  double initial = 0.0;  ///< w's initial value; 0 plans exactly as without the term
};

/// What the trajectory decoder is built from (the model's config gives it: of).
struct TrajectoryDecoderOptions {
  int dim = 128;                     ///< the node embeddings' width d
  bool ownGlimpse = true;            ///< ATOM's (or any msa) glimpse, with the parameter names ATOM's files use
  Attention attention = Attention::Msa;
  GlimpseOptions glimpse;            ///< the glimpse's heads and ESF (its query: the 2d + 2 state)
  double tanhClip = 10.0;            ///< pointer logits C·tanh(·)
  bool returnContext = false;        ///< the remaining-work shares' map (ModelConfig::returnContext)
  LocalWeightOptions local;
  static TrajectoryDecoderOptions of(const ModelConfig& config);
};

/// What the LSTM pointer decoder is built from.
struct PointerDecoderOptions {
  int dim = 128;          ///< the node embeddings' width d
  int lstmHidden = 128;   ///< the LSTM's hidden size H
  Attention attention = Attention::Additive;
  GlimpseOptions glimpse;  ///< its query: the LSTM's hidden state
  double tanhClip = 10.0;
  LocalWeightOptions local;
  static PointerDecoderOptions of(const ModelConfig& config);
};

Decoder makeTrajectoryDecoder(const TrajectoryDecoderOptions& options);
Decoder makePointerDecoder(const PointerDecoderOptions& options);

}  // namespace autowpt::neural
