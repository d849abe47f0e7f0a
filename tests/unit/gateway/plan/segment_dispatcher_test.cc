#include "gateway/plan/segment_dispatcher.h"

#include <gtest/gtest.h>

#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

TEST(SegmentDispatcher, EachMoveIsPlannedOncePerPlan) {
  StagePlan p({"a", "b"});
  p.Solve();
  const PlanContext ctx = p.ctx();
  SegmentDispatcher d(ctx, *p.graph);
  const Arc m0{NodeId::Start(), NodeId::Grasp(0, 0)};
  const Arc m1{NodeId::Grasp(0, 0), NodeId::Putaway(0, 1)};
  const SegmentTicket t0 = d.Dispatch(m0);
  const SegmentTicket t1 = d.Dispatch(m1);
  EXPECT_EQ(d.Dispatch(m0), t0);
  ASSERT_TRUE(d.WaitDone(t0));
  ASSERT_TRUE(d.WaitDone(t1));
  EXPECT_TRUE(d.DoneOk(t0));
  EXPECT_FALSE(d.DoneFailed(t1));
  EXPECT_EQ(t1->move, m1);
  EXPECT_EQ(t1->segment.planner(), "direct");
  ASSERT_EQ(p.backends.path_requests.size(), 2u);
  // Dispatch order numbers the segments; a carry move names what is held.
  for (const auto& spec : p.backends.path_requests) {
    if (spec.index() == 1) {
      EXPECT_EQ(spec.holding(), "box");
      EXPECT_DOUBLE_EQ(spec.goal().q(0), p.graph->Config(m1.to).q(0));
    } else {
      EXPECT_EQ(spec.index(), 0u);
      EXPECT_EQ(spec.holding(), "");
    }
  }
  EXPECT_TRUE(d.Covered(m0));
  EXPECT_FALSE(d.Covered({NodeId::Putaway(0, 1), NodeId::End()}));
}

TEST(SegmentDispatcher, FailuresAreKnownAndNotCovered) {
  StagePlan p({"a"});
  p.Solve();
  p.backends.fail_segment = [](const pb::SegmentSpec& s) { return !s.holding().empty(); };
  const PlanContext ctx = p.ctx();
  SegmentDispatcher d(ctx, *p.graph);
  const Arc carry0{NodeId::Grasp(0, 0), NodeId::Putaway(0, 0)};
  const Arc carry1{NodeId::Grasp(0, 0), NodeId::Putaway(0, 1)};
  const SegmentTicket a = d.Dispatch(carry1);
  const SegmentTicket b = d.Dispatch(carry0);
  const SegmentTicket ok = d.Dispatch({NodeId::Start(), NodeId::Grasp(0, 0)});
  ASSERT_TRUE(d.WaitAnyPathOrAll({a, b}));  // none has a path: all answered
  EXPECT_TRUE(d.DoneFailed(a));
  EXPECT_EQ(a->status.code, StatusCode::kDeadlineExceeded);
  EXPECT_FALSE(d.Covered(carry0));
  ASSERT_TRUE(d.WaitDone(ok));
  EXPECT_EQ(d.KnownFailures(), (std::vector<Arc>{carry0, carry1}));  // in a fixed order
}

TEST(SegmentDispatcher, WaitingEndsAtThePlansDeadline) {
  StagePlan p({"a"});
  p.Solve();
  p.backends.path_delay = std::chrono::milliseconds(300);
  PlanContext ctx = p.ctx();
  ctx.deadline = Clock::now() + std::chrono::milliseconds(20);
  SegmentDispatcher d(ctx, *p.graph);
  const SegmentTicket t = d.Dispatch({NodeId::Start(), NodeId::Grasp(0, 0)});
  EXPECT_FALSE(d.WaitDone(t));
  EXPECT_FALSE(d.Done(t));
}  // the running call is joined here

}  // namespace
}  // namespace cellplan::gateway::plan
