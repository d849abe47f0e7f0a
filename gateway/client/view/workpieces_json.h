#pragma once
// The workpieces for the page: where each lies, when it is held and where it is left (the TCP at
// release, C++ forward kinematics), the unreachable ones, and every task workpiece the plan does
// not mention (shown, never silently dropped).
#include <nlohmann/json.hpp>
#include <vector>

#include "cellplan/v1/gateway.pb.h"
#include "common/collision/cell_model.h"
#include "common/kinematics/robot_model.h"
#include "gateway/client/view/plan_segments.h"

namespace cellplan::client::view {

// From plan.json's "picks" and "unreachable"; `task` (may be null) gives types and where the
// unreachable ones lie. Throws StatusError(INVALID_ARGUMENT) naming the plan.json field at fault.
nlohmann::json WorkpiecesJson(const nlohmann::json& plan, const std::vector<PlanSegment>& segs,
                              const kinematics::RobotModel& robot, const collision::CellModel& cell,
                              const v1::Task* task);

}  // namespace cellplan::client::view
