#include "services/sequencing/lib/sequencing_solver.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "common/motion/motion_time.h"
#include "common/status/status.h"
#include "services/sequencing/lib/gtsp_problem.h"
#include "services/sequencing/lib/gtsp_solver.h"

namespace cellplan::sequencing {
namespace {

using Clock = std::chrono::steady_clock;
using K = SeqNodeRef::Kind;

// Forbidden moves, indexed densely.
struct ForbiddenSets {
  std::vector<std::vector<uint8_t>> start_grasp;    // [j][g]
  std::vector<std::vector<uint8_t>> grasp_put;      // [j][g * P_j + p]
  std::vector<std::vector<uint8_t>> put_end;        // [i][p]
  // put(i,p) -> grasp(j,g): keyed by ((i,p) node, (j,g) global grasp id)
  std::vector<std::vector<uint8_t>> put_grasp;      // [put node][global grasp]
  bool start_end = false;
};

struct Reduction {
  GtspProblem gtsp;
  std::vector<int> node_wp, node_put;     // GTSP node -> (workpiece, put-down index)
  std::vector<uint16_t> arc_grasp;        // n*n: best grasp of the arc's target workpiece
  std::vector<uint16_t> start_grasp;      // n: best grasp from the start
  double dwell_total = 0;
};

double Move(const SequencingProblem& p, const Config& a, const Config& b) {
  return motion::MoveTime(a, b, p.v_max, p.a_max);
}

// MoveTime for the cost matrix. When every joint has the same limits (the UR5 case) the slowest
// joint is the one that moves farthest, so one JointMoveTime per move suffices.
class MoveTimer {
 public:
  explicit MoveTimer(const SequencingProblem& p) : p_(p) {
    uniform_ = true;
    for (size_t j = 1; j < p.v_max.size(); ++j)
      uniform_ &= p.v_max[j] == p.v_max[0] && p.a_max[j] == p.a_max[0];
  }
  double operator()(const Config& a, const Config& b) const {
    if (!uniform_) return Move(p_, a, b);
    double d = 0;
    for (size_t j = 0; j < a.size(); ++j) d = std::max(d, std::abs(b[j] - a[j]));
    return motion::JointMoveTime(d, p_.v_max[0], p_.a_max[0]);
  }

 private:
  const SequencingProblem& p_;
  bool uniform_ = false;
};

// The caller's move times (SequencingProblem::arc_costs), looked up by the move's two nodes.
class ArcCosts {
 public:
  explicit ArcCosts(const SequencingProblem& p) {
    if (p.arc_costs.empty()) return;
    std::unordered_map<std::string, int> index;
    for (size_t i = 0; i < p.workpieces.size(); ++i) index[p.workpieces[i].id] = static_cast<int>(i);
    for (const SeqArcCost& c : p.arc_costs) {
      const int wf = c.from.kind == K::kGrasp || c.from.kind == K::kPutaway ? index.at(c.from.workpiece) : -1;
      const int wt = c.to.kind == K::kGrasp || c.to.kind == K::kPutaway ? index.at(c.to.workpiece) : -1;
      map_[Key(c.from.kind, wf, c.from.candidate, c.to.kind, wt, c.to.candidate)] = c.time_s;
    }
  }
  bool empty() const { return map_.empty(); }
  // The caller's time for the move, or `fallback`.
  double Or(double fallback, K fk, int fw, int fc, K tk, int tw, int tc) const {
    if (map_.empty()) return fallback;
    const auto it = map_.find(Key(fk, fw, fc, tk, tw, tc));
    return it == map_.end() ? fallback : it->second;
  }

 private:
  using Move6 = std::array<int, 6>;  // from kind, workpiece, candidate; to kind, workpiece, candidate
  struct Hash {
    size_t operator()(const Move6& m) const {
      uint64_t h = 1469598103934665603ull;
      for (int v : m) h = (h ^ static_cast<uint32_t>(v)) * 1099511628211ull;
      return static_cast<size_t>(h);
    }
  };
  // START and END have no workpiece or candidate.
  static Move6 Key(K fk, int fw, int fc, K tk, int tw, int tc) {
    const bool fe = fk == K::kStart || fk == K::kEnd, te = tk == K::kStart || tk == K::kEnd;
    return {static_cast<int>(fk), fe ? -1 : fw, fe ? 0 : fc, static_cast<int>(tk), te ? -1 : tw, te ? 0 : tc};
  }
  std::unordered_map<Move6, double, Hash> map_;
};

ForbiddenSets BuildForbidden(const SequencingProblem& p, const std::vector<int>& put_offset,
                             const std::vector<int>& grasp_offset, int n_put, int n_grasp) {
  ForbiddenSets f;
  const size_t nw = p.workpieces.size();
  f.start_grasp.resize(nw);
  f.grasp_put.resize(nw);
  f.put_end.resize(nw);
  for (size_t j = 0; j < nw; ++j) {
    const auto& w = p.workpieces[j];
    f.start_grasp[j].assign(w.grasp.size(), 0);
    f.grasp_put[j].assign(w.grasp.size() * w.putaway.size(), 0);
    f.put_end[j].assign(w.putaway.size(), 0);
  }
  if (p.forbidden.empty()) return f;
  std::unordered_map<std::string, int> index;
  for (size_t i = 0; i < nw; ++i) index[p.workpieces[i].id] = static_cast<int>(i);
  for (const SeqForbiddenArc& arc : p.forbidden) {
    const int wf = arc.from.kind == K::kGrasp || arc.from.kind == K::kPutaway ? index[arc.from.workpiece] : -1;
    const int wt = arc.to.kind == K::kGrasp || arc.to.kind == K::kPutaway ? index[arc.to.workpiece] : -1;
    const int cf = arc.from.candidate, ct = arc.to.candidate;
    if (arc.from.kind == K::kStart && arc.to.kind == K::kEnd) {
      f.start_end = true;
    } else if (arc.from.kind == K::kStart) {
      f.start_grasp[wt][ct] = 1;
    } else if (arc.from.kind == K::kGrasp) {
      f.grasp_put[wt][cf * p.workpieces[wt].putaway.size() + ct] = 1;
    } else if (arc.to.kind == K::kEnd) {
      f.put_end[wf][cf] = 1;
    } else {
      if (f.put_grasp.empty()) f.put_grasp.assign(n_put, std::vector<uint8_t>(n_grasp, 0));
      f.put_grasp[put_offset[wf] + cf][grasp_offset[wt] + ct] = 1;
    }
  }
  return f;
}

// The distinct grasp_after lists of one workpiece as sorted workpiece indices, and per list the
// grasps usable once it is done (a grasp whose own list is a subset). No lists: one empty list
// that allows every grasp.
struct AfterSets {
  std::vector<std::vector<int>> lists;
  std::vector<std::vector<uint8_t>> allows;  // [list][grasp]
};

std::vector<AfterSets> BuildAfterSets(const SequencingProblem& p) {
  std::unordered_map<std::string, int> index;
  for (size_t i = 0; i < p.workpieces.size(); ++i) index[p.workpieces[i].id] = static_cast<int>(i);
  std::vector<AfterSets> out(p.workpieces.size());
  for (size_t i = 0; i < p.workpieces.size(); ++i) {
    const SeqWorkpiece& w = p.workpieces[i];
    AfterSets& a = out[i];
    if (w.grasp_after.empty()) {
      a.lists.emplace_back();
      a.allows.emplace_back(w.grasp.size(), 1);
      continue;
    }
    std::vector<std::vector<int>> own(w.grasp.size());
    for (size_t g = 0; g < w.grasp.size(); ++g) {
      for (const std::string& id : w.grasp_after[g]) own[g].push_back(index.at(id));
      std::sort(own[g].begin(), own[g].end());
      own[g].erase(std::unique(own[g].begin(), own[g].end()), own[g].end());
      if (std::find(a.lists.begin(), a.lists.end(), own[g]) == a.lists.end()) a.lists.push_back(own[g]);
    }
    for (const auto& list : a.lists) {
      a.allows.emplace_back(w.grasp.size(), 0);
      for (size_t g = 0; g < w.grasp.size(); ++g)
        a.allows.back()[g] = std::includes(list.begin(), list.end(), own[g].begin(), own[g].end());
    }
  }
  return out;
}

// Bytes Reduce allocates: the n x n cost and best-grasp matrices, the carry tables, the dense
// forbidden put-down -> grasp table when any such arc is forbidden, and the per-node vectors.
uint64_t EstimateReduceBytes(const SequencingProblem& p, const std::vector<AfterSets>& sets) {
  using limits::SatAdd;
  using limits::SatMul;
  uint64_t n = 0, puts = 0, ng = 0, carry = 0;
  for (size_t i = 0; i < p.workpieces.size(); ++i) {
    const auto& w = p.workpieces[i];
    n += w.putaway.size() * sets[i].lists.size();
    puts += w.putaway.size();
    ng += w.grasp.size();
    carry = SatAdd(carry, SatMul(w.grasp.size(), w.putaway.size()));
  }
  uint64_t bytes = SatMul(SatMul(n, n), sizeof(double) + sizeof(uint16_t));
  bytes = SatAdd(bytes, SatMul(carry, sizeof(double) + 1));
  bytes = SatAdd(bytes, SatMul(n, 4 * sizeof(double)));
  for (const auto& arc : p.forbidden) {
    if (arc.from.kind == K::kPutaway && arc.to.kind == K::kGrasp) {
      bytes = SatAdd(bytes, SatMul(puts, ng));
      break;
    }
  }
  return bytes;
}

// GTSP nodes: per workpiece i, one per (grasp_after list s, put-down b), at
// node_offset[i] + s * P_i + b. A node waits for its list's workpieces (node_after) and reaches
// its put-down through the best grasp that list allows.
Reduction Reduce(const SequencingProblem& p, const std::vector<AfterSets>& sets,
                 Clock::time_point deadline) {
  Reduction r;
  const int nw = static_cast<int>(p.workpieces.size());
  std::vector<int> put_offset(nw + 1, 0), grasp_offset(nw + 1, 0), node_offset(nw + 1, 0);
  bool any_after = false;
  for (int i = 0; i < nw; ++i) {
    const int np = static_cast<int>(p.workpieces[i].putaway.size());
    put_offset[i + 1] = put_offset[i] + np;
    grasp_offset[i + 1] = grasp_offset[i] + static_cast<int>(p.workpieces[i].grasp.size());
    node_offset[i + 1] = node_offset[i] + np * static_cast<int>(sets[i].lists.size());
    any_after |= !p.workpieces[i].grasp_after.empty();
  }
  const int n = node_offset[nw], n_put = put_offset[nw], ng = grasp_offset[nw];
  const ForbiddenSets forb = BuildForbidden(p, put_offset, grasp_offset, n_put, ng);
  const MoveTimer move(p);
  const ArcCosts given(p);
  GtspProblem& g = r.gtsp;
  g.kind = TourKind::kPath;
  g.num_nodes = n;
  g.clusters.resize(nw);
  r.node_wp.resize(n);
  r.node_put.resize(n);
  if (any_after) g.node_after.resize(n);
  for (int i = 0; i < nw; ++i) {
    const int np = put_offset[i + 1] - put_offset[i];
    for (int k = node_offset[i]; k < node_offset[i + 1]; ++k) {
      g.clusters[i].push_back(k);
      r.node_wp[k] = i;
      r.node_put[k] = (k - node_offset[i]) % np;
      if (any_after) g.node_after[k] = sets[i].lists[(k - node_offset[i]) / np];
    }
  }
  // grasp(j,g) -> put(j,p'): the move while carrying j.
  std::vector<std::vector<double>> carry(nw);
  for (int j = 0; j < nw; ++j) {
    const auto& w = p.workpieces[j];
    const size_t np = w.putaway.size();
    carry[j].resize(w.grasp.size() * np);
    for (size_t a = 0; a < w.grasp.size(); ++a)
      for (size_t b = 0; b < np; ++b)
        carry[j][a * np + b] =
            forb.grasp_put[j][a * np + b]
                ? kNoArc
                : given.Or(move(w.GraspExit(a), w.PutEntry(b)), K::kGrasp, j, static_cast<int>(a),
                           K::kPutaway, j, static_cast<int>(b)) +
                      w.PutFixed(b);
  }
  // Best allowed grasp between a source configuration and each node of j (all lists).
  auto best_via_grasp = [&](int j, const std::vector<double>& to_grasp, double* cost_out,
                            uint16_t* grasp_out) {
    const auto& w = p.workpieces[j];
    const size_t np = w.putaway.size();
    for (size_t s = 0; s < sets[j].lists.size(); ++s) {
      const std::vector<uint8_t>& allows = sets[j].allows[s];
      for (size_t b = 0; b < np; ++b) {
        double best = kNoArc;
        uint16_t arg = 0;
        for (size_t a = 0; a < w.grasp.size(); ++a) {
          if (!allows[a]) continue;
          const double c = to_grasp[a] + carry[j][a * np + b];
          if (c < best) best = c, arg = static_cast<uint16_t>(a);
        }
        cost_out[s * np + b] = best;
        grasp_out[s * np + b] = arg;
      }
    }
  };
  g.start_cost.assign(n, kNoArc);
  g.end_cost.assign(n, kNoArc);
  g.cost.assign(static_cast<size_t>(n) * n, kNoArc);
  r.start_grasp.assign(n, 0);
  r.arc_grasp.assign(static_cast<size_t>(n) * n, 0);
  std::vector<double> to_grasp;
  for (int j = 0; j < nw; ++j) {
    const auto& w = p.workpieces[j];
    to_grasp.resize(w.grasp.size());
    for (size_t a = 0; a < w.grasp.size(); ++a)
      to_grasp[a] = forb.start_grasp[j][a]
                        ? kNoArc
                        : given.Or(move(p.start, w.GraspEntry(a)), K::kStart, -1, 0, K::kGrasp, j,
                                   static_cast<int>(a)) +
                              w.GraspFixed(a);
    best_via_grasp(j, to_grasp, &g.start_cost[node_offset[j]], &r.start_grasp[node_offset[j]]);
  }
  for (int i = 0; i < nw; ++i) {
    const auto& wi = p.workpieces[i];
    const int np_i = static_cast<int>(wi.putaway.size());
    for (int b = 0; b < np_i; ++b) {
      const int pu = put_offset[i] + b;  // the put-down, for forbidden moves
      const int u = node_offset[i] + b;  // its first node; the other lists' rows are copies
      // One row of the matrix per check: the caller's deadline holds while the matrix is filled.
      if (Clock::now() >= deadline) {
        throw StatusError(Status{StatusCode::kDeadlineExceeded,
                                 "the call's deadline passed after " + std::to_string(pu) + " of " +
                                     std::to_string(n_put) + " rows of the cost matrix",
                                 ""});
      }
      g.end_cost[u] = forb.put_end[i][b] ? kNoArc
                                         : given.Or(move(wi.PutExit(b), p.end), K::kPutaway, i,
                                                    b, K::kEnd, -1, 0);
      for (int j = 0; j < nw; ++j) {
        if (j == i) continue;
        const auto& wj = p.workpieces[j];
        to_grasp.resize(wj.grasp.size());
        for (size_t a = 0; a < wj.grasp.size(); ++a) {
          const bool no = !forb.put_grasp.empty() && forb.put_grasp[pu][grasp_offset[j] + a];
          to_grasp[a] = no ? kNoArc
                           : given.Or(move(wi.PutExit(b), wj.GraspEntry(a)), K::kPutaway, i,
                                      b, K::kGrasp, j, static_cast<int>(a)) +
                                 wj.GraspFixed(a);
        }
        const size_t row = static_cast<size_t>(u) * n + node_offset[j];
        best_via_grasp(j, to_grasp, &g.cost[row], &r.arc_grasp[row]);
      }
      for (size_t s = 1; s < sets[i].lists.size(); ++s) {
        const int us = u + static_cast<int>(s) * np_i;
        g.end_cost[us] = g.end_cost[u];
        std::copy_n(&g.cost[static_cast<size_t>(u) * n], n, &g.cost[static_cast<size_t>(us) * n]);
        std::copy_n(&r.arc_grasp[static_cast<size_t>(u) * n], n, &r.arc_grasp[static_cast<size_t>(us) * n]);
      }
    }
  }
  std::unordered_map<std::string, int> index;
  for (int i = 0; i < nw; ++i) index[p.workpieces[i].id] = i;
  for (const auto& [a, b] : p.precedence) g.precedence.emplace_back(index.at(a), index.at(b));
  r.dwell_total = nw * (p.grasp_dwell_s + p.putaway_dwell_s);
  return r;
}

// Workpieces that no order picks because every grasp waits for one that cannot come first:
// FAILED_PRECONDITION naming them and what their grasps wait for.
void CheckReachable(const SequencingProblem& p, const Reduction& r) {
  if (r.gtsp.node_after.empty()) return;
  const std::vector<int> missing = UnreachableClusters(r.gtsp);
  if (missing.empty()) return;
  std::string text;
  for (int i : missing) {
    const SeqWorkpiece& w = p.workpieces[i];
    std::vector<std::string> waits;
    for (const auto& list : w.grasp_after)
      for (const std::string& id : list)
        if (std::find(waits.begin(), waits.end(), id) == waits.end()) waits.push_back(id);
    std::string names;
    for (const std::string& id : waits) names += (names.empty() ? "" : ", ") + id;
    text += (text.empty() ? "" : "; ") + w.id + " (its grasps wait for " + names + ")";
  }
  throw StatusError(Status{StatusCode::kFailedPrecondition,
                           "no order picks " + text + ": a cycle of blockers or a blocker that "
                           "cannot be picked first",
                           "workpieces[" + std::to_string(missing.front()) + "].grasp_after"});
}

SequencingSolution FromTour(const SequencingProblem& p, const Reduction& r,
                            const std::vector<int>& tour) {
  SequencingSolution s;
  int prev = -1;
  for (int v : tour) {
    const int i = r.node_wp[v];
    s.order.push_back(i);
    s.order_ids.push_back(p.workpieces[i].id);
    s.grasp_index.push_back(prev < 0 ? r.start_grasp[v]
                                     : r.arc_grasp[static_cast<size_t>(prev) * r.gtsp.num_nodes + v]);
    s.putaway_index.push_back(r.node_put[v]);
    prev = v;
  }
  s.motion_time_s = EvaluateSequence(p, s.order, s.grasp_index, s.putaway_index);
  return s;
}

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

SequencingSolution SolveEmpty(const SequencingProblem& p) {
  for (const auto& arc : p.forbidden) {
    if (arc.from.kind == K::kStart && arc.to.kind == K::kEnd) {
      throw StatusError(Status{StatusCode::kFailedPrecondition,
                               "no workpieces and the move start -> end is forbidden", "forbidden"});
    }
  }
  SequencingSolution s;
  s.motion_time_s = ArcCosts(p).Or(Move(p, p.start, p.end), K::kStart, -1, 0, K::kEnd, -1, 0);
  s.proven_optimal = true;
  s.stats.solver = "trivial";
  s.stats.lower_bound = s.motion_time_s;
  return s;
}

}  // namespace

SequencingSolution SolveSequencing(const SequencingProblem& problem, const SolveOptions& options) {
  const Clock::time_point t0 = Clock::now();
  ValidateSequencingProblem(problem);
  if (problem.workpieces.empty()) return SolveEmpty(problem);
  const std::vector<AfterSets> sets = BuildAfterSets(problem);
  limits::Reservation matrix_memory;
  if (options.memory) {
    size_t n = 0;
    for (const auto& w : problem.workpieces) n += w.putaway.size();
    matrix_memory = options.memory->Reserve(
        EstimateReduceBytes(problem, sets), "the cost matrix of " + std::to_string(n) + " put-down candidates");
  }
  const Reduction r = Reduce(problem, sets, options.deadline);
  CheckReachable(problem, r);
  const double matrix_ms = MsSince(t0);
  SolveOptions rest = options;
  rest.time_budget_ms = std::max(1.0, options.time_budget_ms - matrix_ms);
  const GtspSolution g = SolveGtsp(r.gtsp, rest);
  SequencingSolution s = FromTour(problem, r, g.tour);
  s.proven_optimal = g.proven_optimal;
  s.stats = g.stats;
  s.stats.cost_matrix_ms = matrix_ms;
  s.stats.solve_ms = MsSince(t0);
  if (s.proven_optimal) s.stats.lower_bound = s.motion_time_s;
  return s;
}

SequencingSolution SolveSequencingNearestNeighbour(const SequencingProblem& problem) {
  const Clock::time_point t0 = Clock::now();
  ValidateSequencingProblem(problem);
  if (problem.workpieces.empty()) return SolveEmpty(problem);
  const Reduction r = Reduce(problem, BuildAfterSets(problem), Clock::time_point::max());
  CheckReachable(problem, r);
  const GtspSolution g = SolveGtspNearestNeighbour(r.gtsp);
  SequencingSolution s = FromTour(problem, r, g.tour);
  s.stats.solver = "nearest-neighbour";
  s.stats.solve_ms = MsSince(t0);
  return s;
}

double EvaluateSequence(const SequencingProblem& p, const std::vector<int>& order,
                        const std::vector<int>& grasp_index, const std::vector<int>& putaway_index) {
  const size_t nw = p.workpieces.size();
  if (order.size() != nw || grasp_index.size() != nw || putaway_index.size() != nw) {
    ThrowInvalidArgument("order", "needs one entry per workpiece");
  }
  std::vector<uint8_t> seen(nw, 0);
  for (size_t k = 0; k < nw; ++k) {
    if (order[k] < 0 || static_cast<size_t>(order[k]) >= nw || seen[order[k]]) {
      ThrowInvalidArgument("order[" + std::to_string(k) + "]", "not a permutation of the workpieces");
    }
    seen[order[k]] = 1;
    const auto& w = p.workpieces[order[k]];
    if (grasp_index[k] < 0 || static_cast<size_t>(grasp_index[k]) >= w.grasp.size())
      ThrowInvalidArgument("grasp_index[" + std::to_string(k) + "]", "out of range");
    if (putaway_index[k] < 0 || static_cast<size_t>(putaway_index[k]) >= w.putaway.size())
      ThrowInvalidArgument("putaway_index[" + std::to_string(k) + "]", "out of range");
  }
  auto is_forbidden = [&](K fk, int fw, int fc, K tk, int tw, int tc) {
    for (const auto& a : p.forbidden) {
      if (a.from.kind != fk || a.to.kind != tk) continue;
      if (fw >= 0 && (a.from.workpiece != p.workpieces[fw].id || a.from.candidate != fc)) continue;
      if (tw >= 0 && (a.to.workpiece != p.workpieces[tw].id || a.to.candidate != tc)) continue;
      return true;
    }
    return false;
  };
  // A grasp used before a workpiece it waits for (grasp_after) is not available then.
  std::unordered_map<std::string, size_t> position;
  for (size_t k = 0; k < nw; ++k) position[p.workpieces[order[k]].id] = k;
  for (size_t k = 0; k < nw; ++k) {
    const auto& w = p.workpieces[order[k]];
    if (w.grasp_after.empty()) continue;
    for (const std::string& id : w.grasp_after[grasp_index[k]])
      if (position.at(id) > k) return kNoArc;
  }
  const ArcCosts given(p);
  double total = 0;
  const Config* at = &p.start;
  K at_kind = K::kStart;
  int at_w = -1, at_c = 0;
  for (size_t k = 0; k < nw; ++k) {
    const int i = order[k];
    const auto& w = p.workpieces[i];
    if (is_forbidden(at_kind, at_w, at_c, K::kGrasp, i, grasp_index[k])) return kNoArc;
    if (is_forbidden(K::kGrasp, i, grasp_index[k], K::kPutaway, i, putaway_index[k])) return kNoArc;
    const int g = grasp_index[k], b = putaway_index[k];
    total += given.Or(Move(p, *at, w.GraspEntry(g)), at_kind, at_w, at_c, K::kGrasp, i, g) +
             w.GraspFixed(g) +
             given.Or(Move(p, w.GraspExit(g), w.PutEntry(b)), K::kGrasp, i, g, K::kPutaway, i, b) +
             w.PutFixed(b) + p.grasp_dwell_s + p.putaway_dwell_s;
    at = &w.PutExit(b);
    at_kind = K::kPutaway;
    at_w = i;
    at_c = putaway_index[k];
  }
  if (is_forbidden(at_kind, at_w, at_c, K::kEnd, -1, 0)) return kNoArc;
  return total + given.Or(Move(p, *at, p.end), at_kind, at_w, at_c, K::kEnd, -1, 0);
}

}  // namespace cellplan::sequencing
