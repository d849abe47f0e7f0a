#include "gateway/plan/segment_dispatcher.h"

#include <gtest/gtest.h>

#include <map>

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
  EXPECT_EQ(a->status.code, StatusCode::kNotFound);
  EXPECT_TRUE(a->no_path);  // the path service's typed verdict, not a guess
  EXPECT_FALSE(d.Covered(carry0));
  ASSERT_TRUE(d.WaitDone(ok));
  EXPECT_EQ(d.KnownFailures(), (std::vector<Arc>{carry0, carry1}));  // in a fixed order
}

TEST(SegmentDispatcher, BudgetSpentIsRetriedOnceAndTransportErrorsAreNoVerdict) {
  StagePlan p({"a"});
  p.Solve();
  // The carry move needs more than the first budget; the way to the grasp has a broken transport.
  p.backends.segment_answer = [](const pb::PlanSegmentRequest& r, pb::SegmentOutcome* o) {
    if (r.segment().holding().empty())
      return Status{StatusCode::kUnavailable, "path: no replica answered", ""};
    if (r.options().time_budget_ms() < 600) *o = pb::SEGMENT_NO_PATH_IN_BUDGET;
    return Status::Ok();
  };
  const PlanContext ctx = p.ctx();
  SegmentDispatcher d(ctx, *p.graph);
  const SegmentTicket carry = d.Dispatch({NodeId::Grasp(0, 0), NodeId::Putaway(0, 0)});
  const SegmentTicket reach = d.Dispatch({NodeId::Start(), NodeId::Grasp(0, 0)});
  ASSERT_TRUE(d.WaitDone(carry));
  ASSERT_TRUE(d.WaitDone(reach));
  EXPECT_TRUE(d.DoneOk(carry));  // found with the retry's budget
  {
    std::lock_guard<std::mutex> lock(p.backends.mu);
    ASSERT_EQ(p.backends.path_budgets.size(), 3u);
  }
  EXPECT_TRUE(d.DoneFailed(reach));
  EXPECT_FALSE(reach->no_path);
  EXPECT_TRUE(IsFatal(*reach, ctx.deadline));
  EXPECT_EQ(reach->status.code, StatusCode::kUnavailable);
  EXPECT_TRUE(d.KnownFailures().empty());  // a transport error forbids nothing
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

namespace cellplan::gateway::plan {
namespace {

// Issue #15: a move carries the workpieces present in its world, and the same move in another
// world (another order placed other pieces first) is planned again, not answered from the cache.
TEST(SegmentDispatcher, MovesCarryTheirWorldAndArePlannedOncePerWorld) {
  StagePlan p({"a", "b"});
  p.Solve();
  const PlanContext ctx = p.ctx();
  SegmentDispatcher d(ctx, *p.graph);
  const Arc to_b{NodeId::Start(), NodeId::Grasp(1, 0)};
  const SegmentTicket first = d.Dispatch(to_b);  // the streamed world: everything on the tray
  ASSERT_TRUE(d.WaitDone(first));
  ASSERT_EQ(p.backends.path_requests.size(), 1u);
  const pb::SegmentSpec spec0 = p.backends.path_requests[0];
  ASSERT_EQ(spec0.present_size(), 1);  // b is about to be grasped: only a is an obstacle
  EXPECT_EQ(spec0.present(0).id(), "a");
  EXPECT_EQ(spec0.present(0).type(), "box");

  WorldState after_a = d.StreamedWorld();
  after_a.Apply({NodeId::Start(), NodeId::Grasp(0, 0)});
  after_a.Apply({NodeId::Grasp(0, 0), NodeId::Putaway(0, 1)});
  const SegmentTicket second = d.Dispatch(to_b, after_a);
  EXPECT_NE(second, first);
  EXPECT_EQ(d.Dispatch(to_b, after_a), second);  // once per world
  ASSERT_TRUE(d.WaitDone(second));
  ASSERT_EQ(p.backends.path_requests.size(), 2u);
  const pb::SegmentSpec& spec1 = p.backends.path_requests[1];
  ASSERT_EQ(spec1.present_size(), 1);
  EXPECT_EQ(spec1.present(0).id(), "a");  // now at its put-down, not on the tray
  EXPECT_NE(spec1.present(0).pose().m(3), spec0.present(0).pose().m(3));

  // The streamed world advances with what is streamed.
  d.Streamed({NodeId::Start(), NodeId::Grasp(0, 0)});
  EXPECT_EQ(d.StreamedWorld().held(), 0);
  d.StreamedPutBack();
  EXPECT_EQ(d.StreamedWorld().held(), -1);
}

// Issue #15: a node's linear moves carry the pieces of their phase, and a planned line is reused
// only in the same world.
TEST(SegmentDispatcher, LinearMovesArePlannedInTheirWorldAndCachedPerWorld) {
  StagePlan p({"a", "b"});
  p.Solve(/*linear=*/true);
  const PlanContext ctx = p.ctx();
  SegmentDispatcher d(ctx, *p.graph);
  const Arc to_b{NodeId::Start(), NodeId::Grasp(1, 0)};
  const SegmentTicket first = d.Dispatch(to_b);
  ASSERT_TRUE(d.WaitDone(first));
  ASSERT_TRUE(d.DoneOk(first));
  ASSERT_EQ(first->linear.size(), 2u);
  ASSERT_EQ(p.backends.path_requests.size(), 3u);  // transfer, grasp_approach, grasp_retreat
  std::map<int, pb::SegmentSpec> by_kind;
  for (const auto& s : p.backends.path_requests) by_kind[s.kind()] = s;
  // The transfer to the pre-grasp pose has b as an obstacle; its approach and retreat do not.
  ASSERT_EQ(by_kind[pb::SEGMENT_KIND_TRANSFER].present_size(), 2);
  for (const int k : {pb::SEGMENT_KIND_GRASP_APPROACH, pb::SEGMENT_KIND_GRASP_RETREAT}) {
    ASSERT_EQ(by_kind[k].present_size(), 1) << k;
    EXPECT_EQ(by_kind[k].present(0).id(), "a") << k;
  }
  EXPECT_EQ(by_kind[pb::SEGMENT_KIND_GRASP_RETREAT].holding(), "box");
  // Another move into the same grasp in the same world: the lines are reused.
  const SegmentTicket again = d.Dispatch({NodeId::Grasp(0, 0), NodeId::Grasp(1, 0)});
  ASSERT_TRUE(d.WaitDone(again));
  EXPECT_EQ(p.backends.path_requests.size(), 4u);  // its transfer only
  // After a has been put down, the same grasp's lines are planned again, with a at its slot.
  WorldState after_a = d.StreamedWorld();
  after_a.Apply({NodeId::Start(), NodeId::Grasp(0, 0)});
  after_a.Apply({NodeId::Grasp(0, 0), NodeId::Putaway(0, 1)});
  const SegmentTicket later = d.Dispatch({NodeId::Putaway(0, 1), NodeId::Grasp(1, 0)}, after_a);
  ASSERT_TRUE(d.WaitDone(later));
  ASSERT_EQ(p.backends.path_requests.size(), 7u);
  const pb::SegmentSpec& line = p.backends.path_requests[5];
  EXPECT_EQ(line.kind(), pb::SEGMENT_KIND_GRASP_APPROACH);
  ASSERT_EQ(line.present_size(), 1);
  EXPECT_NE(line.present(0).pose().m(3), by_kind[pb::SEGMENT_KIND_GRASP_APPROACH].present(0).pose().m(3));
}

}  // namespace
}  // namespace cellplan::gateway::plan
