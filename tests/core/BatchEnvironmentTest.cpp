#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "environment/BatchEnvironment.h"
#include "generate/Generator.h"
#include "generate/Presets.h"
#include "system/InputError.h"
#include "system/Random.h"
#include "system/Verifier.h"

namespace autowpt {
namespace {

using environment::BatchEnvironment;

/// Tight storage and battery on a small field, so that both refuse often.
Scenario tightScenario(std::uint64_t seed, std::size_t n) {
  generate::GeneratorSettings settings = generate::paperPreset();
  settings.n = n;
  settings.region = {200.0, 200.0};
  settings.uav.storageMb = 3.0;
  settings.uav.batteryMah = 200.0;
  return generate::generateScenario(settings, seed);
}

TEST(BatchEnvironment, TheMaskAllowsExactlyWhatTheVerifierAccepts) {
  std::vector<Scenario> scenarios;
  for (std::uint64_t s = 0; s < 4; ++s) scenarios.push_back(tightScenario(s, 12));
  BatchEnvironment env(scenarios);
  Rng rng(5);
  std::vector<std::vector<std::vector<std::size_t>>> routes(scenarios.size(), std::vector<std::vector<std::size_t>>(1));
  int checked = 0, refused = 0;
  while (!env.allDone()) {
    std::vector<std::int64_t> actions(env.batchSize(), 0);
    for (std::size_t b = 0; b < env.batchSize(); ++b) {
      if (env.done()[b]) continue;
      const Scenario& s = scenarios[b];
      std::vector<char> served(s.iotds.size(), 0);
      for (const auto& r : routes[b])
        for (std::size_t i : r) served[i] = 1;
      std::vector<std::int64_t> allowed;
      for (std::size_t node = 0; node < env.nodes(); ++node) {
        const bool mask = env.mask()[b * env.nodes() + node] != 0;
        if (mask) allowed.push_back(static_cast<std::int64_t>(node));
        if (node == 0) {
          EXPECT_EQ(mask, env.current()[b] != 0 || std::none_of(env.mask().begin() + static_cast<std::ptrdiff_t>(b * env.nodes() + 1),
                                                                 env.mask().begin() + static_cast<std::ptrdiff_t>((b + 1) * env.nodes()),
                                                                 [](std::uint8_t m) { return m != 0; }));
          continue;
        }
        const std::size_t i = node - 1;
        if (served[i]) {
          EXPECT_FALSE(mask);
          continue;
        }
        // The open route extended by i; every other unserved IoTD on a UAV of its own.
        Plan plan;
        for (std::size_t r = 0; r + 1 < routes[b].size(); ++r) plan.routes.push_back({routes[b][r]});
        plan.routes.push_back({routes[b].back()});
        plan.routes.back().iotds.push_back(i);
        for (std::size_t j = 0; j < s.iotds.size(); ++j)
          if (!served[j] && j != i) plan.routes.push_back({{j}});
        const bool verified = verifyPlan(s, plan).ok();
        EXPECT_EQ(mask, verified) << "row " << b << " node " << node;
        ++checked;
        refused += !verified;
      }
      ASSERT_FALSE(allowed.empty());
      actions[b] = allowed[rng.below(allowed.size())];
      if (actions[b] == 0) {
        routes[b].emplace_back();
      } else {
        routes[b].back().push_back(static_cast<std::size_t>(actions[b] - 1));
      }
    }
    env.step(actions.data());
    for (std::size_t b = 0; b < env.batchSize(); ++b)
      if (env.done()[b] && env.reward()[b] != 0.0) {
        // The finishing step's reward is minus the verified plan's energy, exactly.
        const Plan plan = env.plan(b);
        EXPECT_TRUE(verifyPlan(scenarios[b], plan).ok());
        EXPECT_EQ(env.reward()[b], -evaluatePlan(env.problem(b), plan).totalEnergyJ);
      }
  }
  EXPECT_GT(checked, 150);
  EXPECT_GT(refused, 30);
}

TEST(BatchEnvironment, RefusesMaskedActionsAndMixedSizes) {
  std::vector<Scenario> scenarios = {tightScenario(1, 5), tightScenario(2, 5)};
  BatchEnvironment env(scenarios);
  EXPECT_EQ(env.nodes(), 6u);
  EXPECT_EQ(env.mask()[0], 0);  // at the depot with work to do
  const std::int64_t depot[] = {0, 1};
  EXPECT_THROW(env.step(depot), InputError);
  const std::int64_t outside[] = {1, 6};
  EXPECT_THROW(env.step(outside), InputError);
  scenarios.push_back(tightScenario(3, 6));
  EXPECT_THROW(BatchEnvironment{scenarios}, InputError);
}

}  // namespace
}  // namespace autowpt
