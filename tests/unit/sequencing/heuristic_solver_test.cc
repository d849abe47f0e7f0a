// The iterated local search: never worse than nearest neighbour, usually the exact optimum on
// small instances, always honours precedence, deterministic for a seed.
#include <gtest/gtest.h>

#include <cstdio>

#include "services/sequencing/lib/random_instance.h"
#include "services/sequencing/lib/sequencing_solver.h"
#include "tests/unit/sequencing/brute_force.h"

namespace cellplan::sequencing {
namespace {

SolveOptions Heuristic(uint64_t seed) {
  SolveOptions o;
  o.solver = SolverChoice::kHeuristic;
  o.time_budget_ms = 60000;  // the stall rule ends the search; the deadline never does here
  o.seed = seed;
  return o;
}

SolveOptions Exact() {
  SolveOptions o;
  o.solver = SolverChoice::kExact;
  o.time_budget_ms = 60000;
  return o;
}

TEST(HeuristicSolver, NeverWorseThanNearestNeighbourAndUsuallyOptimal) {
  const int kInstances = 60;
  int optimal = 0;
  for (int s = 0; s < kInstances; ++s) {
    RandomInstanceSpec spec = Ur5LikeSpec(5 + s % 4, 3 + s % 3, 1000 + s);
    spec.precedence_probability = s % 3 == 0 ? 0.15 : 0.0;
    const SequencingProblem p = MakeRandomInstance(spec);
    const SequencingSolution h = SolveSequencing(p, Heuristic(s));
    const SequencingSolution nn = SolveSequencingNearestNeighbour(p);
    const SequencingSolution ex = SolveSequencing(p, Exact());
    ASSERT_TRUE(ex.proven_optimal);
    EXPECT_FALSE(h.proven_optimal);
    EXPECT_LE(h.motion_time_s, nn.motion_time_s + 1e-9) << "seed " << s;
    EXPECT_GE(h.motion_time_s, ex.motion_time_s - 1e-9) << "seed " << s;
    EXPECT_TRUE(testing::OrderHonoursPrecedence(p, h.order));
    if (h.motion_time_s <= ex.motion_time_s + 1e-9) ++optimal;
  }
  std::printf("heuristic reached the proven optimum on %d of %d instances\n", optimal, kInstances);
  EXPECT_GE(optimal, kInstances * 9 / 10);
}

TEST(HeuristicSolver, AlwaysHonoursPrecedence) {
  for (int s = 0; s < 30; ++s) {
    RandomInstanceSpec spec = Ur5LikeSpec(15 + s % 10, 4, 2000 + s);
    spec.precedence_probability = 0.05 + 0.02 * (s % 5);
    const SequencingProblem p = MakeRandomInstance(spec);
    SolveOptions o = Heuristic(s);
    o.max_iterations = 150;
    const SequencingSolution h = SolveSequencing(p, o);
    EXPECT_TRUE(testing::OrderHonoursPrecedence(p, h.order)) << "seed " << s;
    EXPECT_LE(h.motion_time_s, SolveSequencingNearestNeighbour(p).motion_time_s + 1e-9);
  }
}

TEST(HeuristicSolver, AvoidsForbiddenArcs) {
  for (int s = 0; s < 20; ++s) {
    RandomInstanceSpec spec = Ur5LikeSpec(10, 4, 3000 + s);
    spec.forbidden_probability = 0.2;
    const SequencingProblem p = MakeRandomInstance(spec);
    SolveOptions o = Heuristic(s);
    o.max_iterations = 100;
    const SequencingSolution h = SolveSequencing(p, o);
    // EvaluateSequence returns kNoArc for a plan that uses a forbidden move.
    EXPECT_LT(EvaluateSequence(p, h.order, h.grasp_index, h.putaway_index), 1e6) << "seed " << s;
  }
}

TEST(HeuristicSolver, DeterministicForASeed) {
  const SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(30, 10, 77));
  SolveOptions o = Heuristic(5);
  o.max_iterations = 60;
  const SequencingSolution a = SolveSequencing(p, o);
  const SequencingSolution b = SolveSequencing(p, o);
  EXPECT_EQ(a.order, b.order);
  EXPECT_EQ(a.grasp_index, b.grasp_index);
  EXPECT_EQ(a.putaway_index, b.putaway_index);
  EXPECT_EQ(a.motion_time_s, b.motion_time_s);
  EXPECT_EQ(a.stats.iterations, 60u);
}

TEST(HeuristicSolver, StopsAtTheDeadline) {
  const SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(40, 10, 3));
  SolveOptions o = Heuristic(1);
  o.time_budget_ms = 30;
  o.stall_iterations = 1000000000;
  const SequencingSolution s = SolveSequencing(p, o);
  EXPECT_EQ(s.order.size(), 40u);
  // Generous: only checks that the deadline ends the search at all (not a timing target).
  EXPECT_LT(s.stats.solve_ms, 2000);
}

}  // namespace
}  // namespace cellplan::sequencing
