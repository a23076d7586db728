#pragma once
// The environment of the decoders and of Python's Env (docs/system-model.md): one definition of
// the state, the mask, the step and the reward, for one instance. Its batched tensor form is
// neural/environment's DecodeState (B instances in float64 tensors, the same arithmetic in the
// same order); differential tests hold the two together (tests/neural/AtomTest.cpp).
//
// The state is in shares of the UAV: storage C_t / C_max and battery E_t / E_max left. IoTD i
// may be chosen iff it is unserved, D_i / C_max ≤ C_t and E_t − (P^F/(v·E_max))·(|c − p_i| +
// |p_i − p_0|) − e_i / E_max ≥ 0 (the verifier accepts every route this allows: its slack is
// on the other side). The depot: when away from it (returns Chosen) or when no IoTD may be
// chosen. Under implied returns an IoTD a fresh UAV can serve is always allowed and one that
// does not fit now is reached through the depot.
//
// The rows are the nodes still to be decided: the depot first, then the unserved IoTDs; a
// served IoTD's row is swapped out (`retire` in step), so that a decoder scores only what can
// still be chosen, about half of N on average.

#include <cstdint>
#include <memory>
#include <vector>

#include "environment/ReturnRule.h"
#include "system/ProblemData.h"

namespace autowpt::environment {

/// An instance's constants, node-indexed (node 0 the depot, node i IoTD i − 1), float64.
struct RowConstants {
  std::vector<double> x, y;       ///< metres in the scenario frame
  std::vector<double> dataShare;  ///< D_i / C_max (0 for the depot)
  std::vector<double> hoverShare; ///< e_i / E_max (0 for the depot, and without a battery limit)
  double flightSharePerMetre = 0; ///< P^F / (v · E_max), 0 without a battery limit
  double scale = 1;               ///< S, the frame's size (the reward is −flight / S)
  bool roundedDistances = false;  ///< the scenario's distances are rounded to whole metres
  /// Round no-fly zones, every flown distance (ProblemData::flights, node order, every pair
  /// found at once: the mask reads whole rows); null without.
  std::shared_ptr<const geometry::FlightDistances> flights;
};

/// The constants of `problem` (rounded distances by its scenario's rule).
RowConstants rowConstants(const ProblemData& problem);

class RowEnvironment {
 public:
  RowEnvironment(const RowConstants& constants, ReturnRule returns);

  std::int64_t nodes() const { return n_; }  ///< N + 1
  bool finished() const { return left_ == 0 && current_ == 0; }
  std::int64_t current() const { return current_; }
  double storage() const { return storage_; }  ///< C_t / C_max
  double battery() const { return battery_; }  ///< E_t / E_max
  std::int64_t served() const { return n_ - 1 - left_; }
  int active() const { return static_cast<int>(active_); }  ///< rows: the depot and the unserved IoTDs
  std::int64_t nodeAt(int row) const { return nodeAt_[static_cast<std::size_t>(row)]; }
  std::int64_t rowOf(std::int64_t node) const { return rowOf_[static_cast<std::size_t>(node)]; }
  /// After computeMask: whether each row may be chosen, and its plain Euclidean distance from
  /// the current node (the local term's d_j, whatever the distance rule).
  const char* allowed() const { return allowed_.data(); }
  double plainDistance(int row) const { return hereDistance_[static_cast<std::size_t>(row)]; }
  /// What a return depends on besides the route so far (ModelConfig::returnContext): unserved
  /// data / C_max, unserved hover energy / E_max, unserved IoTDs / N, the distance home / S.
  const double* work();

  /// The mask over the active rows. Throws std::runtime_error when nothing can ever be chosen
  /// (at the depot with IoTDs left that no fresh UAV can serve). Not for a finished instance.
  void computeMask();
  /// Whether moving to `node` goes through the depot first (implied returns).
  bool returnsBefore(std::int64_t node) const;

  /// Moves to `node` (0: back to the depot, the UAV starts full; through the depot first when
  /// `via`, which is returnsBefore(node)); `retire(from, to)` is told that row `from` (the last
  /// active one) now fills row `to`, the served IoTD's. Returns the distance flown.
  template <typename Retire>
  double step(std::int64_t node, bool via, Retire&& retire) {
    double hop = distance(current_, node), fromHere = hop;
    if (via) {
      fromHere = depotDistance_[static_cast<std::size_t>(node)];
      hop = distance(current_, 0) + fromHere;
      battery_ = storage_ = 1.0;
    }
    if (node == 0) {
      battery_ = storage_ = 1.0;
    } else {
      const auto i = static_cast<std::size_t>(node);
      battery_ -= c_.flightSharePerMetre * fromHere + c_.hoverShare[i];
      storage_ -= c_.dataShare[i];
      unservedData_ -= c_.dataShare[i];
      unservedHover_ -= c_.hoverShare[i];
      const std::int64_t row = rowOf_[i], last = active_ - 1;
      const std::int64_t moved = nodeAt_[static_cast<std::size_t>(last)];
      retire(static_cast<int>(last), static_cast<int>(row));
      nodeAt_[static_cast<std::size_t>(row)] = moved;
      rowOf_[static_cast<std::size_t>(moved)] = row;
      --active_;
      --left_;
    }
    current_ = node;
    return hop;
  }
  double step(std::int64_t node, bool via) {
    return step(node, via, [](int, int) {});
  }

 private:
  /// The mask's test of IoTD i from a node `here` metres away, with these shares left.
  bool fits(std::int64_t i, double storage, double battery, double here) const {
    const auto k = static_cast<std::size_t>(i);
    return c_.dataShare[k] <= storage && battery - (c_.flightSharePerMetre * (here + depotDistance_[k]) + c_.hoverShare[k]) >= 0;
  }
  double distance(std::int64_t i, std::int64_t j) const;

  const RowConstants& c_;
  ReturnRule returns_;
  std::int64_t n_, left_, active_, current_ = 0;
  double battery_ = 1.0, storage_ = 1.0;
  double unservedData_ = 0.0, unservedHover_ = 0.0;
  double work_[4] = {0.0, 0.0, 0.0, 0.0};
  std::vector<std::int64_t> nodeAt_, rowOf_;
  std::vector<double> depotDistance_, hereDistance_;
  std::vector<char> allowed_, freshFits_;
};

}  // namespace autowpt::environment
