#include "services/sequencing/lib/exact_dp.h"

#include <bit>
#include <cmath>
#include <limits>
#include <utility>

namespace cellplan::sequencing {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

double EstimateExactOps(const ClusterGraph& g) {
  const int k = g.m - 1;
  const double rest = g.n - g.ClusterSize(0);
  // Per subset: (nodes inside) x (nodes outside), about rest^2 / 4 on average.
  return g.ClusterSize(0) * std::ldexp(1.0, k) * (rest * rest / 4.0 + rest);
}

double EstimateExactBytes(const ClusterGraph& g) {
  const int k = g.m - 1;
  const double rest = g.n - g.ClusterSize(0);
  return std::ldexp(1.0, k) * (rest * sizeof(double) + 1) + 8.0 * g.n * g.n;
}

ExactResult SolveExactDp(const ClusterGraph& g, std::chrono::steady_clock::time_point deadline) {
  ExactResult result;
  const int k_count = g.m - 1;
  const int n0 = g.begin[1];
  const int rest = g.n - n0;
  if (k_count == 0) {  // only the root cluster: any node, cost 0
    result.status = ExactStatus::kOptimal;
    result.nodes = {0};
    return result;
  }
  const uint32_t full = k_count >= 32 ? 0xffffffffu : ((1u << k_count) - 1u);
  const size_t num_sets = static_cast<size_t>(full) + 1;
  // Non-root cluster j (1..m-1) is bit j-1.
  std::vector<uint32_t> pred(g.m, 0);
  for (int a = 1; a < g.m; ++a)
    for (int b = 1; b < g.m; ++b)
      if (g.before[a][b]) pred[b] |= 1u << (a - 1);
  // Node precedence: node v needs every cluster of wait[v] in the set before it.
  std::vector<uint32_t> wait(g.n, 0);
  for (int v = 0; v < g.n; ++v)
    for (int c : g.after[v]) wait[v] |= 1u << (c - 1);
  // Transposed costs: the inner loop reads cost(u -> v) for one v and many u contiguously.
  std::vector<double> cost_t(static_cast<size_t>(g.n) * g.n);
  for (int u = 0; u < g.n; ++u)
    for (int v = 0; v < g.n; ++v) cost_t[static_cast<size_t>(v) * g.n + u] = g.Arc(u, v);

  std::vector<double> dp(num_sets * rest);
  std::vector<uint8_t> reached(num_sets);
  std::vector<std::pair<int, int>> ranges;
  double best_cost = kInf;

  for (int r = 0; r < n0; ++r) {
    std::fill(dp.begin(), dp.end(), kInf);
    std::fill(reached.begin(), reached.end(), 0);
    for (int j = 1; j < g.m; ++j) {
      if (pred[j] != 0) continue;
      const uint32_t s = 1u << (j - 1);
      for (int v = g.begin[j]; v < g.begin[j + 1]; ++v) {
        if (wait[v] != 0) continue;
        const double c = g.Arc(r, v);
        if (c < kPenaltyThreshold) {
          dp[s * rest + (v - n0)] = c;
          reached[s] = 1;
        }
      }
    }
    double r_best = kInf;
    int r_last = -1;
    for (uint64_t s64 = 1; s64 <= full; ++s64) {
      const uint32_t s = static_cast<uint32_t>(s64);
      if (!reached[s]) continue;
      if ((++result.states & 1023) == 0 && std::chrono::steady_clock::now() > deadline) {
        result.status = ExactStatus::kTimedOut;
        return result;
      }
      const double* row = &dp[static_cast<size_t>(s) * rest];
      // Clusters of S as contiguous node ranges; unreached entries are +inf and drop out of min.
      ranges.clear();
      for (uint32_t bits = s; bits; bits &= bits - 1) {
        const int j = std::countr_zero(bits) + 1;
        if (!ranges.empty() && ranges.back().second == g.begin[j]) {
          ranges.back().second = g.begin[j + 1];  // merge adjacent clusters
        } else {
          ranges.emplace_back(g.begin[j], g.begin[j + 1]);
        }
      }
      if (s == full) {
        for (const auto& [lo, hi] : ranges) {
          for (int u = lo; u < hi; ++u) {
            const double c = g.Arc(u, r);
            if (c < kPenaltyThreshold && row[u - n0] + c < r_best) {
              r_best = row[u - n0] + c;
              r_last = u;
            }
          }
        }
        continue;
      }
      for (uint32_t free = full & ~s; free; free &= free - 1) {
        const int bit = std::countr_zero(free);
        const int j = bit + 1;
        if ((pred[j] & ~s) != 0) continue;
        const uint32_t t = s | (1u << bit);
        double* trow = &dp[static_cast<size_t>(t) * rest];
        for (int v = g.begin[j]; v < g.begin[j + 1]; ++v) {
          if ((wait[v] & ~s) != 0) continue;
          const double* ct = &cost_t[static_cast<size_t>(v) * g.n];
          double best = kInf;
          for (const auto& [lo, hi] : ranges) {
            const double* dv = row - n0;
            for (int u = lo; u < hi; ++u) {
              const double x = dv[u] + ct[u];
              best = x < best ? x : best;
            }
          }
          if (best < kPenaltyThreshold && best < trow[v - n0]) {
            trow[v - n0] = best;
            reached[t] = 1;
          }
        }
      }
    }
    if (r_last >= 0 && r_best < best_cost) {
      best_cost = r_best;
      // Walk back: dp[S][v] = min over u in S \ cluster(v) of dp[S'][u] + cost(u, v).
      std::vector<int> rev{r_last};
      uint32_t s = full;
      int v = r_last;
      while (std::popcount(s) > 1) {
        const uint32_t sp = s & ~(1u << (g.cluster_of[v] - 1));
        const double* prow = &dp[static_cast<size_t>(sp) * rest];
        double best = kInf;
        int arg = -1;
        for (uint32_t bits = sp; bits; bits &= bits - 1) {
          const int j = std::countr_zero(bits) + 1;
          for (int u = g.begin[j]; u < g.begin[j + 1]; ++u) {
            const double c = prow[u - n0] + g.Arc(u, v);
            if (c < best) {
              best = c;
              arg = u;
            }
          }
        }
        rev.push_back(arg);
        v = arg;
        s = sp;
      }
      result.nodes.assign(1, r);
      result.nodes.insert(result.nodes.end(), rev.rbegin(), rev.rend());
    }
  }
  if (result.nodes.empty()) {
    result.status = ExactStatus::kInfeasible;
  } else {
    result.status = ExactStatus::kOptimal;
    result.cost = CycleCost(g, result.nodes);
  }
  return result;
}

}  // namespace cellplan::sequencing
