#include "environment/BatchEnvironment.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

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
  nodes_ = n + 1;
  const std::size_t batch = scenarios_.size();
  positions_.assign(batch * nodes_ * 2, 0.0);
  features_.assign(batch * nodes_ * kFeatures, 0.0);
  for (std::size_t b = 0; b < batch; ++b) {
    const Scenario& s = scenarios_[b];
    const ProblemData& p = problems_[b];
    const Point origin = s.frameOrigin();
    const double scale = s.scaleM();
    for (std::size_t node = 0; node < nodes_; ++node) {
      const Point at = node == 0 ? s.depot : p.position(node - 1);
      double* position = &positions_[(b * nodes_ + node) * 2];
      position[0] = at.x;
      position[1] = at.y;
      double* feature = &features_[(b * nodes_ + node) * kFeatures];
      feature[0] = (at.x - origin.x) / scale;
      feature[1] = (at.y - origin.y) / scale;
      if (node > 0) {
        feature[2] = p.dataBits(node - 1) / p.storageBits();
        feature[3] = std::isfinite(p.batteryJ()) ? p.hoverEnergy(node - 1) / p.batteryJ() : 0.0;
      }
    }
  }
  reset();
}

void BatchEnvironment::reset() {
  const std::size_t batch = scenarios_.size();
  current_.assign(batch, 0);
  steps_.assign(batch, 0);
  storageLeft_.assign(batch, 1.0);
  batteryLeft_.assign(batch, 1.0);
  reward_.assign(batch, 0.0);
  visited_.assign(batch * nodes_, 0);
  mask_.assign(batch * nodes_, 0);
  done_.assign(batch, 0);
  routeDistance_.assign(batch, 0.0);
  routeHoverJ_.assign(batch, 0.0);
  routeDataBits_.assign(batch, 0.0);
  served_.assign(batch, 0);
  routes_.assign(batch, std::vector<Route>(1));
  for (std::size_t b = 0; b < batch; ++b) computeMask(b);
}

void BatchEnvironment::computeMask(std::size_t b) {
  const ProblemData& p = problems_[b];
  const Scenario& s = scenarios_[b];
  std::uint8_t* allowed = &mask_[b * nodes_];
  const std::uint8_t* seen = &visited_[b * nodes_];
  const std::int64_t here = current_[b];
  const Point at = here == 0 ? s.depot : p.position(static_cast<std::size_t>(here - 1));
  const double storageLimit = p.storageBits() * (1.0 + kCapacitySlack);
  const double batteryLimit = p.batteryJ() * (1.0 + kCapacitySlack);
  bool anyIotd = false;
  for (std::size_t node = 1; node < nodes_; ++node) {
    const std::size_t i = node - 1;
    bool ok = !seen[node] && routeDataBits_[b] + p.dataBits(i) <= storageLimit;
    if (ok) {
      const double distance = routeDistance_[b] + s.distance(at, p.position(i)) + p.distanceToDepot(i);
      // distance · P^F / v, in the verifier's order of operations.
      ok = distance * s.uav.flightPowerW / s.uav.speedMps + (routeHoverJ_[b] + p.hoverEnergy(i)) <= batteryLimit;
    }
    allowed[node] = ok;
    anyIotd = anyIotd || ok;
  }
  // The depot: from an IoTD, or when nothing else may be chosen (forced back; or done).
  allowed[0] = here != 0 || !anyIotd;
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
    const ProblemData& p = problems_[b];
    const Scenario& s = scenarios_[b];
    ++steps_[b];
    if (node == 0) {
      // Back at the depot: the route closes and a fresh UAV starts.
      current_[b] = 0;
      routeDistance_[b] = routeHoverJ_[b] = routeDataBits_[b] = 0.0;
      storageLeft_[b] = batteryLeft_[b] = 1.0;
      if (served_[b] == nodes_ - 1) {
        done_[b] = 1;
        reward_[b] = -evaluatePlan(p, plan(b)).totalEnergyJ;
      } else {
        routes_[b].emplace_back();
      }
    } else {
      const std::size_t i = static_cast<std::size_t>(node - 1);
      const Point at = current_[b] == 0 ? s.depot : p.position(static_cast<std::size_t>(current_[b] - 1));
      routeDistance_[b] += s.distance(at, p.position(i));
      routeHoverJ_[b] += p.hoverEnergy(i);
      routeDataBits_[b] += p.dataBits(i);
      visited_[b * nodes_ + static_cast<std::size_t>(node)] = 1;
      ++served_[b];
      routes_[b].back().iotds.push_back(i);
      current_[b] = node;
      storageLeft_[b] = 1.0 - routeDataBits_[b] / p.storageBits();
      batteryLeft_[b] = std::isfinite(p.batteryJ())
                            ? 1.0 - (routeDistance_[b] * s.uav.flightPowerW / s.uav.speedMps + routeHoverJ_[b]) / p.batteryJ()
                            : 1.0;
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
