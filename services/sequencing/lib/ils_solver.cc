#include "services/sequencing/lib/ils_solver.h"

#include <algorithm>
#include <limits>
#include <random>

#include "services/sequencing/lib/layered_path.h"

namespace cellplan::sequencing {
namespace {

// A new local optimum becomes the next starting point if it is at most this much (relative) worse
// than the best; after 50 perturbations without a new best the search returns to the best.
// Chosen by measurement on 20-40 workpiece x 10 instances (0, 0.2 %, 0.5 % tried).
constexpr double kAcceptWorse = 0.003;

class Ils {
 public:
  Ils(const ClusterGraph& g, const IlsOptions& options)
      : g_(g), options_(options), rng_(options.seed * 0x9E3779B97F4A7C15ull + 12345) {}

  IlsResult Run(const std::vector<int>& initial) {
    IlsResult out;
    std::vector<int> best = initial;
    double best_cost = CycleCost(g_, best);
    LocalSearch(best, best_cost);
    std::vector<int> cur = best;
    double cur_cost = best_cost;
    uint64_t stall = 0;
    std::vector<int> cand;
    while (true) {
      if (options_.max_iterations && out.iterations >= options_.max_iterations) break;
      if (options_.stall_iterations && stall >= options_.stall_iterations) break;
      if (std::chrono::steady_clock::now() >= options_.deadline) break;
      if (g_.m <= 2) break;  // nothing to reorder
      cand = cur;
      Perturb(cand);
      double cost = CycleCost(g_, cand);
      LocalSearch(cand, cost);
      ++out.iterations;
      if (cost < best_cost - Eps(best_cost)) {
        stall = 0;
        best = cand;
        best_cost = cost;
      } else {
        ++stall;
      }
      // Accept equal or slightly worse tours as the next starting point (plateaus, escapes).
      if (cost <= cur_cost + Eps(cur_cost) || cost < best_cost * (1 + kAcceptWorse)) {
        cur.swap(cand);
        cur_cost = cost;
      }
      if (stall > 0 && stall % 50 == 0) {
        cur = best;
        cur_cost = best_cost;
      }
    }
    out.cost = CycleCost(g_, best);
    out.nodes = std::move(best);
    return out;
  }

 private:
  static double Eps(double cost) { return 1e-10 * (1.0 + cost); }
  int C(int v) const { return g_.cluster_of[v]; }
  uint64_t Rand(uint64_t n) { return rng_() % n; }

  // Don't-look bits: or-opt only tries segments touching a cluster marked dirty (moved, or next
  // to a change); 2-opt and the node re-choice are cheap enough to run over the whole tour.
  void MarkAll() { dirty_.assign(g_.m, 1); }
  void MarkAround(const std::vector<int>& t, int pos) {
    const int m = static_cast<int>(t.size());
    for (int d = -1; d <= 1; ++d) dirty_[C(t[((pos + d) % m + m) % m])] = 1;
  }

  void LocalSearch(std::vector<int>& t, double& cost) {
    std::vector<int> order, nodes;
    if (dirty_.size() != static_cast<size_t>(g_.m)) MarkAll();
    for (int round = 0; round < 10000; ++round) {
      active_.swap(dirty_);
      dirty_.assign(g_.m, 0);
      bool improved = false;
      for (int len = 1; len <= 3; ++len) improved |= OrOpt(t, cost, len);
      improved |= TwoOpt(t, cost);
      if (improved) continue;
      order.resize(t.size());
      for (size_t k = 0; k < t.size(); ++k) order[k] = C(t[k]);
      const double c = BestNodesForOrder(g_, order, &nodes);
      if (c < cost - Eps(cost)) {
        for (size_t k = 0; k < t.size(); ++k)
          if (nodes[k] != t[k]) MarkAround(nodes, static_cast<int>(k));
        t = nodes;
        cost = CycleCost(g_, t);
        continue;
      }
      break;
    }
    dirty_.assign(g_.m, 0);
  }

  // Commits `next` if it is really cheaper (guards against rounding in the deltas).
  bool Commit(std::vector<int>& t, double& cost, std::vector<int>& next) {
    // Node precedence is not kept by the moves' construction (2-opt, segment moves): check it.
    if (g_.has_node_after && !HonoursPrecedence(g_, next)) return false;
    const double c = CycleCost(g_, next);
    if (c < cost - Eps(cost)) {
      t.swap(next);
      cost = c;
      return true;
    }
    return false;
  }

  // Range of insertion slots q (insert after r[q]) in `r` that keep precedence for `members`.
  void InsertionRange(const std::vector<int>& r, const int* members, int count, int* lo,
                      int* hi) const {
    const int rs = static_cast<int>(r.size());
    *lo = 0;
    *hi = rs - 1;
    if (!g_.has_precedence) return;
    for (int q = 0; q < rs; ++q) {
      const int c = C(r[q]);
      for (int x = 0; x < count; ++x) {
        if (g_.before[c][members[x]]) *lo = std::max(*lo, q);
        if (g_.before[members[x]][c]) *hi = std::min(*hi, q - 1);
      }
    }
  }

  // Node precedence for inserting one node into `r`: pos_[c] = position of cluster c in r (-1:
  // absent), need_[c] = first position of a node of r that waits for c (r.size(): none).
  void IndexSlots(const std::vector<int>& r) {
    if (!g_.has_node_after) return;
    const int rs = static_cast<int>(r.size());
    pos_.assign(g_.m, -1);
    need_.assign(g_.m, rs);
    for (int q = 0; q < rs; ++q) {
      pos_[C(r[q])] = q;
      for (int c : g_.after[r[q]]) need_[c] = std::min(need_[c], q);
    }
  }
  // Node w may be inserted after r[q] (IndexSlots(r) first).
  bool SlotFits(int w, int q) const {
    if (!g_.has_node_after) return true;
    for (int c : g_.after[w])
      if (pos_[c] < 0 || pos_[c] > q) return false;
    return need_[C(w)] > q;
  }

  bool OrOpt(std::vector<int>& t, double& cost, int len) {
    const int m = static_cast<int>(t.size());
    bool improved = false;
    std::vector<int> r, next;
    for (int i = 1; i + len - 1 <= m - 1; ++i) {
      bool active = false;
      for (int x = 0; x < len; ++x) active |= active_[C(t[i + x])] || dirty_[C(t[i + x])];
      if (!active) continue;
      const int prev = t[i - 1], next_node = t[(i + len) % m];
      const int s0 = t[i], sl = t[i + len - 1];
      const double gain = g_.Arc(prev, s0) + g_.Arc(sl, next_node) - g_.Arc(prev, next_node);
      r.assign(t.begin(), t.begin() + i);
      r.insert(r.end(), t.begin() + i + len, t.end());
      const int rs = static_cast<int>(r.size());
      int members[3];
      for (int x = 0; x < len; ++x) members[x] = C(t[i + x]);
      int lo, hi;
      InsertionRange(r, members, len, &lo, &hi);
      if (len == 1) IndexSlots(r);
      double best = -Eps(cost);
      int best_q = -1, best_w = -1;
      for (int q = lo; q <= hi; ++q) {
        const int x = r[q], y = r[(q + 1) % rs];
        const double base = g_.Arc(x, y) + gain;
        if (len == 1) {
          // Best node of the moved cluster between x and y (at the same place only a different
          // node can help, and the current one gives exactly 0).
          const double* out_x = g_.Out(x);
          const double* in_y = g_.In(y);
          for (int w = g_.begin[members[0]]; w < g_.begin[members[0] + 1]; ++w) {
            if (!SlotFits(w, q)) continue;
            const double d = out_x[w] + in_y[w] - base;
            if (d < best) best = d, best_q = q, best_w = w;
          }
        } else {
          if (q == i - 1) continue;
          const double d = g_.Arc(x, s0) + g_.Arc(sl, y) - base;
          if (d < best) best = d, best_q = q;
        }
      }
      if (best_q < 0) continue;
      next.assign(r.begin(), r.begin() + best_q + 1);
      if (len == 1) {
        next.push_back(best_w);
      } else {
        next.insert(next.end(), t.begin() + i, t.begin() + i + len);
      }
      next.insert(next.end(), r.begin() + best_q + 1, r.end());
      if (Commit(t, cost, next)) {
        improved = true;
        MarkAround(t, i - 1 < static_cast<int>(t.size()) ? i - 1 : 0);
        MarkAround(t, i < static_cast<int>(t.size()) ? i : 0);
        MarkAround(t, best_q + 1 < static_cast<int>(t.size()) ? best_q + 1 : 0);
        MarkAround(t, std::min(best_q + len, static_cast<int>(t.size()) - 1));
      }
    }
    return improved;
  }

  // Best asymmetric segment reversal; reversal costs come from prefix sums in both directions.
  bool TwoOpt(std::vector<int>& t, double& cost) {
    const int m = static_cast<int>(t.size());
    if (m < 3) return false;
    fwd_.assign(m, 0);
    rev_.assign(m, 0);
    for (int k = 0; k + 1 < m; ++k) {
      fwd_[k + 1] = fwd_[k] + g_.Arc(t[k], t[k + 1]);
      rev_[k + 1] = rev_[k] + g_.Arc(t[k + 1], t[k]);
    }
    double best = -Eps(cost);
    int bi = -1, bj = -1;
    // Only reversals with an end next to a recent change (don't-look bits); the first call of a
    // local search has every cluster marked.
    auto marked = [&](int pos) { return active_[C(t[pos])] || dirty_[C(t[pos])]; };
    for (int i = 1; i + 1 <= m - 1; ++i) {
      const int a = t[i - 1];
      const bool mi = marked(i) || marked(i - 1);
      for (int j = i + 1; j <= m - 1; ++j) {
        if (g_.has_precedence) {
          bool clash = false;
          const int cj = C(t[j]);
          for (int k = i; k < j && !clash; ++k) clash = g_.before[C(t[k])][cj];
          if (clash) break;  // every longer segment contains the same pair
        }
        if (!mi && !marked(j) && !marked((j + 1) % m)) continue;
        const int b = t[(j + 1) % m];
        const double d = g_.Arc(a, t[j]) + (rev_[j] - rev_[i]) + g_.Arc(t[i], b) -
                         g_.Arc(a, t[i]) - (fwd_[j] - fwd_[i]) - g_.Arc(t[j], b);
        if (d < best) best = d, bi = i, bj = j;
      }
    }
    if (bi < 0) return false;
    std::vector<int> next = t;
    std::reverse(next.begin() + bi, next.begin() + bj + 1);
    if (!Commit(t, cost, next)) return false;
    MarkAround(t, bi);
    MarkAround(t, bj);
    return true;
  }

  void Perturb(std::vector<int>& t) {
    const int m = static_cast<int>(t.size());
    if (!g_.has_precedence && !g_.has_node_after && m - 1 >= 8 && Rand(2) == 0) {
      // Double bridge on positions 1..m-1: A B C D -> A C B D.
      int cut[3];
      for (int& c : cut) c = 1 + static_cast<int>(Rand(m - 1));
      std::sort(cut, cut + 3);
      if (cut[0] < cut[1] && cut[1] < cut[2]) {
        std::vector<int> next(t.begin(), t.begin() + cut[0]);
        next.insert(next.end(), t.begin() + cut[1], t.begin() + cut[2]);
        next.insert(next.end(), t.begin() + cut[0], t.begin() + cut[1]);
        next.insert(next.end(), t.begin() + cut[2], t.end());
        t.swap(next);
        dirty_.assign(g_.m, 0);
        for (int c : cut) MarkAround(t, c);
        for (int c : cut) MarkAround(t, c - 1);
        MarkAround(t, cut[0] + cut[2] - cut[1]);
        return;
      }
    }
    // Ruin and recreate.
    const int max_k = std::max(2, std::min(m - 1, 3 + (m - 1) / 8));
    const int k = 1 + static_cast<int>(Rand(max_k));
    dirty_.assign(g_.m, 0);
    const std::vector<int> before = g_.has_node_after ? t : std::vector<int>{};
    std::vector<int> removed;
    for (int x = 0; x < k && t.size() > 1; ++x) {
      const size_t pos = 1 + Rand(t.size() - 1);
      removed.push_back(C(t[pos]));
      dirty_[C(t[pos - 1])] = 1;
      dirty_[C(t[(pos + 1) % t.size()])] = 1;
      t.erase(t.begin() + pos);
    }
    for (int c : removed) {
      int lo, hi;
      InsertionRange(t, &c, 1, &lo, &hi);
      IndexSlots(t);
      const int rs = static_cast<int>(t.size());
      double best = std::numeric_limits<double>::infinity();
      int best_q = -1, best_w = g_.begin[c];
      for (int q = lo; q <= hi; ++q) {
        const int x = t[q], y = t[(q + 1) % rs];
        const double* out_x = g_.Out(x);
        const double* in_y = g_.In(y);
        for (int w = g_.begin[c]; w < g_.begin[c + 1]; ++w) {
          if (!SlotFits(w, q)) continue;
          const double d = out_x[w] + in_y[w] - out_x[y];
          if (d < best) best = d, best_q = q, best_w = w;
        }
      }
      if (best_q < 0 && !g_.has_node_after) best_q = lo;
      if (best_q < 0) {
        // Node precedence left no place (a removed cluster waits for one not yet put back):
        // give up this perturbation.
        t = before;
        MarkAll();
        return;
      }
      t.insert(t.begin() + best_q + 1, best_w);
      MarkAround(t, best_q + 1);
    }
  }

  const ClusterGraph& g_;
  IlsOptions options_;
  std::mt19937_64 rng_;
  std::vector<double> fwd_, rev_;
  std::vector<uint8_t> dirty_, active_;  // per cluster
  std::vector<int> pos_, need_;          // per cluster, see IndexSlots
};

}  // namespace

IlsResult SolveIls(const ClusterGraph& g, const std::vector<int>& initial,
                   const IlsOptions& options) {
  Ils ils(g, options);
  return ils.Run(initial);
}

}  // namespace cellplan::sequencing
