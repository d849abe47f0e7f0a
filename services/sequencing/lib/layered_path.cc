#include "services/sequencing/lib/layered_path.h"

#include <limits>

namespace cellplan::sequencing {

double BestNodesForOrder(const ClusterGraph& g, const std::vector<int>& order,
                         std::vector<int>* nodes) {
  const int m = static_cast<int>(order.size());
  nodes->assign(m, -1);
  if (m == 1) {
    (*nodes)[0] = g.begin[order[0]];
    return 0;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // dist[v] for the nodes of the current layer; parent pointers per layer for the walk back.
  std::vector<double> dist(g.n, kInf);
  std::vector<int> parent(g.n, -1);
  // Node precedence: node v at position k only when its `after` clusters come earlier.
  std::vector<int> pos;
  if (g.has_node_after) {
    pos.assign(g.m, m);
    for (int k = 0; k < m; ++k) pos[order[k]] = k;
  }
  const auto usable = [&](int v, int k) {
    for (int c : g.after[v])
      if (pos[c] >= k) return false;
    return true;
  };
  double best = kInf;
  for (int r = g.begin[order[0]]; r < g.begin[order[0] + 1]; ++r) {
    int prev_lo = r, prev_hi = r + 1;
    dist[r] = 0;
    for (int k = 1; k < m; ++k) {
      const int c = order[k];
      for (int v = g.begin[c]; v < g.begin[c + 1]; ++v) {
        double dv = kInf;
        int pv = -1;
        if (g.has_node_after && !usable(v, k)) {
          dist[v] = kInf;
          parent[v] = -1;
          continue;
        }
        for (int u = prev_lo; u < prev_hi; ++u) {
          const double d = dist[u] + g.Arc(u, v);
          if (d < dv) {
            dv = d;
            pv = u;
          }
        }
        dist[v] = dv;
        parent[v] = pv;
      }
      prev_lo = g.begin[c];
      prev_hi = g.begin[c + 1];
    }
    double close = kInf;
    int last = -1;
    for (int u = prev_lo; u < prev_hi; ++u) {
      const double d = dist[u] + g.Arc(u, r);
      if (d < close) {
        close = d;
        last = u;
      }
    }
    if (close < best) {
      best = close;
      int v = last;
      for (int k = m - 1; k >= 1; --k) {
        (*nodes)[k] = v;
        v = parent[v];
      }
      (*nodes)[0] = r;
    }
  }
  return best;
}

}  // namespace cellplan::sequencing
