// The exact solver against brute-force enumeration on random small instances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "common/motion/motion_time.h"
#include "common/status/status.h"
#include "services/sequencing/lib/random_instance.h"
#include "services/sequencing/lib/sequencing_solver.h"
#include "tests/unit/sequencing/brute_force.h"

namespace cellplan::sequencing {
namespace {

SolveOptions Exact() {
  SolveOptions o;
  o.solver = SolverChoice::kExact;
  o.time_budget_ms = 10000;
  return o;
}

// Shortest time for one joint to cover `d` rad from rest to rest under v_max and a_max, found by
// bisection on the duration T over the distance a rest-to-rest move can cover in T (a*T^2/4 while
// the peak speed a*T/2 stays below v_max, v_max*(T - v_max/a_max) after): independent of
// motion::JointMoveTime's closed form.
double JointTimeByBisection(double d, double v, double a) {
  d = std::abs(d);
  if (d == 0) return 0;
  auto reach = [&](double t) { return a * t / 2 <= v ? a * t * t / 4 : v * (t - v / a); };
  double lo = 0, hi = 1;
  while (reach(hi) < d) hi *= 2;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (reach(mid) < d ? lo : hi) = mid;
  }
  return hi;
}

// The motion time of a solution, walked move by move in the test (no solver code involved):
// every move lasts as long as its slowest joint, plus both dwells per workpiece.
double IndependentMotionTime(const SequencingProblem& p, const SequencingSolution& s) {
  auto move = [&](const Config& a, const Config& b) {
    double t = 0;
    for (size_t j = 0; j < a.size(); ++j) t = std::max(t, JointTimeByBisection(b[j] - a[j], p.v_max[j], p.a_max[j]));
    return t;
  };
  double total = 0;
  const Config* at = &p.start;
  for (size_t k = 0; k < s.order.size(); ++k) {
    const SeqWorkpiece& w = p.workpieces[s.order[k]];
    const Config& g = w.grasp[s.grasp_index[k]];
    const Config& q = w.putaway[s.putaway_index[k]];
    total += move(*at, g) + move(g, q) + p.grasp_dwell_s + p.putaway_dwell_s;
    at = &q;
  }
  return total + move(*at, p.end);
}

struct Case {
  double precedence = 0;
  double forbidden = 0;
};

void CheckAgainstBruteForce(const Case& c, int instances, uint64_t seed0) {
  int feasible = 0;
  for (int s = 0; s < instances; ++s) {
    const uint64_t seed = seed0 + s;
    RandomInstanceSpec spec = Ur5LikeSpec(1 + s % 4, 1, seed);
    spec.grasp_configs = 1 + s % 3;
    spec.putaway_configs = 1 + (s / 3) % 3;
    spec.precedence_probability = c.precedence;
    spec.forbidden_probability = c.forbidden;
    spec.dwell_s = 0.25 * (s % 2);
    const SequencingProblem p = MakeRandomInstance(spec);
    const double reference = testing::BruteForceOptimum(p);
    SCOPED_TRACE("seed " + std::to_string(seed));
    if (reference == kNoArc) {
      try {
        SolveSequencing(p, Exact());
        ADD_FAILURE() << "expected FAILED_PRECONDITION for an infeasible instance";
      } catch (const StatusError& e) {
        EXPECT_EQ(e.status().code, StatusCode::kFailedPrecondition);
        EXPECT_EQ(e.status().field, "forbidden");
      }
      continue;
    }
    ++feasible;
    const SequencingSolution sol = SolveSequencing(p, Exact());
    EXPECT_TRUE(sol.proven_optimal);
    EXPECT_EQ(sol.stats.solver, "exact-dp");
    EXPECT_NEAR(sol.motion_time_s, reference, 1e-9);
    EXPECT_NEAR(IndependentMotionTime(p, sol), sol.motion_time_s, 1e-9);
    EXPECT_TRUE(testing::OrderHonoursPrecedence(p, sol.order));
  }
  EXPECT_GT(feasible, instances / 2);
}

TEST(ExactSolver, MatchesBruteForce) { CheckAgainstBruteForce({0, 0}, 60, 100); }

TEST(ExactSolver, MatchesBruteForceWithPrecedence) { CheckAgainstBruteForce({0.4, 0}, 60, 200); }

TEST(ExactSolver, MatchesBruteForceWithForbiddenArcs) { CheckAgainstBruteForce({0, 0.3}, 60, 300); }

TEST(ExactSolver, MatchesBruteForceWithBoth) { CheckAgainstBruteForce({0.3, 0.2}, 60, 400); }

TEST(ExactSolver, FiveWorkpiecesThreeConfigs) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    RandomInstanceSpec spec = Ur5LikeSpec(5, 2, seed);
    spec.precedence_probability = seed == 2 ? 0.3 : 0.0;
    const SequencingProblem p = MakeRandomInstance(spec);
    EXPECT_NEAR(SolveSequencing(p, Exact()).motion_time_s, testing::BruteForceOptimum(p), 1e-9);
  }
}

TEST(ExactSolver, AutoUsesExactForTwelveByTen) {
  const SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(12, 10, 7));
  SolveOptions o;
  o.time_budget_ms = 20000;
  const SequencingSolution s = SolveSequencing(p, o);
  EXPECT_TRUE(s.proven_optimal);
  EXPECT_EQ(s.stats.solver, "exact-dp");
  // The heuristic cannot beat a proven optimum.
  SolveOptions h;
  h.solver = SolverChoice::kHeuristic;
  h.max_iterations = 200;
  EXPECT_GE(SolveSequencing(p, h).motion_time_s, s.motion_time_s - 1e-9);
}

TEST(ExactSolver, NoWorkpiecesIsStartToEnd) {
  SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(0, 1, 3));
  const SequencingSolution s = SolveSequencing(p, Exact());
  EXPECT_TRUE(s.order.empty());
  EXPECT_TRUE(s.proven_optimal);
  EXPECT_NEAR(s.motion_time_s, IndependentMotionTime(p, s), 1e-9);
  EXPECT_GT(s.motion_time_s, 0);
}

TEST(ExactSolver, ForbiddenArcIsAvoided) {
  SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(3, 2, 11));
  const SequencingSolution first = SolveSequencing(p, Exact());
  // Forbid the first move the optimum uses; the new answer must not use it and cannot be cheaper.
  using K = SeqNodeRef::Kind;
  p.forbidden.push_back({{K::kStart, "", 0}, {K::kGrasp, first.order_ids[0], first.grasp_index[0]}});
  const SequencingSolution second = SolveSequencing(p, Exact());
  EXPECT_FALSE(second.order_ids[0] == first.order_ids[0] && second.grasp_index[0] == first.grasp_index[0]);
  EXPECT_GE(second.motion_time_s, first.motion_time_s - 1e-12);
  EXPECT_NEAR(second.motion_time_s, testing::BruteForceOptimum(p), 1e-9);
}

TEST(ExactSolver, TooLargeForExactIsResourceExhausted) {
  const SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(40, 2, 5));
  try {
    SolveSequencing(p, Exact());
    FAIL() << "expected RESOURCE_EXHAUSTED";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kResourceExhausted);
    EXPECT_EQ(e.status().field, "solver");
  }
}

// Detours: a random share of the moves get a caller's time of 1.2-3x their straight time.
void AddRandomArcCosts(SequencingProblem* p, double share, uint64_t seed) {
  using K = SeqNodeRef::Kind;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  auto maybe = [&](SeqNodeRef from, SeqNodeRef to, const Config& a, const Config& b) {
    if (u(rng) >= share) return;
    const double t = motion::MoveTime(a, b, p->v_max, p->a_max);
    p->arc_costs.push_back({from, to, t * (1.2 + 1.8 * u(rng))});
  };
  for (const auto& wj : p->workpieces) {
    for (int a = 0; a < static_cast<int>(wj.grasp.size()); ++a) {
      maybe({K::kStart, "", 0}, {K::kGrasp, wj.id, a}, p->start, wj.grasp[a]);
      for (int b = 0; b < static_cast<int>(wj.putaway.size()); ++b)
        maybe({K::kGrasp, wj.id, a}, {K::kPutaway, wj.id, b}, wj.grasp[a], wj.putaway[b]);
    }
    for (int b = 0; b < static_cast<int>(wj.putaway.size()); ++b) {
      maybe({K::kPutaway, wj.id, b}, {K::kEnd, "", 0}, wj.putaway[b], p->end);
      for (const auto& wk : p->workpieces) {
        if (wk.id == wj.id) continue;
        for (int a = 0; a < static_cast<int>(wk.grasp.size()); ++a)
          maybe({K::kPutaway, wj.id, b}, {K::kGrasp, wk.id, a}, wj.putaway[b], wk.grasp[a]);
      }
    }
  }
}

TEST(ExactSolver, MatchesBruteForceWithCallerArcCosts) {
  int changed = 0;
  for (uint64_t seed = 500; seed < 540; ++seed) {
    RandomInstanceSpec spec = Ur5LikeSpec(1 + seed % 3, 1, seed);
    spec.grasp_configs = 1 + seed % 3;
    spec.putaway_configs = 1 + (seed / 3) % 3;
    SequencingProblem p = MakeRandomInstance(spec);
    const double plain = SolveSequencing(p, Exact()).motion_time_s;
    AddRandomArcCosts(&p, 0.4, seed);
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SequencingSolution sol = SolveSequencing(p, Exact());
    EXPECT_NEAR(sol.motion_time_s, testing::BruteForceOptimum(p), 1e-9);
    EXPECT_NEAR(EvaluateSequence(p, sol.order, sol.grasp_index, sol.putaway_index), sol.motion_time_s, 1e-12);
    EXPECT_GE(sol.motion_time_s, plain - 1e-9);  // costs only went up
    changed += sol.motion_time_s > plain + 1e-9;
  }
  EXPECT_GT(changed, 10);
}

TEST(ExactSolver, ADetourOnTheBestFirstMoveMovesTheChoice) {
  SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(3, 2, 11));
  const SequencingSolution first = SolveSequencing(p, Exact());
  using K = SeqNodeRef::Kind;
  p.arc_costs.push_back({{K::kStart, "", 0}, {K::kGrasp, first.order_ids[0], first.grasp_index[0]}, 100.0});
  const SequencingSolution second = SolveSequencing(p, Exact());
  EXPECT_FALSE(second.order_ids[0] == first.order_ids[0] && second.grasp_index[0] == first.grasp_index[0]);
  EXPECT_NEAR(second.motion_time_s, testing::BruteForceOptimum(p), 1e-9);
  EXPECT_LT(second.motion_time_s, first.motion_time_s + 100.0);
}

}  // namespace
}  // namespace cellplan::sequencing
