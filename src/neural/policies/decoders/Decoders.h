#pragma once
// The designers' decoders (docs/model.md), one file each: ATOM's trajectory decoder (glimpse and
// pointer over the node embeddings, Trajectory.cpp; also gnn's) and the LSTM pointer decoder of
// pn and gpn (Pointer.cpp).

#include "neural/policies/Holder.h"
#include "neural/policies/Policy.h"

namespace autowpt::neural {

Decoder makeTrajectoryDecoder(const ModelConfig& config);
Decoder makePointerDecoder(const ModelConfig& config);

}  // namespace autowpt::neural
