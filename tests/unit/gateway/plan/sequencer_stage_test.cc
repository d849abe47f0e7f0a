#include "gateway/plan/sequencer_stage.h"

#include <gtest/gtest.h>

#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

SequenceQuery Query(std::vector<int> remaining) {
  SequenceQuery q;
  q.remaining = std::move(remaining);
  return q;
}

TEST(SequencerStage, RequestLeavesExcludedCandidatesOutAndMapsIndicesBack) {
  StagePlan p({"a", "b"});
  p.Solve();
  const PlanContext ctx = p.ctx();
  SequenceQuery q = Query({0, 1});
  q.excluded.insert(NodeId::Grasp(0, 0));
  q.excluded.insert(NodeId::Putaway(1, 0));
  const SequenceCall call = BuildSequenceRequest(ctx, *p.graph, p.input, q);
  ASSERT_EQ(call.request.workpieces_size(), 2);
  EXPECT_EQ(call.request.workpieces(0).grasp_size(), 1);
  EXPECT_EQ(call.request.workpieces(1).putaway_size(), 1);
  EXPECT_EQ(call.sent.at(0).grasp, std::vector<uint32_t>{1});
  EXPECT_EQ(call.request.v_max_size(), 6);
  EXPECT_DOUBLE_EQ(call.request.time_budget_ms(), p.options.default_sequencing_budget_ms);

  // The fake orders in task order with the first candidates sent: graph grasp 1 of "a".
  SequenceChoice choice;
  SequencerStats stats;
  ASSERT_TRUE(ChooseSequence(ctx, *p.graph, p.input, q, &choice, &stats).ok());
  ASSERT_EQ(choice.path.size(), 6u);
  EXPECT_EQ(choice.path[0], NodeId::Start());
  EXPECT_EQ(choice.path[1], NodeId::Grasp(0, 1));
  EXPECT_EQ(choice.path[2], NodeId::Putaway(0, 0));
  EXPECT_EQ(choice.path[4], NodeId::Putaway(1, 1));
  EXPECT_EQ(choice.path[5], NodeId::End());
  EXPECT_EQ(choice.event.sequence().order_size(), 2);
  EXPECT_EQ(stats.solver, "fake-greedy");
  EXPECT_FALSE(stats.proven_optimal);  // the fake proves nothing; candidates were left out anyway
  EXPECT_GE(stats.ms, 0.0);
}

TEST(SequencerStage, ACommittedFirstPickComesFirstByItsGrasp) {
  StagePlan p({"a", "b", "c"});
  p.Solve();
  SequenceQuery q = Query({0, 1, 2});
  q.first = NodeId::Grasp(1, 1);
  const SequenceCall call = BuildSequenceRequest(p.ctx(), *p.graph, p.input, q);
  int before_b = 0;
  for (const auto& pr : call.request.precedence()) before_b += pr.before() == "b";
  EXPECT_EQ(before_b, 2);
  // START -> grasp 0 of b is forbidden, so only the pinned grasp starts the order.
  ASSERT_EQ(call.request.forbidden_size(), 1);
  EXPECT_EQ(call.request.forbidden(0).from().kind(), pb::SeqNode::START);
  EXPECT_EQ(call.request.forbidden(0).to().workpiece(), "b");
  EXPECT_EQ(call.request.forbidden(0).to().candidate(), 0u);
}

TEST(SequencerStage, ForbiddenMovesFromWhereThePrefixEndsLeaveTheStart) {
  StagePlan p({"a", "b"});
  p.Solve();
  SequenceQuery q = Query({1});
  q.at = NodeId::Putaway(0, 1);  // "a" was put down there
  q.forbidden = {{NodeId::Putaway(0, 1), NodeId::Grasp(1, 0)},   // from `at`: from START
                 {NodeId::Putaway(0, 0), NodeId::Grasp(1, 1)},   // from finished work: left out
                 {NodeId::Grasp(1, 0), NodeId::Putaway(1, 1)}};  // kept as it is
  const SequenceCall call = BuildSequenceRequest(p.ctx(), *p.graph, p.input, q);
  EXPECT_DOUBLE_EQ(call.request.start().q(0), p.graph->Config(q.at).q(0));
  ASSERT_EQ(call.request.forbidden_size(), 2);
  EXPECT_EQ(call.request.forbidden(0).from().kind(), pb::SeqNode::START);
  EXPECT_EQ(call.request.forbidden(1).from().kind(), pb::SeqNode::GRASP);
  EXPECT_EQ(call.request.forbidden(1).to().candidate(), 1u);
}

TEST(SequencerStage, AHeldWorkpieceComesFirstAndItsZeroMoveIsDropped) {
  StagePlan p({"a", "b"});
  p.Solve();
  SequenceQuery q = Query({0, 1});
  q.at = NodeId::Grasp(0, 1);
  q.held = 0;
  SequenceChoice choice;
  SequencerStats stats;
  ASSERT_TRUE(ChooseSequence(p.ctx(), *p.graph, p.input, q, &choice, &stats).ok());
  ASSERT_EQ(choice.path[1], q.at);
  ASSERT_TRUE(DropHeldZeroMove(&choice.path, q.at));
  EXPECT_EQ(choice.path[1].kind, pb::SeqNode::PUTAWAY);
  EXPECT_FALSE(DropHeldZeroMove(&choice.path, q.at));
}

TEST(SequencerStage, AnAnswerThatDoesNotFitIsInternal) {
  StagePlan p({"a", "b"});
  p.Solve();
  const SequenceQuery q = Query({0, 1});
  const SequenceCall call = BuildSequenceRequest(p.ctx(), *p.graph, p.input, q);
  pb::SequenceResponse r;
  r.add_order("a");
  r.add_grasp_index(0);
  r.add_putaway_index(0);
  SequenceChoice choice;
  EXPECT_EQ(DecodeSequenceResponse(r, call, *p.graph, p.input, q, &choice).code,
            StatusCode::kInternal);  // one of two
  r.add_order("a");
  r.add_grasp_index(0);
  r.add_putaway_index(0);
  EXPECT_EQ(DecodeSequenceResponse(r, call, *p.graph, p.input, q, &choice).code,
            StatusCode::kInternal);  // repeated
  r.set_order(1, "b");
  r.set_grasp_index(1, 5);
  EXPECT_EQ(DecodeSequenceResponse(r, call, *p.graph, p.input, q, &choice).code,
            StatusCode::kInternal);  // out of range
  r.set_grasp_index(1, 1);
  r.set_proven_optimal(true);
  ASSERT_TRUE(DecodeSequenceResponse(r, call, *p.graph, p.input, q, &choice).ok());
  EXPECT_EQ(choice.path[3], NodeId::Grasp(1, 1));
  EXPECT_TRUE(choice.proven_optimal);  // nothing was ruled out
}

}  // namespace
}  // namespace cellplan::gateway::plan
