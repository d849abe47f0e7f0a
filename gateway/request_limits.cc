#include "gateway/request_limits.h"

#include <algorithm>
#include <string>

#include "common/limits/budget_check.h"

namespace cellplan::gateway {
namespace {

Status OverCap(const std::string& field, uint64_t count, const char* what, uint64_t cap) {
  return {StatusCode::kResourceExhausted,
          std::to_string(count) + " " + what + "; at most " + std::to_string(cap) + " per plan", field};
}

}  // namespace

Status CheckPlanRequestLimits(const cellplan::v1::PlanRequest& request, const PlanCaps& caps) {
  const auto& o = request.options();
  if (Status s = limits::CheckBudgetMs(o.sequencing_budget_ms(), "options.sequencing_budget_ms"); !s.ok())
    return s;
  if (Status s = limits::CheckBudgetMs(o.segment_budget_ms(), "options.segment_budget_ms"); !s.ok())
    return s;
  if (Status s = limits::CheckBudgetMs(o.improve_budget_ms(), "options.improve_budget_ms",
                                       caps.max_improve_budget_ms);
      !s.ok())
    return s;
  if (o.max_resequence_rounds() > caps.max_resequence_rounds)
    return OverCap("options.max_resequence_rounds", o.max_resequence_rounds(), "re-sequencing rounds",
                   caps.max_resequence_rounds);
  const auto& task = request.task();
  if (task.workpieces_size() > caps.max_workpieces)
    return OverCap("task.workpieces", task.workpieces_size(), "workpieces", caps.max_workpieces);
  if (task.precedence_size() > caps.max_precedence)
    return OverCap("task.precedence", task.precedence_size(), "precedence pairs", caps.max_precedence);
  uint64_t steps = 0;
  for (int i = 0; i < task.workpieces_size(); ++i) {
    const auto& w = task.workpieces(i);
    const std::string f = "task.workpieces[" + std::to_string(i) + "]";
    if (w.grasp_poses_size() > caps.max_poses_per_side)
      return OverCap(f + ".grasp_poses", w.grasp_poses_size(), "grasp poses", caps.max_poses_per_side);
    if (w.putaway_poses_size() > caps.max_poses_per_side)
      return OverCap(f + ".putaway_poses", w.putaway_poses_size(), "put-down poses", caps.max_poses_per_side);
    if (w.symmetry() > caps.max_symmetry)
      return OverCap(f + ".symmetry", w.symmetry(), "symmetry steps", caps.max_symmetry);
    steps += static_cast<uint64_t>(w.grasp_poses_size() + w.putaway_poses_size()) *
             std::max<uint32_t>(1, w.symmetry());
  }
  if (steps > caps.max_pose_steps)
    return OverCap("task.workpieces", steps, "pose steps (poses x symmetry, all workpieces)", caps.max_pose_steps);
  return Status::Ok();
}

}  // namespace cellplan::gateway
