#include "services/sequencing/lib/lower_bound.h"

#include <algorithm>
#include <limits>
#include <span>
#include <vector>

#include "common/motion/motion_time.h"
#include "common/status/status.h"

namespace cellplan::sequencing {

namespace {

constexpr double kInf = 1e15;  // an assignment never chosen while a finite one exists

// The cheapest assignment of a square cost matrix (rows to columns), Hungarian method with
// potentials (O(n^3)).
double MinAssignment(const std::vector<std::vector<double>>& a) {
  const int n = static_cast<int>(a.size());
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, std::numeric_limits<double>::infinity());
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = std::numeric_limits<double>::infinity();
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = a[i0 - 1][j - 1] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  double total = 0;
  for (int j = 1; j <= n; ++j) total += a[p[j] - 1][j - 1];
  return total;
}

}  // namespace

double AssignmentLowerBound(const SequencingProblem& p) {
  ValidateSequencingProblem(p);
  if (!p.arc_costs.empty())
    ThrowInvalidArgument("arc_costs", "the assignment bound is over straight move times only");
  const auto move = [&](const Config& a, const Config& b) {
    return motion::MoveTime(std::span<const double>(a), std::span<const double>(b),
                            std::span<const double>(p.v_max), std::span<const double>(p.a_max));
  };
  const int n = static_cast<int>(p.workpieces.size());
  // enter[j][g]: the cheapest carry from grasp g of j to any of its put-downs.
  std::vector<std::vector<double>> carry(n);
  for (int j = 0; j < n; ++j) {
    const SeqWorkpiece& w = p.workpieces[j];
    for (const Config& g : w.grasp) {
      double best = kInf;
      for (const Config& q : w.putaway) best = std::min(best, move(g, q));
      carry[j].push_back(best);
    }
  }
  // Into j from a set of configurations (the start, or i's put-downs).
  const auto enter = [&](const std::vector<Config>& from, int j) {
    double best = kInf;
    const SeqWorkpiece& w = p.workpieces[j];
    for (const Config& q : from)
      for (size_t g = 0; g < w.grasp.size(); ++g) best = std::min(best, move(q, w.grasp[g]) + carry[j][g]);
    return best;
  };
  // Rows: the start (0), workpieces (1..n) as predecessors; columns: workpieces (0..n-1) and the
  // end (n) as successors. Square: n + 1.
  const int m = n + 1;
  std::vector<std::vector<double>> c(m, std::vector<double>(m, kInf));
  for (int j = 0; j < n; ++j) c[0][j] = enter({p.start}, j);
  c[0][n] = n == 0 ? move(p.start, p.end) : kInf;
  for (int i = 0; i < n; ++i) {
    const std::vector<Config>& puts = p.workpieces[i].putaway;
    for (int j = 0; j < n; ++j)
      if (j != i) c[i + 1][j] = enter(puts, j);
    double best = kInf;
    for (const Config& q : puts) best = std::min(best, move(q, p.end));
    c[i + 1][n] = best;
  }
  return MinAssignment(c) + n * (p.grasp_dwell_s + p.putaway_dwell_s);
}

}  // namespace cellplan::sequencing
