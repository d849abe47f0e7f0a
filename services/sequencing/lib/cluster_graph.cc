#include "services/sequencing/lib/cluster_graph.h"

#include <algorithm>

#include "services/sequencing/lib/precedence_graph.h"

namespace cellplan::sequencing {
namespace {

double Finite(double c) { return c >= kPenaltyThreshold ? kPenalty : c; }

}  // namespace

ClusterGraph BuildClusterGraph(const GtspProblem& p) {
  ClusterGraph g;
  const int pm = static_cast<int>(p.clusters.size());
  std::vector<int> cluster_order;  // core cluster -> problem cluster (-1 = depot)
  if (p.kind == TourKind::kPath) {
    g.has_depot = true;
    cluster_order.push_back(-1);
    for (int k = 0; k < pm; ++k) cluster_order.push_back(k);
  } else {
    // The smallest cluster as root: the layered shortest path then runs once per root node.
    int root = 0;
    for (int k = 1; k < pm; ++k)
      if (p.clusters[k].size() < p.clusters[root].size()) root = k;
    cluster_order.push_back(root);
    for (int k = 0; k < pm; ++k)
      if (k != root) cluster_order.push_back(k);
  }
  g.m = static_cast<int>(cluster_order.size());
  g.begin.push_back(0);
  for (int pc : cluster_order) {
    if (pc < 0) {
      g.to_problem_node.push_back(-1);
    } else {
      for (int v : p.clusters[pc]) g.to_problem_node.push_back(v);
    }
    g.begin.push_back(static_cast<int>(g.to_problem_node.size()));
  }
  g.n = static_cast<int>(g.to_problem_node.size());
  g.cluster_of.resize(g.n);
  for (int k = 0; k < g.m; ++k)
    for (int v = g.begin[k]; v < g.begin[k + 1]; ++v) g.cluster_of[v] = k;
  g.cost.assign(static_cast<size_t>(g.n) * g.n, kPenalty);
  for (int u = 0; u < g.n; ++u) {
    const int pu = g.to_problem_node[u];
    for (int v = 0; v < g.n; ++v) {
      const int pv = g.to_problem_node[v];
      if (g.cluster_of[u] == g.cluster_of[v]) continue;
      double c;
      if (pu < 0) {
        c = p.start_cost[pv];
      } else if (pv < 0) {
        c = p.end_cost[pu];
      } else {
        c = p.Cost(pu, pv);
      }
      g.cost[static_cast<size_t>(u) * g.n + v] = Finite(c);
    }
  }
  g.cost_t.resize(g.cost.size());
  for (int u = 0; u < g.n; ++u)
    for (int v = 0; v < g.n; ++v) g.cost_t[static_cast<size_t>(v) * g.n + u] = g.Arc(u, v);
  if (p.kind == TourKind::kPath && !p.precedence.empty()) {
    g.has_precedence = true;
    std::vector<std::pair<int, int>> pairs;
    for (auto [a, b] : p.precedence) pairs.emplace_back(a + 1, b + 1);
    g.before = PrecedenceClosure(g.m, pairs);
  } else {
    g.before.assign(g.m, std::vector<uint8_t>(g.m, 0));
  }
  g.after.assign(g.n, {});
  if (p.kind == TourKind::kPath && !p.node_after.empty()) {
    for (int v = 0; v < g.n; ++v) {
      if (g.to_problem_node[v] < 0) continue;
      for (int c : p.node_after[g.to_problem_node[v]]) g.after[v].push_back(c + 1);  // depot is 0
      g.has_node_after |= !g.after[v].empty();
    }
  }
  return g;
}

double CycleCost(const ClusterGraph& g, const std::vector<int>& nodes) {
  if (nodes.size() < 2) return 0;
  double total = 0;
  for (size_t k = 0; k + 1 < nodes.size(); ++k) total += g.Arc(nodes[k], nodes[k + 1]);
  return total + g.Arc(nodes.back(), nodes.front());
}

std::vector<int> ToProblemTour(const ClusterGraph& g, const std::vector<int>& nodes) {
  std::vector<int> out;
  for (int v : nodes)
    if (g.to_problem_node[v] >= 0) out.push_back(g.to_problem_node[v]);
  return out;
}

bool HonoursPrecedence(const ClusterGraph& g, const std::vector<int>& nodes) {
  if (g.has_precedence) {
    for (size_t i = 0; i < nodes.size(); ++i)
      for (size_t j = i + 1; j < nodes.size(); ++j)
        if (g.before[g.cluster_of[nodes[j]]][g.cluster_of[nodes[i]]]) return false;
  }
  if (g.has_node_after) {
    std::vector<uint8_t> seen(g.m, 0);
    for (int v : nodes) {
      for (int c : g.after[v])
        if (!seen[c]) return false;
      seen[g.cluster_of[v]] = 1;
    }
  }
  return true;
}

}  // namespace cellplan::sequencing
