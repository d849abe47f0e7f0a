#pragma once
// Solves a GtspProblem: the exact DP while it fits the budgets (kAuto), otherwise (or on request)
// the iterated local search started from nearest neighbour.
#include <vector>

#include "services/sequencing/lib/gtsp_problem.h"
#include "services/sequencing/lib/solve_options.h"

namespace cellplan::sequencing {

struct GtspSolution {
  std::vector<int> tour;  // problem node ids in visiting order, one per cluster
  double cost = 0;
  bool proven_optimal = false;
  SolveStats stats;
};

// Validates, then solves. Throws StatusError: INVALID_ARGUMENT (bad problem), FAILED_PRECONDITION
// (no tour avoids the missing arcs; field "forbidden"; or node precedence leaves clusters that no
// order reaches; field "node_after"), RESOURCE_EXHAUSTED (kExact too large),
// DEADLINE_EXCEEDED (kExact did not finish within the time budget).
GtspSolution SolveGtsp(const GtspProblem& problem, const SolveOptions& options);

// The nearest-neighbour baseline alone (no improvement); cost may be kNoArc-level if it got stuck.
GtspSolution SolveGtspNearestNeighbour(const GtspProblem& problem);

// The heuristic's default stall limit for a problem with this many clusters.
uint64_t DefaultStallIterations(int num_clusters);

}  // namespace cellplan::sequencing
