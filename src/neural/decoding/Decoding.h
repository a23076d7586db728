#pragma once
// Decoding strategies (docs/model.md), one pipeline: batch → encode → rollouts → split →
// evaluate, the plan of least total energy winning. The strategies are its steps: the 8
// symmetric views of the square (the batch), sampling best of K and multi-start (more rollouts
// of one session, DecodeSession.h), re-encoding route by route (more candidates), re-solving
// groups of routes (an improvement of the winner).

#include <torch/torch.h>

#include <string>
#include <vector>

#include "neural/decoding/DecodeSession.h"
#include "planning/DecodeOptions.h"

namespace autowpt::neural {

using planning::DecodeOptions;
using planning::parseDecode;

/// Greedy, route by route: after each return to the depot the IoTDs left are a new instance (the
/// next UAV starts full), so each UAV's route is the first route of a greedy decode of the IoTDs
/// still unserved, encoded afresh in the whole instance's frame (the first route is plain
/// greedy's). One encoding per UAV; `firstRoute`, the first route of the view's greedy plan when
/// the caller has it, saves the first.
Plan decodeRouteByRoute(Policy& policy, const ProblemData& problem, SquareTransform view, torch::Device device,
                        const Route* firstRoute = nullptr);

/// Plans one instance with the chosen strategy, without gradients. With sampling, each view's
/// greedy plan joins the candidates, so `sample:K` and `aug:K` are never worse than greedy and aug;
/// with `reencode` each view's decodeRouteByRoute plan joins them too.
Plan decodeBest(Policy& policy, const ProblemData& problem, const DecodeOptions& options, torch::Device device);

/// +resolve on its own: improves `plan` by re-planning groups of neighbouring routes with the
/// model (decoded with `options`, its resolve fields giving the budget); never worse. Without
/// sampling it stops early once no group can change (the budget's remaining iterations would
/// decode what they decoded before); `groupsDecoded` (optional): how many groups it decoded.
Plan resolveRoutes(Policy& policy, const ProblemData& problem, Plan plan, const DecodeOptions& options, torch::Device device,
                   int* groupsDecoded = nullptr);

}  // namespace autowpt::neural
