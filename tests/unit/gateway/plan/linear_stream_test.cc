// A pick with approach and retreat as the stream emits it (issue #15): transfer, approach,
// retreat with the dwell as a hold at the grasp pose, kinds and holding per segment, the linear
// time in the summary, and a put-back down the grasp's retreat.
#include <gtest/gtest.h>

#include "gateway/plan/linear_moves.h"
#include "gateway/plan/trajectory_stream.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

pb::JointConfig Q(double a) {
  pb::JointConfig c;
  for (int j = 0; j < 6; ++j) c.add_q(j == 0 ? a : 0.0);
  return c;
}

pb::Segment Move(const pb::JointConfig& from, const pb::JointConfig& to, double s) {
  pb::Segment seg;
  seg.set_planner("linear");
  for (const auto* q : {&from, &to}) {
    auto* p = seg.add_points();
    p->set_t(q == &from ? 0.0 : s);
    *p->mutable_q() = q->q();
    p->mutable_qd()->Resize(6, 0.0);
    *seg.add_tcp_path() = pb::Pose();
  }
  return seg;
}

struct Fixture {
  Fixture() {
    task.mutable_start()->CopyFrom(Q(0));
    task.mutable_end()->CopyFrom(Q(0));
    task.set_grasp_dwell_s(0.25);
    task.set_putaway_dwell_s(0.5);
    auto* w = task.add_workpieces();
    w->set_id("a");
    for (auto* pose : {w->add_grasp_poses(), w->add_putaway_poses()})
      for (int m = 0; m < 16; ++m) pose->add_m(m % 5 == 0 ? 1.0 : 0.0);
    pb::WorkpieceSolution sol;
    sol.set_id("a");
    sol.set_feasible(true);
    auto* g = sol.add_grasp();
    *g->mutable_config() = Q(1.0);
    *g->mutable_approach_config() = Q(0.9);
    *g->mutable_retreat_config() = Q(1.1);
    auto* p = sol.add_putaway();
    *p->mutable_config() = Q(2.0);
    *p->mutable_approach_config() = Q(1.9);
    *p->mutable_retreat_config() = Q(2.1);
    graph.emplace(task, std::vector<std::string>{"box"}, std::vector<pb::WorkpieceSolution>{sol});
    input.start = input.end = kinematics::Joints::Zero();
  }
  // The move from -> to as the dispatcher plans it: the transfer and `to`'s linear moves.
  SegmentResult Planned(const NodeId& from, const NodeId& to) const {
    SegmentResult r;
    r.move = {from, to};
    r.segment = Move(graph->Exit(from), graph->Entry(to), 1.0);
    for (pb::SegmentKind k : LinearKinds(*graph, to)) {
      pb::SegmentSpec spec;
      FillLinearSpec(*graph, to, k, 0.25, &spec);
      r.linear.push_back({k, Move(spec.start(), spec.goal(), 0.2)});
    }
    return r;
  }
  pb::Task task;
  std::optional<PickGraph> graph;
  PlanInput input;
  std::vector<pb::PlanEvent> events;
  EventSink sink = [this](const pb::PlanEvent& e) { events.push_back(e); };
};

TEST(LinearStream, APickIsTransferApproachRetreatWithTheDwellAtThePose) {
  Fixture f;
  const PickGraph& g = *f.graph;
  const NodeId s = NodeId::Start(), gr = NodeId::Grasp(0, 0), pa = NodeId::Putaway(0, 0),
               e = NodeId::End();
  const std::vector<NodeId> path{s, gr, pa, e};
  const uint32_t count = SegmentCount(g, path, 3);
  EXPECT_EQ(count, 7u);
  TrajectoryStream stream(g, f.input, f.sink, Clock::now());
  stream.Emit(s, gr, f.Planned(s, gr), count);
  EXPECT_EQ(stream.holding(), 0);
  stream.Emit(gr, pa, f.Planned(gr, pa), count);
  stream.Emit(pa, e, f.Planned(pa, e), count);
  ASSERT_EQ(f.events.size(), 7u);
  const pb::SegmentKind kinds[] = {pb::SEGMENT_KIND_TRANSFER,     pb::SEGMENT_KIND_GRASP_APPROACH,
                                   pb::SEGMENT_KIND_GRASP_RETREAT, pb::SEGMENT_KIND_TRANSFER,
                                   pb::SEGMENT_KIND_PUT_APPROACH,  pb::SEGMENT_KIND_PUT_RETREAT,
                                   pb::SEGMENT_KIND_TRANSFER};
  const char* holding[] = {"", "", "a", "a", "a", "", ""};
  for (int k = 0; k < 7; ++k) {
    const auto& seg = f.events[k].segment();
    EXPECT_EQ(seg.index(), static_cast<uint32_t>(k));
    EXPECT_EQ(seg.count(), 7u);
    EXPECT_EQ(seg.kind(), kinds[k]) << k;
    EXPECT_EQ(seg.holding(), holding[k]) << k;
  }
  // Grasp retreat: the grasp dwell is a hold at its start (the gripper closes at the pose).
  const auto& retreat = f.events[2].segment().segment();
  ASSERT_EQ(retreat.points_size(), 3);
  EXPECT_DOUBLE_EQ(retreat.points(0).t(), 1.2);
  EXPECT_DOUBLE_EQ(retreat.points(1).t(), 1.45);
  EXPECT_EQ(retreat.tcp_path_size(), retreat.points_size());
  // The carry transfer holds nothing more: it starts right away.
  const auto& carry = f.events[3].segment().segment();
  ASSERT_EQ(carry.points_size(), 2);
  EXPECT_DOUBLE_EQ(carry.points(0).t(), 1.65);
  EXPECT_EQ(f.events[3].segment().from(), "grasp:a");
  EXPECT_EQ(f.events[4].segment().from(), "putaway:a");
  EXPECT_EQ(f.events[4].segment().to(), "putaway:a");
  stream.EmitSummary(SummaryInputs{});
  const auto& summary = f.events.back().summary();
  EXPECT_NEAR(summary.linear_motion_s(), 0.8, 1e-12);
  EXPECT_NEAR(summary.motion_time_s(), 3 * 1.0 + 4 * 0.2 + 0.25 + 0.5, 1e-12);
}

TEST(LinearStream, APutBackGoesDownTheRetreatAndUpAgain) {
  Fixture f;
  const PickGraph& g = *f.graph;
  const NodeId s = NodeId::Start(), gr = NodeId::Grasp(0, 0);
  TrajectoryStream stream(g, f.input, f.sink, Clock::now());
  const SegmentResult first = f.Planned(s, gr);
  stream.Emit(s, gr, first, 7);
  stream.PutBack(gr, "no put-down has a path", &first.linear[1].segment);
  ASSERT_EQ(f.events.size(), 5u);
  const auto& down = f.events[3].segment();
  const auto& up = f.events[4].segment();
  EXPECT_EQ(down.kind(), pb::SEGMENT_KIND_PUT_APPROACH);
  EXPECT_EQ(down.holding(), "a");
  EXPECT_EQ(up.kind(), pb::SEGMENT_KIND_PUT_RETREAT);
  EXPECT_EQ(up.holding(), "");
  // Down from the retreat end to the grasp configuration, the release dwell, up again.
  EXPECT_DOUBLE_EQ(down.segment().points(0).q(0), 1.1);
  EXPECT_DOUBLE_EQ(down.segment().points(1).q(0), 1.0);
  EXPECT_DOUBLE_EQ(up.segment().points(0).t(), down.segment().points(1).t());
  EXPECT_DOUBLE_EQ(up.segment().points(1).t() - up.segment().points(0).t(), 0.5);
  EXPECT_DOUBLE_EQ(up.segment().points(2).q(0), 1.1);
  EXPECT_EQ(stream.holding(), -1);
  stream.EmitSummary(SummaryInputs{});
  EXPECT_EQ(f.events.back().summary().status(), pb::PLAN_PARTIAL);
}

}  // namespace
}  // namespace cellplan::gateway::plan
