#pragma once
// Solves a SequencingProblem by reducing it to a path GTSP whose nodes are the put-down
// candidates: the arc (put-down p of i) -> (put-down p' of j) costs the best grasp of j between
// them, so the grasp choice is exact and folded in. Costs are common/motion MoveTime.
#include <string>
#include <vector>

#include "services/sequencing/lib/sequencing_problem.h"
#include "services/sequencing/lib/solve_options.h"

namespace cellplan::sequencing {

struct SequencingSolution {
  std::vector<int> order;          // workpiece indices in execution order
  std::vector<std::string> order_ids;
  std::vector<int> grasp_index;    // per order entry
  std::vector<int> putaway_index;  // per order entry
  double motion_time_s = 0;        // moves plus dwell
  bool proven_optimal = false;
  SolveStats stats;
};

// Validates, then solves (see SolveGtsp for the errors thrown besides INVALID_ARGUMENT).
SequencingSolution SolveSequencing(const SequencingProblem& problem, const SolveOptions& options);

// The naive baseline: from the current configuration always take the cheapest next
// (grasp, put-down) of a workpiece whose predecessors are done.
SequencingSolution SolveSequencingNearestNeighbour(const SequencingProblem& problem);

// Motion time of a given plan, independent of the solvers (used by tests). Returns kNoArc if it
// uses a forbidden move or a grasp before a workpiece in its grasp_after; throws INVALID_ARGUMENT if it is not a plan for this problem.
double EvaluateSequence(const SequencingProblem& problem, const std::vector<int>& order,
                        const std::vector<int>& grasp_index, const std::vector<int>& putaway_index);

}  // namespace cellplan::sequencing
