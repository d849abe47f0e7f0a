#pragma once
// A true lower bound on a sequencing problem's optimal motion time, for reporting the heuristic's
// gap where no proof exists (20-40 workpieces): the assignment relaxation of the workpiece-level
// path GTSP. Each workpiece j is entered from one predecessor i (a workpiece or the start) at
// c(i, j) = min over i's put-downs p, j's grasps g and put-downs p' of MoveTime(p, g) +
// MoveTime(g, p'), relaxing the coupling of p' with j's own outgoing move; the end is entered at
// min over i's put-downs of MoveTime(p, end). Every order is an assignment (closed by end ->
// start at 0), so the cheapest assignment (Hungarian method, O(n^3)) plus the dwells bounds
// every order from below. Precedence and forbidden moves are relaxed (the bound stays valid).
#include "services/sequencing/lib/sequencing_problem.h"

namespace cellplan::sequencing {

// Validates like SolveSequencing. A problem with arc_costs is INVALID_ARGUMENT ("arc_costs"): the
// bound is over MoveTime costs only.
double AssignmentLowerBound(const SequencingProblem& problem);

}  // namespace cellplan::sequencing
