#pragma once
// The input checks of a plan: the robot, the start and end configurations, the workpieces and the
// precedence rules, each error naming its field. What they read is kept for the stages.
#include <map>
#include <string>
#include <vector>

#include "common/kinematics/robot_model.h"
#include "gateway/plan/plan_context.h"

namespace cellplan::gateway::plan {

struct PlanInput {
  kinematics::RobotModel robot;
  kinematics::Joints start, end;
  std::map<std::string, int> index;  // workpiece id -> index in the task
  std::vector<std::string> types;    // the type each workpiece is held as
  std::vector<cellplan::v1::LinearMoves> linear;  // each workpiece's approach / retreat, resolved
  double linear_speed = 0.25;        // TCP speed of the linear moves, m/s
};

// INVALID_ARGUMENT naming the field, or OK with `*out` filled.
Status CheckInput(const cellplan::v1::PlanRequest& request, const OrchestratorOptions& options,
                  PlanInput* out);

}  // namespace cellplan::gateway::plan
