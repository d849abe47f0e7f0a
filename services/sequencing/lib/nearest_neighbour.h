#pragma once
// The naive baseline: from the root, always move to the cheapest node of a cluster not yet
// visited whose predecessors are all visited, through a node whose `after` clusters are visited.
#include <vector>

#include "services/sequencing/lib/cluster_graph.h"

namespace cellplan::sequencing {

// A tour (nodes[0] in cluster 0); tries every root node and keeps the cheapest tour. Empty when
// no order visits every cluster (UnreachableClusters is not empty).
std::vector<int> NearestNeighbourTour(const ClusterGraph& g);

}  // namespace cellplan::sequencing
