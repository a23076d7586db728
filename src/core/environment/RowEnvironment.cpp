#include "environment/RowEnvironment.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "geometry/FlightDistances.h"

namespace autowpt::environment {

RowConstants rowConstants(const ProblemData& p) {
  const Scenario& s = p.scenario();
  RowConstants c;
  const std::size_t nodes = p.size() + 1;
  c.x.assign(nodes, 0.0), c.y.assign(nodes, 0.0), c.dataShare.assign(nodes, 0.0), c.hoverShare.assign(nodes, 0.0);
  c.x[0] = s.depot.x;
  c.y[0] = s.depot.y;
  const double batteryJ = p.batteryJ(), storageBits = p.storageBits();
  c.flightSharePerMetre = p.flightJoulesPerMetre() / batteryJ;  // 0 with an unlimited battery
  for (std::size_t i = 0; i < p.size(); ++i) {
    c.x[i + 1] = p.position(i).x;
    c.y[i + 1] = p.position(i).y;
    c.dataShare[i + 1] = p.dataBits(i) / storageBits;
    c.hoverShare[i + 1] = p.hoverEnergy(i) / batteryJ;
  }
  c.scale = s.scaleM();
  c.roundedDistances = s.distanceRule == DistanceRule::RoundedEuclidean;
  c.flights = p.sharedFlights();
  if (c.flights) c.flights->prepareEveryPair();
  return c;
}

RowEnvironment::RowEnvironment(const RowConstants& constants, ReturnRule returns)
    : c_(constants), returns_(returns), n_(static_cast<std::int64_t>(constants.x.size())), left_(n_ - 1), active_(n_) {
  for (std::int64_t i = 1; i < n_; ++i) {
    unservedData_ += c_.dataShare[static_cast<std::size_t>(i)];
    unservedHover_ += c_.hoverShare[static_cast<std::size_t>(i)];
  }
  for (std::int64_t i = 0; i < n_; ++i) {
    nodeAt_.push_back(i);
    rowOf_.push_back(i);
    depotDistance_.push_back(distance(0, i));
    freshFits_.push_back(i > 0 && fits(i, 1.0, 1.0, depotDistance_.back()));
  }
  allowed_.assign(static_cast<std::size_t>(n_), 0);
  hereDistance_.assign(static_cast<std::size_t>(n_), 0.0);
}

double RowEnvironment::distance(std::int64_t i, std::int64_t j) const {
  if (c_.flights) return c_.flights->distance(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
  const double dx = c_.x[static_cast<std::size_t>(i)] - c_.x[static_cast<std::size_t>(j)];
  const double dy = c_.y[static_cast<std::size_t>(i)] - c_.y[static_cast<std::size_t>(j)];
  const double d = std::sqrt(dx * dx + dy * dy);
  return c_.roundedDistances ? std::floor(d + 0.5) : d;
}

const double* RowEnvironment::work() {
  work_[0] = unservedData_;
  work_[1] = unservedHover_;
  work_[2] = static_cast<double>(left_) / static_cast<double>(std::max<std::int64_t>(1, n_ - 1));
  work_[3] = depotDistance_[static_cast<std::size_t>(current_)] / c_.scale;
  return work_;
}

void RowEnvironment::computeMask() {
  bool anyIotd = false;
  const double cx = c_.x[static_cast<std::size_t>(current_)], cy = c_.y[static_cast<std::size_t>(current_)];
  for (std::int64_t r = 1; r < active_; ++r) {
    const std::int64_t i = nodeAt_[static_cast<std::size_t>(r)];
    // One square root per row: the plain distance is kept for the local term, the mask uses it
    // under the scenario's distance rule (as distance() does).
    const double dx = cx - c_.x[static_cast<std::size_t>(i)], dy = cy - c_.y[static_cast<std::size_t>(i)];
    const double plain = std::sqrt(dx * dx + dy * dy);
    hereDistance_[static_cast<std::size_t>(r)] = plain;
    const double here = c_.flights ? distance(current_, i) : c_.roundedDistances ? std::floor(plain + 0.5) : plain;
    const bool ok = returns_ == ReturnRule::Implied ? freshFits_[static_cast<std::size_t>(i)] != 0 : fits(i, storage_, battery_, here);
    allowed_[static_cast<std::size_t>(r)] = ok;
    anyIotd = anyIotd || ok;
  }
  const double dx = c_.x[0] - cx, dy = c_.y[0] - cy;
  hereDistance_[0] = std::sqrt(dx * dx + dy * dy);
  allowed_[0] = (current_ != 0 && returns_ == ReturnRule::Chosen) || !anyIotd;
  if (current_ == 0 && !anyIotd) throw std::runtime_error("decoding is stuck at the depot");
}

bool RowEnvironment::returnsBefore(std::int64_t node) const {
  return returns_ == ReturnRule::Implied && node != 0 && current_ != 0 && !fits(node, storage_, battery_, distance(current_, node));
}

}  // namespace autowpt::environment
