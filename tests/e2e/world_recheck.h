#pragma once
// Issue #15's independent re-check of a plan.json: every segment against the full world of its
// moment (the static cell, the workpieces present then, the held piece), densely.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "tests/e2e/plan_checks.h"

namespace cellplan::e2e {

// Rebuilds where each workpiece lies from the plan (all on the tray at their first task grasp
// pose; a piece leaves at its grasp_approach, lands at the end of its put_approach at the plan's
// put-down pose, or back at its grasp pose for a put-back; with the linear moves off, at the
// transfer into the grasp or put-down), then checks each segment, of every kind, its timed points and the straight joint moves between them (<= 0.5 deg
// per joint) with that segment's world (services/path QueryWorld with the segment's kind: present pieces, the
// fingers at the release width when empty-handed, contact with a support only within the contact
// zone of the rest pose of a grasp_retreat or put_approach), with
// half the cell's safety margin: what the planner's dense check guarantees between its samples.
// `cell_file`: the cell the plan was made for. Returns the problems; empty = valid.
//
// kExactMeshes (issue 12): the same worlds with the robot's exact link meshes instead of the
// planner's covering spheres (FCL mesh-mesh, exact BVH, as tests/e2e/mesh_recheck) and no safety
// margin: a real contact with the cell, a present piece or the held one. A model independent of
// the planner's checker; for a preset robot the capsules are the robot's geometry either way.
enum class WorldRecheckModel { kPlanner, kExactMeshes };
std::vector<std::string> CheckPlanWorld(const nlohmann::json& plan, const PlanExpectations& expect,
                                        const std::string& cell_file,
                                        WorldRecheckModel model = WorldRecheckModel::kPlanner);

}  // namespace cellplan::e2e
