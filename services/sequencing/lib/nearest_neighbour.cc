#include "services/sequencing/lib/nearest_neighbour.h"

#include <limits>

namespace cellplan::sequencing {

std::vector<int> NearestNeighbourTour(const ClusterGraph& g) {
  std::vector<int> best_tour;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int r = g.begin[0]; r < g.begin[1]; ++r) {
    std::vector<int> tour{r};
    std::vector<uint8_t> visited(g.m, 0);
    visited[0] = 1;
    int u = r;
    for (int step = 1; step < g.m; ++step) {
      double bc = std::numeric_limits<double>::infinity();
      int bv = -1;
      for (int c = 1; c < g.m; ++c) {
        if (visited[c]) continue;
        bool ready = true;
        if (g.has_precedence)
          for (int p = 1; p < g.m && ready; ++p) ready = !(g.before[p][c] && !visited[p]);
        if (!ready) continue;
        for (int v = g.begin[c]; v < g.begin[c + 1]; ++v) {
          bool waits = false;
          for (int a : g.after[v]) waits |= !visited[a];
          if (waits) continue;
          if (g.Arc(u, v) < bc) {
            bc = g.Arc(u, v);
            bv = v;
          }
        }
      }
      if (bv < 0) return {};  // no order visits every cluster (callers check beforehand)
      tour.push_back(bv);
      visited[g.cluster_of[bv]] = 1;
      u = bv;
    }
    const double cost = CycleCost(g, tour);
    if (cost < best_cost) {
      best_cost = cost;
      best_tour = tour;
    }
  }
  return best_tour;
}

}  // namespace cellplan::sequencing
