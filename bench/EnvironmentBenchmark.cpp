// The torch-free batched environment's step (environment::BatchEnvironment, which autowpt.Env
// binds): median time of one step over B rows, a uniformly random policy choosing among the
// allowed nodes (its choice is not timed).
//
//   bench_environment [--batch B] [--n N] [--episodes E]

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "BenchOptions.h"
#include "environment/BatchEnvironment.h"
#include "generate/Generator.h"
#include "generate/Presets.h"
#include "system/Random.h"

using namespace autowpt;

int main(int argc, char** argv) {
  std::size_t batch = 64, n = 100;
  int episodes = 20;
  bench::BenchOptions commandLine;
  commandLine.option("--batch", batch).option("--n", n).option("--episodes", episodes);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  std::vector<Scenario> scenarios;
  auto settings = generate::paperPreset();
  settings.n = n;
  for (std::size_t b = 0; b < batch; ++b) scenarios.push_back(generate::generateScenario(settings, 1000 + b));
  environment::BatchEnvironment env(scenarios);
  Rng rng(1);
  std::vector<double> us;
  std::vector<std::int64_t> actions(batch);
  std::vector<std::int64_t> allowed;
  for (int e = 0; e <= episodes; ++e) {  // episode 0 warms up
    env.reset();
    while (!env.allDone()) {
      for (std::size_t b = 0; b < batch; ++b) {
        allowed.clear();
        for (std::size_t node = 0; node < env.nodes(); ++node)
          if (env.mask()[b * env.nodes() + node]) allowed.push_back(static_cast<std::int64_t>(node));
        actions[b] = allowed[rng.below(allowed.size())];
      }
      const auto start = std::chrono::steady_clock::now();
      env.step(actions.data());
      const double t = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
      if (e > 0) us.push_back(t);
    }
  }
  std::sort(us.begin(), us.end());
  fmt::print("BatchEnvironment.step B={} N={}: median {:.1f} us over {} steps ({} episodes)\n", batch, n, us[us.size() / 2], us.size(),
             episodes);
  return 0;
}
