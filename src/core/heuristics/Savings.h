#pragma once
#include "system/Plan.h"

namespace autowpt::heuristics {

/// Shape of the savings s_ij = d(0,i) + d(0,j) − λ·d(i,j) + μ·|d(0,i) − d(0,j)| (Yellow 1970,
/// Paessens 1988); λ = 1, μ = 0 is the classical Clarke–Wright saving.
struct SavingsShape {
  double lambda = 1.0;
  double mu = 0.0;
};

/// One pass of Clarke–Wright parallel savings (docs/planners.md). Start with one UAV per IoTD; merge
/// the two routes whose ends i, j have the largest shaped saving, as long as the merged route
/// fits both the storage and the battery (flight energy plus every hover energy e_i).
/// Deterministic: ties go to the lower pair of indices. Above 200 IoTDs only pairs among each
/// IoTD's 100 nearest are considered, to keep memory and time near linear.
Plan clarkeWright(const ProblemData& problem, SavingsShape shape = {});

/// The size of the savings shape grid (λ 0.5 … 2.0 × μ 0 … 1.4, steps of 0.1).
constexpr std::size_t kSavingsShapes = 240;

/// The `savings` planner: Clarke–Wright over a grid of 240 shapes (λ 0.5 … 2.0, μ 0 … 1.4;
/// thinned above 1000 IoTDs); the 8 best plans get their routes polished by 2-opt and or-opt
/// inside each route; the plan of least total energy wins. `shapeStride` > 0 keeps every k-th
/// shape of the grid instead (fewer passes, for a time budget; never below the thinning the size
/// asks for); 0 is the planner's own choice.
Plan solveSavings(const ProblemData& problem, std::size_t threads = 0, std::size_t shapeStride = 0);

/// The number of shapes solveSavings runs with `shapeStride` (0: its own choice) at N IoTDs.
std::size_t savingsShapeCount(std::size_t n, std::size_t shapeStride = 0);

}  // namespace autowpt::heuristics
