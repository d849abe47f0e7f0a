#pragma once
// Heuristic solver: iterated local search over the cluster order. Moves: or-opt (segments of 1-3
// clusters; a single moved cluster also picks its best node at the new place), asymmetric 2-opt
// (segment reversal), and, when no move helps, the exact best nodes for the order (layered
// shortest path). Perturbation: ruin-and-recreate (remove a few clusters, reinsert each at its best
// place) or a double bridge when there is no precedence; acceptance of slightly worse tours. Deterministic for a seed when it stops on
// iterations rather than the deadline; always honours precedence
// and node precedence.
#include <chrono>
#include <cstdint>
#include <vector>

#include "services/sequencing/lib/cluster_graph.h"

namespace cellplan::sequencing {

struct IlsOptions {
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  uint64_t max_iterations = 0;    // 0 = no limit
  uint64_t stall_iterations = 0;  // stop after this many perturbations without a better tour; 0 = no limit
  uint64_t seed = 1;
};

struct IlsResult {
  std::vector<int> nodes;  // ClusterGraph node ids, nodes[0] in cluster 0
  double cost = 0;
  uint64_t iterations = 0;
};

// `initial` must honour precedence (NearestNeighbourTour does). The result is never worse.
IlsResult SolveIls(const ClusterGraph& g, const std::vector<int>& initial, const IlsOptions& options);

}  // namespace cellplan::sequencing
