#pragma once
// The solvers' internal form of a GtspProblem: always a cycle, clusters renumbered so each is a
// contiguous node range and cluster 0 is the root that every tour starts from. A path problem
// becomes a cycle through a one-node depot cluster (depot -> v costs start_cost[v], v -> depot
// costs end_cost[v]). Missing arcs get a large finite penalty so local-search deltas stay finite.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "services/sequencing/lib/gtsp_problem.h"

namespace cellplan::sequencing {

inline constexpr double kPenalty = 1e12;         // cost of a missing arc inside the solvers
inline constexpr double kPenaltyThreshold = 1e11; // a tour at or above this uses a missing arc

struct ClusterGraph {
  int n = 0;                      // nodes
  int m = 0;                      // clusters, including the root
  std::vector<int> begin;         // m + 1: cluster k holds nodes [begin[k], begin[k+1])
  std::vector<int> cluster_of;    // n
  std::vector<double> cost;       // n * n row-major
  std::vector<double> cost_t;     // transposed: cost_t[v * n + u] = cost(u -> v), for column scans
  std::vector<int> to_problem_node;     // -1 for the depot
  bool has_depot = false;
  bool has_precedence = false;
  std::vector<std::vector<uint8_t>> before;  // m x m closure: before[a][b] = a precedes b
  // Node precedence (GtspProblem::node_after in these cluster ids): after[v] must all be
  // visited before node v. Empty lists when has_node_after is false.
  bool has_node_after = false;
  std::vector<std::vector<int>> after;  // n

  double Arc(int u, int v) const { return cost[static_cast<size_t>(u) * n + v]; }
  // Row of costs into v: In(v)[u] = cost(u -> v).
  const double* In(int v) const { return &cost_t[static_cast<size_t>(v) * n]; }
  const double* Out(int u) const { return &cost[static_cast<size_t>(u) * n]; }
  int ClusterSize(int k) const { return begin[k + 1] - begin[k]; }
};

ClusterGraph BuildClusterGraph(const GtspProblem& problem);

// A tour: one node per cluster in visiting order, nodes[0] in cluster 0.
double CycleCost(const ClusterGraph& g, const std::vector<int>& nodes);

// Maps a tour back to problem node ids in visiting order (path problems: depot dropped).
std::vector<int> ToProblemTour(const ClusterGraph& g, const std::vector<int>& nodes);

// True when the cluster order of `nodes` honours every precedence pair and every node's `after`.
bool HonoursPrecedence(const ClusterGraph& g, const std::vector<int>& nodes);

}  // namespace cellplan::sequencing
