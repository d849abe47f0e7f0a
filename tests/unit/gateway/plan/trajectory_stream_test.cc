#include "gateway/plan/trajectory_stream.h"

#include <gtest/gtest.h>

#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

// A straight two-point move from -> to lasting `s`.
pb::Segment Move(const pb::JointConfig& from, const pb::JointConfig& to, double s) {
  pb::Segment seg;
  seg.set_planner("direct");
  for (const auto* q : {&from, &to}) {
    auto* p = seg.add_points();
    p->set_t(q == &from ? 0.0 : s);
    *p->mutable_q() = q->q();
  }
  return seg;
}

struct Streamed {
  std::vector<pb::PlanEvent> events;
  EventSink sink = [this](const pb::PlanEvent& e) { events.push_back(e); };
};

TEST(TrajectoryStream, DwellIsAHoldAtTheStartOfTheNextMoveAndTimeRunsOn) {
  StagePlan p({"a"});
  p.request.mutable_task()->set_grasp_dwell_s(0.25);
  p.request.mutable_task()->set_putaway_dwell_s(0.5);
  p.Solve();
  Streamed out;
  TrajectoryStream stream(*p.graph, p.input, out.sink, Clock::now());
  const PickGraph& g = *p.graph;
  const NodeId s = NodeId::Start(), gr = NodeId::Grasp(0, 1), pa = NodeId::Putaway(0, 0),
               e = NodeId::End();
  stream.Emit(s, gr, Move(g.Config(s), g.Config(gr), 1.0), 3);
  EXPECT_EQ(stream.holding(), 0);
  stream.Emit(gr, pa, Move(g.Config(gr), g.Config(pa), 2.0), 3);
  EXPECT_EQ(stream.holding(), -1);
  EXPECT_TRUE(stream.Finished(0));
  stream.Emit(pa, e, Move(g.Config(pa), g.Config(e), 1.0), 3);
  ASSERT_EQ(out.events.size(), 3u);
  const auto& carry = out.events[1].segment();
  EXPECT_EQ(carry.index(), 1u);
  EXPECT_EQ(carry.count(), 3u);
  EXPECT_EQ(carry.from(), "grasp:a");
  EXPECT_EQ(carry.holding(), "a");
  ASSERT_EQ(carry.segment().points_size(), 3);  // the grasp's hold, then the move
  EXPECT_DOUBLE_EQ(carry.segment().points(0).t(), 1.0);
  EXPECT_DOUBLE_EQ(carry.segment().points(1).t(), 1.25);
  EXPECT_DOUBLE_EQ(carry.segment().points(2).t(), 3.25);
  EXPECT_DOUBLE_EQ(carry.segment().duration_s(), 2.25);
  EXPECT_DOUBLE_EQ(out.events[2].segment().segment().points(2).t(), 4.75);

  stream.EmitSummary(SummaryInputs{});
  const auto& summary = out.events.back().summary();
  EXPECT_EQ(summary.status(), pb::PLAN_OK);
  EXPECT_DOUBLE_EQ(summary.motion_time_s(), 4.75);
  ASSERT_EQ(summary.picks_size(), 1);
  EXPECT_EQ(summary.order(0), "a");
  EXPECT_DOUBLE_EQ(summary.picks(0).grasp_config().q(2), 0.1);
  EXPECT_DOUBLE_EQ(summary.sequence_motion_time_s(), stream.SequenceTime());
  EXPECT_GT(stream.SequenceTime(), 0.75);  // the dwells and three moves
}

TEST(TrajectoryStream, PutBackHoldsForTheGripperAndReportsTheWorkpiece) {
  StagePlan p({"a", "b"});
  p.request.mutable_task()->set_grasp_dwell_s(0.25);
  p.request.mutable_task()->set_putaway_dwell_s(0.5);
  p.Solve();
  Streamed out;
  TrajectoryStream stream(*p.graph, p.input, out.sink, Clock::now());
  const NodeId gr = NodeId::Grasp(1, 0);
  stream.Emit(NodeId::Start(), gr,
              Move(p.graph->Config(NodeId::Start()), p.graph->Config(gr), 1.0), 5);
  stream.PutBack(gr, "no put-down has a path");
  EXPECT_EQ(stream.holding(), -1);
  EXPECT_TRUE(stream.Finished(1));
  const auto& back = out.events[1].segment();
  EXPECT_EQ(back.from(), "grasp:b");
  EXPECT_EQ(back.to(), "grasp:b");
  EXPECT_EQ(back.holding(), "b");
  EXPECT_EQ(back.segment().planner(), "put-back");
  EXPECT_DOUBLE_EQ(back.segment().duration_s(), 0.75);
  // The next move leaves the grasp with no second dwell: it was held during the put-back.
  const NodeId e = NodeId::End();
  stream.Emit(gr, e, Move(p.graph->Config(gr), p.graph->Config(e), 1.0), 5);
  EXPECT_DOUBLE_EQ(out.events[2].segment().segment().points(0).t(), 1.75);
  EXPECT_EQ(out.events[2].segment().segment().points_size(), 2);
  stream.Drop(1, "reported twice");  // once only
  stream.EmitSummary(SummaryInputs{});
  const auto& summary = out.events.back().summary();
  EXPECT_EQ(summary.status(), pb::PLAN_PARTIAL);
  ASSERT_EQ(summary.unreachable_size(), 1);
  EXPECT_EQ(summary.unreachable(0).reason(), "no put-down has a path");
}

}  // namespace
}  // namespace cellplan::gateway::plan
