#pragma once
// Exact solver: dynamic programming over subsets of clusters with the node choice folded into the
// state (visited clusters, last node), run once per node of the root cluster (the depot for path
// problems, so once). Precedence and node precedence (`after`) prune the states; missing arcs are skipped.
#include <chrono>
#include <cstdint>
#include <vector>

#include "services/sequencing/lib/cluster_graph.h"

namespace cellplan::sequencing {

enum class ExactStatus {
  kOptimal,     // nodes is a proven optimal tour
  kInfeasible,  // proven: no tour avoids the missing arcs and honours precedence
  kTimedOut,    // the deadline passed first; nodes empty
};

struct ExactResult {
  ExactStatus status = ExactStatus::kTimedOut;
  std::vector<int> nodes;  // ClusterGraph node ids, nodes[0] in cluster 0
  double cost = 0;
  uint64_t states = 0;  // (subset, root node) states expanded
};

// Estimated inner-loop operations and memory of SolveExactDp, used to decide whether it fits.
double EstimateExactOps(const ClusterGraph& g);
double EstimateExactBytes(const ClusterGraph& g);
// The largest number of non-root clusters the DP accepts at all (its subset index is 32 bit).
inline constexpr int kExactMaxClusters = 30;

ExactResult SolveExactDp(const ClusterGraph& g, std::chrono::steady_clock::time_point deadline);

}  // namespace cellplan::sequencing
