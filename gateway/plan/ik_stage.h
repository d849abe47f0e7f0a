#pragma once
// Stage 1: IK. The workpieces go to the IK service in batches (OrchestratorOptions::ik_batch),
// all batches at once; each answer's candidates are pruned (candidates.h) and handed on in
// completion order. Errors name the task's field, not the batch's.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "gateway/plan/plan_context.h"
#include "gateway/plan/plan_input.h"

namespace cellplan::gateway::plan {

struct IkResult {
  std::vector<cellplan::v1::WorkpieceSolution> solutions;  // per workpiece, candidates pruned
  std::vector<bool> feasible;  // has at least one grasp and one put-down candidate
  std::vector<std::pair<int, std::string>> unreachable;  // (workpiece, why), in task order
  double ms = 0;
};

// `on_solved` is called on the calling thread, once per workpiece as its batch is answered.
// Returns the first error (the plan ends), with the field as the task's; otherwise OK.
Status SolveIk(const PlanContext& ctx, const PlanInput& input,
               const std::function<void(const cellplan::v1::WorkpieceSolution&)>& on_solved,
               IkResult* out);

// "workpieces[0].grasp_poses[1]" of the batch holding task workpieces `batch` ->
// "task.workpieces[batch[0]].grasp_poses[1]"; other fields unchanged.
std::string GlobalField(const std::string& field, const std::vector<int>& batch);

}  // namespace cellplan::gateway::plan
