// Approach and retreat in the sequencing problem (issue #15): the nodes stay the configurations,
// free moves join a candidate's exit to the next one's entry, and a candidate's linear moves are a
// fixed cost whenever it is chosen.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "common/motion/motion_time.h"
#include "common/status/status.h"
#include "services/sequencing/lib/random_instance.h"
#include "services/sequencing/lib/sequencing_solver.h"

namespace cellplan::sequencing {
namespace {

Config C(double a) { return {a, 0, 0, 0, 0, 0}; }

SequencingProblem Base() {
  SequencingProblem p;
  p.start = C(0);
  p.end = C(0);
  p.v_max.assign(6, 1.0);
  p.a_max.assign(6, 1.0);
  SeqWorkpiece w;
  w.id = "a";
  w.grasp = {C(1.0)};
  w.putaway = {C(2.0)};
  p.workpieces.push_back(w);
  return p;
}

double T(double d) { return motion::JointMoveTime(d, 1.0, 1.0); }

TEST(SequencingEntryExit, FreeMovesJoinExitsToEntriesAndFixedCostsAreAdded) {
  SequencingProblem p = Base();
  SeqWorkpiece& w = p.workpieces[0];
  w.grasp_entry = {C(0.9)};
  w.grasp_exit = {C(1.2)};
  w.grasp_fixed_s = {0.5};
  w.putaway_entry = {C(1.8)};
  w.putaway_exit = {C(2.1)};
  w.putaway_fixed_s = {0.25};
  const double want = T(0.9) + 0.5 + T(0.6) + 0.25 + T(2.1);
  EXPECT_NEAR(EvaluateSequence(p, {0}, {0}, {0}), want, 1e-12);
  const SequencingSolution s = SolveSequencing(p, SolveOptions{});
  EXPECT_NEAR(s.motion_time_s, want, 1e-12);
}

TEST(SequencingEntryExit, TheFixedCostDecidesBetweenCandidates) {
  SequencingProblem p = Base();
  SeqWorkpiece& w = p.workpieces[0];
  // Two grasps at the same configuration: the second's linear moves are cheaper.
  w.grasp = {C(1.0), C(1.0)};
  w.grasp_fixed_s = {1.0, 0.2};
  const SequencingSolution s = SolveSequencing(p, SolveOptions{});
  ASSERT_EQ(s.grasp_index.size(), 1u);
  EXPECT_EQ(s.grasp_index[0], 1);
  // Without entries and exits the old problem: fixed costs only.
  EXPECT_NEAR(s.motion_time_s, T(1.0) + 0.2 + T(1.0) + T(2.0), 1e-12);
}

TEST(SequencingEntryExit, ListsOfTheWrongLengthOrBadTimesNameTheField) {
  const auto field_of = [](const std::function<void(SeqWorkpiece&)>& edit) {
    SequencingProblem p = Base();
    edit(p.workpieces[0]);
    try {
      SolveSequencing(p, SolveOptions{});
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
      return e.status().field;
    }
    return std::string("no error");
  };
  EXPECT_EQ(field_of([](SeqWorkpiece& w) { w.grasp_entry = {C(0), C(1)}; }), "workpieces[0].grasp_entry");
  EXPECT_EQ(field_of([](SeqWorkpiece& w) { w.putaway_exit = {{0, 0}}; }), "workpieces[0].putaway_exit[0]");
  EXPECT_EQ(field_of([](SeqWorkpiece& w) { w.grasp_fixed_s = {-1}; }), "workpieces[0].grasp_fixed_s[0]");
  EXPECT_EQ(field_of([](SeqWorkpiece& w) { w.putaway_fixed_s = {NAN}; }), "workpieces[0].putaway_fixed_s[0]");
}

}  // namespace
}  // namespace cellplan::sequencing
