#include "services/sequencing/lib/gtsp_problem.h"

#include <cmath>
#include <string>

#include "common/status/status.h"
#include "services/sequencing/lib/precedence_graph.h"

namespace cellplan::sequencing {
namespace {

void CheckCost(double c, const std::string& field) {
  if (std::isnan(c)) ThrowInvalidArgument(field, "cost is NaN");
  if (c < 0) ThrowInvalidArgument(field, "cost is negative (" + std::to_string(c) + ")");
}

}  // namespace

void ValidateGtspProblem(const GtspProblem& p) {
  const int n = p.num_nodes;
  if (n <= 0) ThrowInvalidArgument("num_nodes", "must be positive");
  if (p.clusters.empty()) ThrowInvalidArgument("clusters", "no clusters");
  if (p.cost.size() != static_cast<size_t>(n) * n) {
    ThrowInvalidArgument("cost", "has " + std::to_string(p.cost.size()) + " entries, expected " +
                                     std::to_string(static_cast<size_t>(n) * n));
  }
  std::vector<int> owner(n, -1);
  for (size_t k = 0; k < p.clusters.size(); ++k) {
    const std::string field = "clusters[" + std::to_string(k) + "]";
    if (p.clusters[k].empty()) ThrowInvalidArgument(field, "cluster is empty");
    for (int v : p.clusters[k]) {
      if (v < 0 || v >= n) ThrowInvalidArgument(field, "node " + std::to_string(v) + " out of range");
      if (owner[v] != -1) {
        ThrowInvalidArgument(field, "node " + std::to_string(v) + " is also in clusters[" +
                                        std::to_string(owner[v]) + "]");
      }
      owner[v] = static_cast<int>(k);
    }
  }
  for (int v = 0; v < n; ++v) {
    if (owner[v] == -1) ThrowInvalidArgument("clusters", "node " + std::to_string(v) + " is in no cluster");
  }
  for (int u = 0; u < n; ++u) {
    for (int v = 0; v < n; ++v) {
      const double c = p.Cost(u, v);
      if (std::isnan(c) || c < 0) {
        CheckCost(c, "cost[" + std::to_string(u) + "][" + std::to_string(v) + "]");
      }
    }
  }
  if (p.kind == TourKind::kPath) {
    if (p.start_cost.size() != static_cast<size_t>(n)) ThrowInvalidArgument("start_cost", "needs one entry per node");
    if (p.end_cost.size() != static_cast<size_t>(n)) ThrowInvalidArgument("end_cost", "needs one entry per node");
    for (int v = 0; v < n; ++v) {
      CheckCost(p.start_cost[v], "start_cost[" + std::to_string(v) + "]");
      CheckCost(p.end_cost[v], "end_cost[" + std::to_string(v) + "]");
    }
  } else if (!p.precedence.empty()) {
    ThrowInvalidArgument("precedence", "only a path tour can have precedence");
  }
  const int m = static_cast<int>(p.clusters.size());
  if (!p.node_after.empty()) {
    if (p.kind != TourKind::kPath) ThrowInvalidArgument("node_after", "only a path tour can have node precedence");
    if (p.node_after.size() != static_cast<size_t>(n)) ThrowInvalidArgument("node_after", "needs one entry per node or none");
    for (int v = 0; v < n; ++v) {
      for (int c : p.node_after[v]) {
        const std::string field = "node_after[" + std::to_string(v) + "]";
        if (c < 0 || c >= m) ThrowInvalidArgument(field, "cluster " + std::to_string(c) + " out of range");
        if (c == owner[v]) ThrowInvalidArgument(field, "names the node's own cluster " + std::to_string(c));
      }
    }
  }
  for (size_t i = 0; i < p.precedence.size(); ++i) {
    const auto [a, b] = p.precedence[i];
    if (a < 0 || a >= m || b < 0 || b >= m) {
      ThrowInvalidArgument("precedence[" + std::to_string(i) + "]", "cluster out of range");
    }
  }
  const std::vector<int> cycle = FindPrecedenceCycle(m, p.precedence);
  if (!cycle.empty()) {
    std::string text;
    for (int c : cycle) text += std::to_string(c) + " -> ";
    ThrowInvalidArgument("precedence", "cycle " + text + std::to_string(cycle.front()));
  }
}

std::vector<int> UnreachableClusters(const GtspProblem& p) {
  // Fixpoint: a cluster joins once its predecessors have and one of its nodes waits only for
  // clusters that have. Joining only adds options, so the fixpoint is every cluster some order
  // reaches.
  const int m = static_cast<int>(p.clusters.size());
  std::vector<std::vector<int>> preds(m);
  for (const auto& [a, b] : p.precedence) preds[b].push_back(a);
  std::vector<uint8_t> in(m, 0);
  const auto all_in = [&](const std::vector<int>& list) {
    for (int c : list)
      if (!in[c]) return false;
    return true;
  };
  for (bool grew = true; grew;) {
    grew = false;
    for (int c = 0; c < m; ++c) {
      if (in[c] || !all_in(preds[c])) continue;
      bool ready = p.node_after.empty();
      for (size_t k = 0; k < p.clusters[c].size() && !ready; ++k) ready = all_in(p.node_after[p.clusters[c][k]]);
      if (ready) in[c] = 1, grew = true;
    }
  }
  std::vector<int> out;
  for (int c = 0; c < m; ++c)
    if (!in[c]) out.push_back(c);
  return out;
}

double TourCost(const GtspProblem& p, const std::vector<int>& nodes) {
  if (nodes.empty()) return 0;
  double total = 0;
  for (size_t k = 0; k + 1 < nodes.size(); ++k) total += p.Cost(nodes[k], nodes[k + 1]);
  if (p.kind == TourKind::kCycle) {
    total += p.Cost(nodes.back(), nodes.front());
  } else {
    total += p.start_cost[nodes.front()] + p.end_cost[nodes.back()];
  }
  return total;
}

}  // namespace cellplan::sequencing
