#pragma once
// Brute-force reference for small sequencing instances: every order that honours precedence times
// every grasp and put-down choice, scored by EvaluateSequence (independent of the solvers).
#include <algorithm>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "services/sequencing/lib/gtsp_problem.h"
#include "services/sequencing/lib/sequencing_solver.h"

namespace cellplan::sequencing::testing {

inline bool OrderHonoursPrecedence(const SequencingProblem& p, const std::vector<int>& order) {
  std::unordered_map<std::string, int> pos;
  for (size_t k = 0; k < order.size(); ++k) pos[p.workpieces[order[k]].id] = static_cast<int>(k);
  for (const auto& [a, b] : p.precedence)
    if (pos[a] > pos[b]) return false;
  return true;
}

// Returns kNoArc when no plan is feasible.
inline double BruteForceOptimum(const SequencingProblem& p) {
  const int n = static_cast<int>(p.workpieces.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  double best = kNoArc;
  do {
    if (!OrderHonoursPrecedence(p, order)) continue;
    std::vector<int> g(n, 0), q(n, 0);
    // Odometer over all (grasp, put-down) choices along this order.
    while (true) {
      best = std::min(best, EvaluateSequence(p, order, g, q));
      int k = 0;
      for (; k < 2 * n; ++k) {
        std::vector<int>& digits = k % 2 == 0 ? g : q;
        const int slot = k / 2;
        const int size = static_cast<int>(k % 2 == 0 ? p.workpieces[order[slot]].grasp.size()
                                                     : p.workpieces[order[slot]].putaway.size());
        if (++digits[slot] < size) break;
        digits[slot] = 0;
      }
      if (k == 2 * n) break;
    }
  } while (std::next_permutation(order.begin(), order.end()));
  return best;
}

}  // namespace cellplan::sequencing::testing
