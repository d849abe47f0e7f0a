#pragma once
// Grasps blocked by neighbours on the tray (issue #15). The IK service reports, per grasp
// candidate, the other tray pieces its open fingers or linear moves touch (IkCandidate.blocked_by);
// such a grasp is usable once they are picked. Here: what lies on the tray for that check, and
// which workpieces can ever be picked once blockers that never leave are taken into account.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "cellplan/v1/gateway.pb.h"
#include "gateway/plan/ik_stage.h"

namespace cellplan::gateway::plan {

// The type's grasp offset (the piece's frame in the TCP frame at its grasp); identity if unset.
Eigen::Matrix4d TypeGraspOffset(const cellplan::v1::CellModel& cell, const std::string& type);

// Every task workpiece on the tray at the start, at its first grasp pose times its type's grasp
// offset (where WorldState puts it; `types[i]` as PlanInput.types).
std::vector<cellplan::v1::PresentWorkpiece> TrayPieces(const cellplan::v1::Task& task,
                                                       const std::vector<std::string>& types,
                                                       const cellplan::v1::CellModel& cell);

// A workpiece can be picked once one of its grasps waits only for pieces that can be picked
// before it (a fixpoint: picking only removes obstacles). The others are unreachable: added to
// ik->unreachable (task order kept) with a reason naming their blockers and why those never
// leave (never picked by IK, blocked in turn: a cycle). Grasps of the reachable ones that wait
// for a piece that never leaves are removed from their solution.
void ResolveBlockers(const cellplan::v1::Task& task, IkResult* ik);

}  // namespace cellplan::gateway::plan
