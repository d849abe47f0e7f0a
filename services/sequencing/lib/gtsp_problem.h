#pragma once
// A generalised TSP: nodes grouped in clusters, a cost matrix, and a tour that visits exactly one
// node of every cluster. Either a closed cycle, or a path from an implicit start to an implicit end
// (then per-node start/end costs and cluster precedence apply). The workpiece sequencing problem
// is reduced to this form; the GTSP library files are read into it.
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace cellplan::sequencing {

// Cost of an arc that must not be used (forbidden, or not an arc of the graph).
inline constexpr double kNoArc = std::numeric_limits<double>::infinity();

enum class TourKind { kCycle, kPath };

struct GtspProblem {
  int num_nodes = 0;
  std::vector<std::vector<int>> clusters;  // node ids 0..num_nodes-1; every node in one cluster
  std::vector<double> cost;                // num_nodes^2, row-major: cost[from * n + to]
  TourKind kind = TourKind::kCycle;
  // kPath only: cost from the start to node v, and from node v to the end (kNoArc = forbidden).
  std::vector<double> start_cost, end_cost;
  // kPath only: cluster `first` is visited before cluster `second`.
  std::vector<std::pair<int, int>> precedence;
  // kPath only, empty or one list per node: clusters that must all be visited before the node
  // (node-level precedence: a grasp usable once its blocking neighbours are picked, issue #15).
  std::vector<std::vector<int>> node_after;

  double Cost(int from, int to) const { return cost[static_cast<size_t>(from) * num_nodes + to]; }
};

// Throws StatusError(INVALID_ARGUMENT) naming the field: sizes, node ids, empty clusters, nodes in
// two clusters, NaN or negative costs, precedence out of range or cyclic,
// node_after of the wrong size, out of range or naming the node's own cluster.
void ValidateGtspProblem(const GtspProblem& problem);

// Clusters that no visiting order reaches under precedence and node_after (a cluster whose every
// node waits for a cluster that cannot come first, or a cycle), ascending; empty = some order
// visits them all. Requires a valid problem.
std::vector<int> UnreachableClusters(const GtspProblem& problem);

// Cost of visiting `nodes` (one per cluster) in this order; kNoArc if an arc is missing.
double TourCost(const GtspProblem& problem, const std::vector<int>& nodes);

}  // namespace cellplan::sequencing
