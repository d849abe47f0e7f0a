#pragma once
// Task-like roadmap seeds: the TCP pointing down at a few heights above a grid on the top face of
// every box obstacle within TaskSeedReach (trays, fixtures, the table), every IK solution. These
// put roadmap nodes where pick-and-place moves start and end, down in the narrow space above the
// slots.
#include <cstdint>
#include <vector>

#include "common/collision/cell_model.h"
#include "common/kinematics/robot_model.h"
#include "services/path/lib/planning_space.h"

namespace cellplan::path {

// How far from the base axis (horizontally) a top is seeded: the upper arm and forearm
// (|a2| + |a3|; UR5 0.817 m, UR10 1.18 m). Tops beyond it are reached, if at all, with the arm
// stretched at the edge of its workspace: the seeds there took the share of the tops the tasks
// use, and the demo cell's 40-workpiece plans executed 9 % longer with the looser triangle bound
// along the whole chain (1.25 m for the UR5; tests/bench/REPORT.md, "workflow benchmark").
double TaskSeedReach(const kinematics::RobotModel& robot);

// At most `max_seeds`, drawn with `seed` (deterministic).
std::vector<Joints> TopDownSeeds(const kinematics::RobotModel& robot,
                                 const collision::CellModel& cell, int max_seeds, uint64_t seed);

}  // namespace cellplan::path
