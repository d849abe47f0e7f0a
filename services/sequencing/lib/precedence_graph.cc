#include "services/sequencing/lib/precedence_graph.h"

#include <algorithm>

namespace cellplan::sequencing {

std::vector<int> FindPrecedenceCycle(int num_items,
                                     const std::vector<std::pair<int, int>>& before) {
  std::vector<std::vector<int>> succ(num_items);
  for (const auto& [a, b] : before) succ[a].push_back(b);
  // Iterative DFS with colours; on a back edge, walk the parent chain to extract the cycle.
  std::vector<int> colour(num_items, 0), parent(num_items, -1), next_child(num_items, 0);
  for (int root = 0; root < num_items; ++root) {
    if (colour[root] != 0) continue;
    std::vector<int> stack{root};
    colour[root] = 1;
    while (!stack.empty()) {
      const int u = stack.back();
      if (next_child[u] < static_cast<int>(succ[u].size())) {
        const int v = succ[u][next_child[u]++];
        if (colour[v] == 0) {
          colour[v] = 1;
          parent[v] = u;
          stack.push_back(v);
        } else if (colour[v] == 1) {
          std::vector<int> cycle{u};
          for (int w = u; w != v;) {
            w = parent[w];
            cycle.push_back(w);
          }
          std::reverse(cycle.begin(), cycle.end());  // v ... u, then u -> v closes it
          return cycle;
        }
      } else {
        colour[u] = 2;
        stack.pop_back();
      }
    }
  }
  return {};
}

std::vector<std::vector<uint8_t>> PrecedenceClosure(
    int num_items, const std::vector<std::pair<int, int>>& before) {
  std::vector<std::vector<uint8_t>> closure(num_items, std::vector<uint8_t>(num_items, 0));
  for (const auto& [a, b] : before) closure[a][b] = 1;
  for (int k = 0; k < num_items; ++k)
    for (int i = 0; i < num_items; ++i)
      if (closure[i][k])
        for (int j = 0; j < num_items; ++j)
          if (closure[k][j]) closure[i][j] = 1;
  return closure;
}

}  // namespace cellplan::sequencing
