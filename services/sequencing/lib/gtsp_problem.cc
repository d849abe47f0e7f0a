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
