#include "search/SearchSolution.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace autowpt::search {


void SearchRoute::assign(const SearchData& data, std::vector<int> visits, long clock) {
  visits_ = std::move(visits);
  const std::size_t n = visits_.size();
  cumDistance_.assign(n, 0.0);
  cumData_.assign(n, 0.0);
  cumHover_.assign(n, 0.0);
  data_.assign(n, 0.0);
  hover_.assign(n, 0.0);
  for (std::size_t p = 0; p < n; ++p) {
    const int node = visits_[p];
    data_[p] = data.dataBits(node);
    hover_[p] = data.hoverJ(node);
    if (p > 0) {
      cumDistance_[p] = cumDistance_[p - 1] + data.distance(visits_[p - 1], node);
      cumData_[p] = cumData_[p - 1] + data_[p];
      cumHover_[p] = cumHover_[p - 1] + hover_[p];
    } else {
      cumData_[p] = data_[p];
      cumHover_[p] = hover_[p];
    }
  }
  modifiedAt_ = clock;
  // Multiply-xorshift over the visits: the odd multipliers spread every bit of a node.
  std::uint64_t key = 0x9e3779b97f4a7c15ull * (static_cast<std::uint64_t>(n) + 1);
  for (const int node : visits_) {
    key = (key ^ static_cast<std::uint32_t>(node)) * 0xff51afd7ed558ccdull;
    key ^= key >> 29;
  }
  contentKey_ = key | 1;  // 0 is a cache's "nothing stored"
}

SearchSolution::SearchSolution(const SearchData& data, const Plan& plan)
    : data_(&data),
      routeOf_(static_cast<std::size_t>(data.numClients()) + 1, -1),
      positionOf_(static_cast<std::size_t>(data.numClients()) + 1, -1),
      predecessor_(static_cast<std::size_t>(data.numClients()) + 1, -1),
      successor_(static_cast<std::size_t>(data.numClients()) + 1, -1),
      isTouched_(static_cast<std::size_t>(data.numClients()) + 1, 0) {
  for (const Route& route : plan.routes) {
    std::vector<int> clients;
    for (std::size_t iotd : route.iotds) clients.push_back(static_cast<int>(iotd) + 1);
    addRoute(clients);
  }
}

Plan SearchSolution::toPlan() const {
  Plan plan;
  for (const SearchRoute& route : routes_) {
    if (route.numClients() == 0) continue;
    Route out;
    for (int p = 1; p < route.endPosition(); ++p) out.iotds.push_back(static_cast<std::size_t>(route.at(p) - 1));
    plan.routes.push_back(std::move(out));
  }
  return plan;
}

double SearchSolution::energyJ() const {
  double total = 0.0;
  for (const SearchRoute& route : routes_) total += data_->energyJ(route.whole());
  return total;
}

void SearchSolution::setRoute(int r, std::vector<int> visits) {
  if (visits.size() < 2 || visits.front() != 0 || visits.back() != 0)
    throw std::logic_error("a route must start and end at the depot");
  SearchRoute& route = routes_[static_cast<std::size_t>(r)];
  route.assign(*data_, std::move(visits), ++clock_);
  for (int p = 1; p < route.endPosition(); ++p) {
    const auto c = static_cast<std::size_t>(route.at(p));
    routeOf_[c] = r;
    positionOf_[c] = p;
    const int before = route.at(p - 1), after = route.at(p + 1);
    const bool sameArcs = (predecessor_[c] == before && successor_[c] == after) || (predecessor_[c] == after && successor_[c] == before);
    if (!sameArcs && !isTouched_[c]) {
      isTouched_[c] = 1;
      touched_.push_back(route.at(p));
    }
    predecessor_[c] = before;
    successor_[c] = after;
  }
}

std::vector<int> SearchSolution::takeTouched() {
  for (int c : touched_) isTouched_[static_cast<std::size_t>(c)] = 0;
  return std::exchange(touched_, {});
}

void SearchSolution::touchRoute(int r) {
  const SearchRoute& route = routes_[static_cast<std::size_t>(r)];
  for (int p = 1; p < route.endPosition(); ++p) {
    const auto c = static_cast<std::size_t>(route.at(p));
    if (isTouched_[c]) continue;
    isTouched_[c] = 1;
    touched_.push_back(route.at(p));
  }
}

int SearchSolution::addRoute(const std::vector<int>& clients) {
  routes_.emplace_back();
  std::vector<int> visits{0};
  visits.insert(visits.end(), clients.begin(), clients.end());
  visits.push_back(0);
  setRoute(numRoutes() - 1, std::move(visits));
  return numRoutes() - 1;
}

void SearchSolution::removeClients(const std::vector<int>& clients) {
  std::vector<bool> touched(routes_.size(), false);
  std::vector<bool> removing(routeOf_.size(), false);
  for (int c : clients) {
    if (routeOf(c) < 0) continue;
    removing[static_cast<std::size_t>(c)] = true;
    touched[static_cast<std::size_t>(routeOf(c))] = true;
  }
  for (std::size_t r = 0; r < routes_.size(); ++r) {
    if (!touched[r]) continue;
    std::vector<int> kept;
    for (int v : routes_[r].visits())
      if (v == 0 || !removing[static_cast<std::size_t>(v)]) kept.push_back(v);
    setRoute(static_cast<int>(r), std::move(kept));
  }
  for (int c : clients) {
    routeOf_[static_cast<std::size_t>(c)] = -1;
    positionOf_[static_cast<std::size_t>(c)] = -1;
    predecessor_[static_cast<std::size_t>(c)] = successor_[static_cast<std::size_t>(c)] = -1;
  }
}

void SearchSolution::dropEmptyRoutes() {
  std::size_t kept = 0;
  for (std::size_t r = 0; r < routes_.size(); ++r) {
    if (routes_[r].numClients() == 0) continue;
    if (kept != r) {
      std::vector<int> visits = routes_[r].visits();
      routes_[kept] = std::move(routes_[r]);
      setRoute(static_cast<int>(kept), std::move(visits));  // new index, new stamp
    }
    ++kept;
  }
  routes_.resize(kept);
}

void SearchSolution::restore(const SearchSolution& other) {
  const long clock = std::max(clock_, other.clock_);
  *this = other;
  clock_ = clock;
  takeTouched();  // what changed since `other` is undone by the copy
}

std::vector<int> spliceVisits(const SearchRoute& route, int from, int to, const std::vector<int>& insert) {
  const auto& v = route.visits();
  std::vector<int> out(v.begin(), v.begin() + from);
  out.insert(out.end(), insert.begin(), insert.end());
  out.insert(out.end(), v.begin() + to + 1, v.end());
  return out;
}

}  // namespace autowpt::search
