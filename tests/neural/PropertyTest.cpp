// Property test of the neural designers: the core property test's 1 000 valid
// random small scenarios (tests/PropertyScenarios.h) through atom (the shipped model) and
// untrained pn, gnn and gpn models, greedy with and without local search, every tenth also with
// aug+multistart:4, all through the planning pipeline. Every plan must pass the verifier.

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <map>

#include "PropertyScenarios.h"
#include "neural/ModelFile.h"
#include "neural/decoding/Decoding.h"
#include "planning/Pipeline.h"
#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt::neural {
namespace {

TEST(NeuralProperty, EveryDesignerPlansEveryValidScenarioAndEveryPlanVerifies) {
  torch::manual_seed(17);
  std::map<std::string, Policy> policies;
  policies.emplace("atom", loadModel(AUTOWPT_SOURCE_DIR "/models/atom-paper/model.pt", torch::kCPU));
  for (Designer d : {Designer::PointerNetwork, Designer::Gnn, Designer::GraphPointerNetwork}) {
    ModelConfig c;
    c.designer = d;
    c.attention = c.pointerDecoder() ? Attention::Additive : Attention::Msa;  // each designer's default
    c.embeddingDim = 16;
    c.lstmHidden = 16;
    c.layers = 2;
    c.heads = 2;
    c.feedForwardDim = 32;
    policies.emplace(designerName(d), makePolicy(c));
  }
  for (auto& [name, policy] : policies) policy->eval();
  planning::setNeuralBackend([&](const std::string& solver, const planning::SolveOptions& options) -> planning::PreparedSolver {
    return [&policies, solver, decode = planning::parseDecode(options.decode)](const ProblemData& problem, std::uint64_t, const std::atomic<bool>*) {
      torch::NoGradGuard noGrad;
      return decodeBest(policies.at(solver), problem, decode, torch::kCPU);
    };
  });

  std::size_t planned = 0, index = 0;
  for (; planned < 1000; ++index) {
    ASSERT_LT(index, 20000u);
    const Scenario s = testing::propertyScenario(index);
    try {
      validateScenario(s, s.name);
    } catch (const InputError&) {
      continue;
    }
    ++planned;
    const ProblemData problem(s);
    for (const auto& [solver, policy] : policies)
      for (const bool improve : {false, true}) {
        std::vector<std::string> decodes{"greedy"};
        if (planned % 10 == 0 && !improve) decodes.push_back("aug+multistart:4");
        for (const std::string& decode : decodes) {
          planning::PlanRequest request;
          request.solver = solver;
          request.options.decode = decode;
          request.options.model = "in memory";
          if (improve) request.improveIterations = 30;
          const std::string what = s.name + " " + solver + " " + decode + (improve ? " --improve-iterations 30" : "");
          Plan plan;
          ASSERT_NO_THROW(plan = planning::planProblem(problem, request)) << what;
          const Verification verification = verifyPlan(s, evaluatePlan(problem, plan));
          ASSERT_TRUE(verification.ok()) << what << ": " << verification.violations.front();
        }
      }
  }
  planning::setNeuralBackend(nullptr);
  EXPECT_EQ(planned, 1000u);
}

}  // namespace
}  // namespace autowpt::neural
