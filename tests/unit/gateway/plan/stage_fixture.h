#pragma once
// A plan's inputs for one stage at a time: the request, its checked input, the IK answers of the
// fake IK service, and the pick graph over them.
#include <gtest/gtest.h>

#include <memory>
#include <optional>

#include "gateway/plan/ik_stage.h"
#include "gateway/plan/pick_graph.h"
#include "gateway/plan/plan_context.h"
#include "gateway/plan/plan_input.h"
#include "tests/support/fake_backends.h"

namespace cellplan::gateway::plan {

struct StagePlan {
  explicit StagePlan(const std::vector<std::string>& ids, OrchestratorOptions opts = {})
      : request(fake::Request(ids)), options(opts) {}

  // Checks the input and solves IK with the fake; the graph is then ready. `linear`: every
  // candidate gets an approach start and a retreat end (its own configuration: the fake's lines
  // have length 0), so each move is a transfer plus the node's linear moves.
  void Solve(bool linear = false) {
    ASSERT_TRUE(CheckInput(request, options, &input).ok());
    IkResult ik;
    ASSERT_TRUE(SolveIk(ctx(), input, [](const cellplan::v1::WorkpieceSolution&) {}, &ik).ok());
    if (linear) {
      for (auto& sol : ik.solutions)
        for (auto* list : {sol.mutable_grasp(), sol.mutable_putaway()})
          for (auto& c : *list) {
            *c.mutable_approach_config() = c.config();
            *c.mutable_retreat_config() = c.config();
          }
    }
    graph.emplace(request.task(), input.types, std::move(ik.solutions));
  }
  PlanContext ctx() { return PlanContext{request, options, backends, deadline, scene}; }

  cellplan::v1::PlanRequest request;
  OrchestratorOptions options;
  fake::FakeBackends backends;
  Clock::time_point deadline = Clock::now() + std::chrono::seconds(30);
  PlanInput input;
  std::optional<PickGraph> graph;
  // After request, options and backends: it refers to them (registers nothing with the fake,
  // which supports scenes only when a test turns them on).
  PlanScene scene{backends, request, options.scenes};
};

}  // namespace cellplan::gateway::plan
