// Node precedence (issue #15): a grasp candidate blocked by neighbours (grasp_after) is usable only
// once they are picked. Every solver honours it per candidate, the exact one stays optimal
// (brute force over orders and candidates via EvaluateSequence), and a piece no order can pick
// is named.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "common/status/status.h"
#include "services/sequencing/lib/random_instance.h"
#include "services/sequencing/lib/sequencing_solver.h"
#include "tests/unit/sequencing/brute_force.h"

namespace cellplan::sequencing {
namespace {

Config C(double a) { return {a, 0, 0, 0, 0, 0}; }

SolveOptions With(SolverChoice solver, uint64_t seed = 1) {
  SolveOptions o;
  o.solver = solver;
  o.time_budget_ms = 60000;
  o.seed = seed;
  o.max_iterations = 200;
  return o;
}

// a lies next to the start, b far away; a's cheap grasp waits for b.
SequencingProblem TwoPieces() {
  SequencingProblem p;
  p.start = C(0);
  p.end = C(0);
  p.v_max.assign(6, 1.0);
  p.a_max.assign(6, 1.0);
  SeqWorkpiece a, b;
  a.id = "a";
  a.grasp = {C(0.1)};
  a.putaway = {C(0.2)};
  b.id = "b";
  b.grasp = {C(2.0)};
  b.putaway = {C(2.1)};
  p.workpieces = {a, b};
  return p;
}

TEST(GraspAfter, AGraspBlockedByANeighbourIsUsedAfterIt) {
  SequencingProblem p = TwoPieces();
  // Unblocked, a first is cheaper.
  EXPECT_EQ(SolveSequencing(p, With(SolverChoice::kExact)).order_ids,
            (std::vector<std::string>{"a", "b"}));
  p.workpieces[0].grasp_after = {{"b"}};
  for (SolverChoice solver : {SolverChoice::kExact, SolverChoice::kHeuristic}) {
    const SequencingSolution s = SolveSequencing(p, With(solver));
    EXPECT_EQ(s.order_ids, (std::vector<std::string>{"b", "a"}));
    EXPECT_NEAR(s.motion_time_s, testing::BruteForceOptimum(p), 1e-9);
  }
  EXPECT_EQ(SolveSequencingNearestNeighbour(p).order_ids, (std::vector<std::string>{"b", "a"}));
  EXPECT_EQ(EvaluateSequence(p, {0, 1}, {0, 0}, {0, 0}), kNoArc);
}

TEST(GraspAfter, AnUnblockedCandidateKeepsTheOtherOrderOpen) {
  SequencingProblem p = TwoPieces();
  // Grasp 0 (cheap) waits for b; grasp 1 (a little dearer) is free: a first with grasp 1 wins.
  p.workpieces[0].grasp = {C(0.1), C(0.15)};
  p.workpieces[0].grasp_after = {{"b"}, {}};
  const SequencingSolution s = SolveSequencing(p, With(SolverChoice::kExact));
  EXPECT_EQ(s.order_ids, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(s.grasp_index[0], 1);
  EXPECT_NEAR(s.motion_time_s, testing::BruteForceOptimum(p), 1e-9);
}

// Random small instances with random blockers: exact = brute force; heuristic and nearest
// neighbour feasible (EvaluateSequence finite) and never better than the optimum.
TEST(GraspAfter, SolversHonourNodePrecedenceOnRandomInstances) {
  int solved = 0, unreachable = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(5, 2, 7000 + seed));
    std::mt19937_64 rng(seed);
    for (size_t i = 0; i < p.workpieces.size(); ++i) {
      SeqWorkpiece& w = p.workpieces[i];
      w.grasp_after.resize(w.grasp.size());
      for (auto& list : w.grasp_after) {
        for (size_t j = 0; j < p.workpieces.size(); ++j)
          if (j != i && rng() % 4 == 0) list.push_back(p.workpieces[j].id);
      }
    }
    const double best = testing::BruteForceOptimum(p);
    if (best == kNoArc) {
      try {
        SolveSequencing(p, With(SolverChoice::kExact));
        ADD_FAILURE() << "seed " << seed << ": no feasible order, but solved";
      } catch (const StatusError& e) {
        EXPECT_EQ(e.status().code, StatusCode::kFailedPrecondition) << "seed " << seed;
        EXPECT_NE(e.status().message.find("no order picks"), std::string::npos) << e.status().message;
      }
      ++unreachable;
      continue;
    }
    ++solved;
    const SequencingSolution ex = SolveSequencing(p, With(SolverChoice::kExact));
    EXPECT_NEAR(ex.motion_time_s, best, 1e-9) << "seed " << seed;
    const SequencingSolution h = SolveSequencing(p, With(SolverChoice::kHeuristic, seed));
    const SequencingSolution nn = SolveSequencingNearestNeighbour(p);
    for (const SequencingSolution* s : {&ex, &h, &nn}) {
      const double t = EvaluateSequence(p, s->order, s->grasp_index, s->putaway_index);
      EXPECT_LT(t, kNoArc) << "seed " << seed << " " << s->stats.solver;
      EXPECT_GE(t, best - 1e-9) << "seed " << seed;
    }
    EXPECT_LE(h.motion_time_s, nn.motion_time_s + 1e-9) << "seed " << seed;
  }
  // The instances cover both outcomes.
  EXPECT_GT(solved, 10);
  EXPECT_GT(unreachable, 0);
}

TEST(GraspAfter, HeuristicHonoursItOnLargerInstances) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    SequencingProblem p = MakeRandomInstance(Ur5LikeSpec(25, 4, 9000 + seed));
    // A chain of neighbours: piece i's first two grasps wait for piece i+1 (acyclic).
    for (size_t i = 0; i + 1 < p.workpieces.size(); ++i) {
      SeqWorkpiece& w = p.workpieces[i];
      w.grasp_after.assign(w.grasp.size(), {});
      w.grasp_after[0] = {p.workpieces[i + 1].id};
      w.grasp_after[1] = {p.workpieces[i + 1].id};
    }
    const SequencingSolution h = SolveSequencing(p, With(SolverChoice::kHeuristic, seed));
    EXPECT_LT(EvaluateSequence(p, h.order, h.grasp_index, h.putaway_index), kNoArc) << "seed " << seed;
    EXPECT_LE(h.motion_time_s, SolveSequencingNearestNeighbour(p).motion_time_s + 1e-9);
  }
}

TEST(GraspAfter, ACycleOfBlockersNamesThePieces) {
  SequencingProblem p = TwoPieces();
  p.workpieces[0].grasp_after = {{"b"}};
  p.workpieces[1].grasp_after = {{"a"}};
  try {
    SolveSequencing(p, With(SolverChoice::kAuto));
    FAIL() << "solved a cycle";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kFailedPrecondition);
    EXPECT_NE(e.status().message.find("a (its grasps wait for b)"), std::string::npos) << e.status().message;
    EXPECT_NE(e.status().message.find("b (its grasps wait for a)"), std::string::npos) << e.status().message;
    EXPECT_EQ(e.status().field, "workpieces[0].grasp_after");
  }
}

std::string FieldOf(const SequencingProblem& p) {
  try {
    ValidateSequencingProblem(p);
  } catch (const StatusError& e) {
    return e.status().field;
  }
  return "";
}

TEST(GraspAfter, BadListsAreNamed) {
  SequencingProblem p = TwoPieces();
  p.workpieces[0].grasp_after = {{"x"}};
  EXPECT_EQ(FieldOf(p), "workpieces[0].grasp_after[0][0]");
  p.workpieces[0].grasp_after = {{"a"}};
  EXPECT_EQ(FieldOf(p), "workpieces[0].grasp_after[0][0]");
  p.workpieces[0].grasp_after = {{}, {}};
  EXPECT_EQ(FieldOf(p), "workpieces[0].grasp_after");
  // Over the cap of distinct lists per workpiece: RESOURCE_EXHAUSTED before any work.
  p = TwoPieces();
  for (size_t k = 0; k < kMaxSeqAfterSetsPerWorkpiece + 1; ++k) {
    SeqWorkpiece extra;
    extra.id = "n" + std::to_string(k);
    extra.grasp = {C(1)};
    extra.putaway = {C(1)};
    p.workpieces.push_back(extra);
  }
  SeqWorkpiece& a2 = p.workpieces[0];
  a2.grasp.assign(kMaxSeqAfterSetsPerWorkpiece + 1, C(0.1));
  a2.grasp_after.clear();
  for (size_t k = 0; k < kMaxSeqAfterSetsPerWorkpiece + 1; ++k) a2.grasp_after.push_back({"n" + std::to_string(k)});
  try {
    ValidateSequencingProblem(p);
    FAIL() << "accepted";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kResourceExhausted);
    EXPECT_EQ(e.status().field, "workpieces[0].grasp_after");
  }
}

}  // namespace
}  // namespace cellplan::sequencing
