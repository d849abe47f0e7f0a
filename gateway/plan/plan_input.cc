#include "gateway/plan/plan_input.h"

#include <cmath>

#include "common/kinematics/robot_proto.h"
#include "gateway/plan/linear_moves.h"
#include "gateway/request_limits.h"

namespace cellplan::gateway::plan {

Status CheckInput(const cellplan::v1::PlanRequest& request, const OrchestratorOptions& options,
                  PlanInput* out) {
  const auto& task = request.task();
  try {
    out->robot = kinematics::RobotFromProto(request.robot(), "robot");
    out->start = kinematics::JointsFromProto(task.start(), "task.start");
    out->end = kinematics::JointsFromProto(task.end(), "task.end");
  } catch (const StatusError& e) {
    return e.status();
  }
  const int n = task.workpieces_size();
  if (Status s = CheckPlanRequestLimits(request, {.max_workpieces = options.max_workpieces}); !s.ok())
    return s;
  if (task.grasp_dwell_s() < 0 || task.putaway_dwell_s() < 0 ||
      !std::isfinite(task.grasp_dwell_s()) || !std::isfinite(task.putaway_dwell_s()))
    return InvalidArgument("task.grasp_dwell_s", "dwell times must be finite and >= 0");
  if (Status s = ResolveLinearMoves(task, &out->linear, &out->linear_speed); !s.ok()) return s;
  const std::string first_type =
      request.cell().workpiece_types_size() > 0 ? request.cell().workpiece_types(0).name() : "";
  for (int i = 0; i < n; ++i) {
    const auto& w = task.workpieces(i);
    const std::string f = "task.workpieces[" + std::to_string(i) + "]";
    if (w.id().empty()) return InvalidArgument(f + ".id", "workpiece id must not be empty");
    if (!out->index.emplace(w.id(), i).second)
      return InvalidArgument(f + ".id", "duplicate workpiece id '" + w.id() + "'");
    if (w.grasp_poses_size() == 0) return InvalidArgument(f + ".grasp_poses", "no grasp pose");
    if (w.putaway_poses_size() == 0)
      return InvalidArgument(f + ".putaway_poses", "no put-down pose");
    out->types.push_back(w.type().empty() ? first_type : w.type());
  }
  for (int i = 0; i < task.precedence_size(); ++i) {
    const auto& p = task.precedence(i);
    const std::string f = "task.precedence[" + std::to_string(i) + "]";
    if (!out->index.count(p.before()))
      return InvalidArgument(f + ".before", "unknown workpiece id '" + p.before() + "'");
    if (!out->index.count(p.after()))
      return InvalidArgument(f + ".after", "unknown workpiece id '" + p.after() + "'");
  }
  return Status::Ok();
}

}  // namespace cellplan::gateway::plan
