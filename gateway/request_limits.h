#pragma once
// The gateway's request-wide checks on a PlanRequest, before any service is called: the time
// budgets follow the one rule of common/limits/budget_check.h (INVALID_ARGUMENT naming the field
// and the maximum), and the size caps below bound the work one small request can cause (over a
// cap: RESOURCE_EXHAUSTED naming the field and the cap). Documented in
// proto/cellplan/v1/gateway.proto. Pure: no sockets, no state.
#include <cstdint>

#include "cellplan/v1/gateway.pb.h"
#include "common/status/status.h"

namespace cellplan::gateway {

struct PlanCaps {
  int max_workpieces = 200;            // the gateway's --max-workpieces
  int max_poses_per_side = 1000;       // grasp_poses or putaway_poses of one workpiece
  uint32_t max_symmetry = 360;
  uint64_t max_pose_steps = 50000;     // sum of (grasp + put-down poses) x symmetry
  int max_precedence = 10000;
  uint32_t max_resequence_rounds = 20;
  double max_improve_budget_ms = 10000;  // options.improve_budget_ms
};

// OK, or the first violation found.
Status CheckPlanRequestLimits(const cellplan::v1::PlanRequest& request, const PlanCaps& caps);

}  // namespace cellplan::gateway
