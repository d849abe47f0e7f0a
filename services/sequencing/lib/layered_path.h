#pragma once
// For a fixed cluster order, the best node of every cluster, exactly: a shortest path through the
// layers of candidates, run once per node of the root cluster (the order is a cycle).
#include <vector>

#include "services/sequencing/lib/cluster_graph.h"

namespace cellplan::sequencing {

// `order` lists clusters, order[0] == 0. Writes one node per position to *nodes; returns the cost.
// Honours node precedence (a node only where its `after` clusters come earlier); infinity when
// no choice of nodes does.
double BestNodesForOrder(const ClusterGraph& g, const std::vector<int>& order,
                         std::vector<int>* nodes);

}  // namespace cellplan::sequencing
