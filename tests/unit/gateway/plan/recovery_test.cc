#include "gateway/plan/recovery.h"

#include <gtest/gtest.h>

#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

TEST(Recovery, VerdictsKeepEachMoveOnceInTheOrderFound) {
  Verdicts v;
  const Arc a{NodeId::Grasp(0, 0), NodeId::Putaway(0, 0)};
  const Arc b{NodeId::Putaway(0, 0), NodeId::End()};
  v.Forbid(a);
  v.ForbidAll({b, a, b});
  EXPECT_EQ(v.arcs(), (std::vector<Arc>{a, b}));
}

TEST(Recovery, TheServedWorkpieceOfAMoveIsTheOneItGoesToOrLeavesForTheEnd) {
  EXPECT_EQ(ServedWorkpiece({NodeId::Putaway(0, 0), NodeId::Grasp(2, 1)}), 2);
  EXPECT_EQ(ServedWorkpiece({NodeId::Grasp(1, 0), NodeId::Putaway(1, 1)}), 1);
  EXPECT_EQ(ServedWorkpiece({NodeId::Putaway(3, 0), NodeId::End()}), 3);
}

TEST(Recovery, EveryPutDownIsTriedAtOnceAndThoseWithoutAPathAreReported) {
  StagePlan p({"a"});
  p.Solve();
  // From grasp 0, only put-down 1 (q = -0.1, 0.5, 0.1) has a path.
  p.backends.fail_segment = [](const pb::SegmentSpec& s) {
    return !s.holding().empty() && s.goal().q(2) < 0.05;
  };
  const PlanContext ctx = p.ctx();
  const NodeId at = NodeId::Grasp(0, 0);
  CarryRecovery r;
  {
    SegmentDispatcher d(ctx, *p.graph);
    ASSERT_TRUE(RecoverCarry(*p.graph, d, at, 0, &r).ok());
  }  // joins the calls
  EXPECT_TRUE(r.any_path);
  // Put-down 0 has no known path yet or failed: either way it must not be chosen.
  ASSERT_EQ(r.no_path.size(), 1u);
  EXPECT_EQ(r.no_path[0], (Arc{at, NodeId::Putaway(0, 0)}));
}

TEST(Recovery, NoPutDownWithAPathIsReportedNotAnError) {
  StagePlan p({"a"});
  p.Solve();
  p.backends.fail_segment = [](const pb::SegmentSpec& s) { return !s.holding().empty(); };
  const PlanContext ctx = p.ctx();
  SegmentDispatcher d(ctx, *p.graph);
  CarryRecovery r;
  ASSERT_TRUE(RecoverCarry(*p.graph, d, NodeId::Grasp(0, 1), 0, &r).ok());
  EXPECT_FALSE(r.any_path);
  EXPECT_EQ(r.no_path.size(), 2u);
}

}  // namespace
}  // namespace cellplan::gateway::plan
