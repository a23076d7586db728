#include "environment/BatchEnvironment.h"

#include <fmt/format.h>

#include <algorithm>

#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt::environment {

BatchEnvironment::BatchEnvironment(std::vector<Scenario> scenarios) : scenarios_(std::move(scenarios)) {
  if (scenarios_.empty()) throw InputError("Env", "scenarios", "0", "needs at least one scenario");
  const std::size_t n = scenarios_.front().iotds.size();
  if (n == 0) throw InputError("Env", "scenarios[0]", "0 IoTDs", "needs at least one IoTD");
  for (std::size_t b = 0; b < scenarios_.size(); ++b)
    if (scenarios_[b].iotds.size() != n)
      throw InputError("Env", fmt::format("scenarios[{}]", b), fmt::format("{} IoTDs", scenarios_[b].iotds.size()),
                       fmt::format("differs from scenarios[0] ({} IoTDs): a batch holds scenarios of one N", n));
  // ProblemData keeps a pointer to its scenario: scenarios_ never moves from here on.
  problems_.reserve(scenarios_.size());
  for (const Scenario& s : scenarios_) problems_.emplace_back(s);
  constants_.reserve(scenarios_.size());
  for (const ProblemData& p : problems_) constants_.push_back(rowConstants(p));
  nodes_ = n + 1;
  const std::size_t batch = scenarios_.size();
  positions_.assign(batch * nodes_ * 2, 0.0);
  features_.assign(batch * nodes_ * kFeatures, 0.0);
  // The observations from the rows' own constants (the depot's shares are 0 there too).
  for (std::size_t b = 0; b < batch; ++b) {
    const RowConstants& c = constants_[b];
    const Point origin = scenarios_[b].frameOrigin();
    for (std::size_t node = 0; node < nodes_; ++node) {
      double* position = &positions_[(b * nodes_ + node) * 2];
      position[0] = c.x[node];
      position[1] = c.y[node];
      double* feature = &features_[(b * nodes_ + node) * kFeatures];
      feature[0] = (c.x[node] - origin.x) / c.scale;
      feature[1] = (c.y[node] - origin.y) / c.scale;
      feature[2] = c.dataShare[node];
      feature[3] = c.hoverShare[node];
    }
  }
  reset();
}

void BatchEnvironment::reset() {
  const std::size_t batch = scenarios_.size();
  rows_.clear();
  rows_.reserve(batch);
  for (const RowConstants& c : constants_) rows_.emplace_back(c, ReturnRule::Chosen);
  current_.assign(batch, 0);
  steps_.assign(batch, 0);
  storageLeft_.assign(batch, 1.0);
  batteryLeft_.assign(batch, 1.0);
  reward_.assign(batch, 0.0);
  visited_.assign(batch * nodes_, 0);
  mask_.assign(batch * nodes_, 0);
  done_.assign(batch, 0);
  routes_.assign(batch, std::vector<Route>(1));
  for (std::size_t b = 0; b < batch; ++b) computeMask(b);
}

void BatchEnvironment::computeMask(std::size_t b) {
  std::uint8_t* allowed = &mask_[b * nodes_];
  std::fill(allowed, allowed + nodes_, 0);
  if (done_[b]) {  // finished: the depot alone, as a no-op
    allowed[0] = 1;
    return;
  }
  RowEnvironment& row = rows_[b];
  row.computeMask();
  // The row form lists the depot and the unserved IoTDs; the mask is over every node.
  for (int r = 0; r < row.active(); ++r) allowed[row.nodeAt(r)] = row.allowed()[r] != 0;
}

void BatchEnvironment::step(const std::int64_t* actions) {
  // Every action is checked before any row moves, so a refused one changes nothing.
  for (std::size_t b = 0; b < scenarios_.size(); ++b) {
    const std::int64_t node = actions[b];
    if (done_[b]) continue;
    if (node < 0 || node >= static_cast<std::int64_t>(nodes_))
      throw InputError("Env.step", fmt::format("actions[{}]", b), std::to_string(node), fmt::format("is not a node (0 … {})", nodes_ - 1));
    if (!mask_[b * nodes_ + static_cast<std::size_t>(node)])
      throw InputError("Env.step", fmt::format("actions[{}]", b), std::to_string(node), "is refused by the action mask");
  }
  for (std::size_t b = 0; b < scenarios_.size(); ++b) {
    reward_[b] = 0.0;
    if (done_[b]) continue;
    const std::int64_t node = actions[b];
    RowEnvironment& row = rows_[b];
    ++steps_[b];
    row.step(node, false);  // chosen returns: never through the depot unasked
    current_[b] = node;
    storageLeft_[b] = row.storage();
    batteryLeft_[b] = row.battery();
    if (node == 0) {
      // Back at the depot: the route closes and a fresh UAV starts.
      if (row.finished()) {
        done_[b] = 1;
        reward_[b] = -evaluatePlan(problems_[b], plan(b)).totalEnergyJ;
      } else {
        routes_[b].emplace_back();
      }
    } else {
      visited_[b * nodes_ + static_cast<std::size_t>(node)] = 1;
      routes_[b].back().iotds.push_back(static_cast<std::size_t>(node - 1));
    }
    computeMask(b);
  }
}

bool BatchEnvironment::allDone() const {
  return std::all_of(done_.begin(), done_.end(), [](std::uint8_t d) { return d != 0; });
}

Plan BatchEnvironment::plan(std::size_t b) const {
  Plan plan;
  for (const Route& route : routes_[b])
    if (!route.iotds.empty()) plan.routes.push_back(route);
  plan.solver = "env";
  return plan;
}

}  // namespace autowpt::environment
