// The assignment lower bound against the exact DP optimum on small random instances.
#include "services/sequencing/lib/lower_bound.h"

#include <gtest/gtest.h>

#include "common/status/status.h"
#include "services/sequencing/lib/random_instance.h"
#include "services/sequencing/lib/sequencing_solver.h"

namespace cellplan::sequencing {
namespace {

TEST(AssignmentLowerBound, NeverExceedsTheExactOptimumAndIsNotTrivial) {
  SolveOptions exact;
  exact.solver = SolverChoice::kExact;
  exact.time_budget_ms = 10000;
  int tight = 0, cases = 0;
  for (int n = 1; n <= 7; ++n) {
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      RandomInstanceSpec spec = Ur5LikeSpec(n, 1 + static_cast<int>(seed % 3), 100 * n + seed);
      spec.dwell_s = 0.25;
      const SequencingProblem p = MakeRandomInstance(spec);
      const SequencingSolution opt = SolveSequencing(p, exact);
      ASSERT_TRUE(opt.proven_optimal);
      const double lb = AssignmentLowerBound(p);
      EXPECT_LE(lb, opt.motion_time_s + 1e-9) << "n " << n << " seed " << seed;
      // Above the dwells alone: the moves count.
      EXPECT_GT(lb, n * 2 * spec.dwell_s + 1e-6) << "n " << n << " seed " << seed;
      tight += lb > 0.7 * opt.motion_time_s;
      ++cases;
    }
  }
  EXPECT_GT(tight, cases / 2);  // a useful bound, not only a valid one
}

TEST(AssignmentLowerBound, OneWorkpieceIsExact) {
  // With one workpiece the relaxation couples nothing: the bound is the optimum.
  SolveOptions exact;
  exact.solver = SolverChoice::kExact;
  const SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(1, 1, 7));
  EXPECT_NEAR(AssignmentLowerBound(p), SolveSequencing(p, exact).motion_time_s, 1e-9);
}

TEST(AssignmentLowerBound, ArcCostsAreRefusedByName) {
  SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(2, 1, 3));
  SeqArcCost c;
  c.from.kind = SeqNodeRef::Kind::kStart;
  c.to.kind = SeqNodeRef::Kind::kGrasp;
  c.to.workpiece = p.workpieces[0].id;
  c.time_s = 1;
  p.arc_costs.push_back(c);
  try {
    AssignmentLowerBound(p);
    FAIL() << "no error";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, "arc_costs");
  }
}

}  // namespace
}  // namespace cellplan::sequencing
