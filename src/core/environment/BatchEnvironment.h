#pragma once
// A torch-free environment for policies written elsewhere (the Python package's autowpt.Env):
// B scenarios of equal N stepped together, one node per row and step, under the mask of docs/system-model.md
// (the paper's: the policy chooses when to return). Node 0 is the depot, node i is IoTD i − 1.
// Every array is row-major and stays where it is for the environment's life, so a binding can
// view it without copying.
//
// Each row is a RowEnvironment (RowEnvironment.h), the decoders' own rule with the paper's
// chosen returns: IoTD i may be chosen iff it is unserved and the route so far, extended by i
// and closed at the depot, fits the storage and battery left, so every plan it lets a policy
// build passes the verifier (whose slack is on the other side). The reward of a row is 0 until
// the step that finishes it, then minus the plan's total energy as evaluatePlan computes it.

#include <cstdint>
#include <vector>

#include "environment/RowEnvironment.h"
#include "system/Plan.h"
#include "system/ProblemData.h"

namespace autowpt::environment {

class BatchEnvironment {
 public:
  /// `scenarios` must have passed validateScenario and hold the same number of IoTDs (at least
  /// one); throws InputError otherwise. Starts reset.
  explicit BatchEnvironment(std::vector<Scenario> scenarios);
  BatchEnvironment(const BatchEnvironment&) = delete;
  BatchEnvironment& operator=(const BatchEnvironment&) = delete;

  std::size_t batchSize() const { return scenarios_.size(); }
  std::size_t nodes() const { return nodes_; }  ///< N + 1
  const Scenario& scenario(std::size_t b) const { return scenarios_[b]; }
  const ProblemData& problem(std::size_t b) const { return problems_[b]; }

  /// Every row back at the depot with nothing served and a fresh UAV.
  void reset();
  /// Applies actions[b] (a node) to every row that is not done (finished rows ignore theirs).
  /// Throws InputError naming the row and node for a node the mask refuses.
  void step(const std::int64_t* actions);
  bool allDone() const;

  // Constants, (B, N + 1, ·) row-major: positions in metres of the scenario frame; features
  // (x, y) normalised to [0, 1] by the frame (origin and S of docs/model.md), D_i / C_max and
  // e_i / E_max (0 without a battery limit); the depot's data and hover features are 0.
  const std::vector<double>& positions() const { return positions_; }  ///< (B, N + 1, 2)
  const std::vector<double>& features() const { return features_; }    ///< (B, N + 1, 4)
  static constexpr std::size_t kFeatures = 4;

  // State after the last step.
  const std::vector<std::int64_t>& current() const { return current_; }   ///< (B,) node
  const std::vector<double>& storageLeft() const { return storageLeft_; } ///< (B,) C_t / C_max
  /// (B,) E_t / E_max, where E_t is the battery minus the route's energy so far (flight there and
  /// hover, subtracted step by step as the decoders do); 1 without a battery limit.
  const std::vector<double>& batteryLeft() const { return batteryLeft_; }
  const std::vector<std::uint8_t>& visited() const { return visited_; }   ///< (B, N + 1); the depot never
  const std::vector<std::uint8_t>& mask() const { return mask_; }         ///< (B, N + 1): may be chosen now
  const std::vector<std::uint8_t>& done() const { return done_; }         ///< (B,)
  const std::vector<double>& reward() const { return reward_; }           ///< (B,) of the last step
  const std::vector<std::int64_t>& stepsTaken() const { return steps_; }  ///< (B,)

  /// Row b's plan: its closed routes, and the open one as if it returned now.
  Plan plan(std::size_t b) const;

 private:
  void computeMask(std::size_t b);

  std::vector<Scenario> scenarios_;
  std::vector<ProblemData> problems_;
  std::vector<RowConstants> constants_;  ///< each row's; rows_ refer to them (never moved)
  std::vector<RowEnvironment> rows_;
  std::size_t nodes_ = 0;
  std::vector<double> positions_, features_;
  std::vector<std::int64_t> current_, steps_;
  std::vector<double> storageLeft_, batteryLeft_, reward_;
  std::vector<std::uint8_t> visited_, mask_, done_;
  std::vector<std::vector<Route>> routes_;
};

}  // namespace autowpt::environment
