#pragma once
// plan.json's segments as the viewer reads them: endpoints, what is held, the planner, the kind
// and the trajectory points, checked (times never decrease, `dof` joints per point).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cellplan/v1/types.pb.h"
#include "common/kinematics/joints.h"

namespace cellplan::client::view {

struct PlanSegment {
  std::string from, to, holding, planner;
  std::string kind;  // plan.json's "kind" when present, else derived: approach, carry, put-back, retreat
  std::vector<v1::TrajectoryPoint> points;  // never empty
};

// Throws StatusError(INVALID_ARGUMENT) naming the field, e.g. "segments[3].points[2].q".
std::vector<PlanSegment> ReadSegments(const nlohmann::json& plan, int dof);

// A point's joints (it has kDof of them: ReadSegments checked).
kinematics::Joints PointJoints(const v1::TrajectoryPoint& p);

}  // namespace cellplan::client::view
