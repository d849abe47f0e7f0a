#include "gateway/plan/connectivity_advisor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

bool Is(const pb::JointConfig& q, double q0, double q1, double q2) {
  return std::abs(q.q(0) - q0) < 1e-9 && std::abs(q.q(1) - q1) < 1e-9 && std::abs(q.q(2) - q2) < 1e-9;
}

const auto kNothingCovered = [](const Arc&) { return false; };

std::vector<NodeId> Path(std::initializer_list<NodeId> nodes) { return nodes; }

TEST(ConnectivityAdvisor, ACandidateOutsideTheStartsComponentIsLeftOut) {
  StagePlan p({"a", "b"});
  p.Solve();
  // Empty-handed, grasp 0 of "a" (q = 0.1, -0.5, 0) lies in component 2, everything else in 1.
  p.backends.component_of = [](const pb::JointConfig& q, const std::string& holding) {
    return holding.empty() && Is(q, 0.1, -0.5, 0.0) ? 2u : 1u;
  };
  const PlanContext ctx = p.ctx();
  ConnectivityAdvisor advisor;
  const auto path = Path({NodeId::Start(), NodeId::Grasp(0, 0), NodeId::Putaway(0, 0),
                          NodeId::Grasp(1, 0), NodeId::Putaway(1, 0), NodeId::End()});
  const Advice advice = advisor.Check(ctx, *p.graph, path, std::nullopt, {}, kNothingCovered);
  EXPECT_TRUE(advice.changed);
  EXPECT_EQ(advice.excluded, 1u);
  EXPECT_EQ(advice.forbidden, 0u);
  EXPECT_TRUE(advisor.rules().excluded.count(NodeId::Grasp(0, 0)));
  EXPECT_EQ(advisor.ComponentOf(NodeId::Start(), ""), 1u);
  EXPECT_EQ(advisor.ComponentOf(NodeId::Grasp(0, 0), ""), 2u);

  // Each placement is located once per plan.
  const int calls = p.backends.locate_calls.load();
  advisor.Check(ctx, *p.graph, path, std::nullopt, {}, kNothingCovered);
  EXPECT_EQ(p.backends.locate_calls.load(), calls);

  // A pinned grasp is never left out.
  ConnectivityAdvisor pinned;
  EXPECT_FALSE(pinned.Check(ctx, *p.graph, path, NodeId::Grasp(0, 0), {}, kNothingCovered).changed);
}

TEST(ConnectivityAdvisor, ACarryMoveBetweenComponentsIsForbiddenOnce) {
  StagePlan p({"a"});
  p.Solve();
  // Holding the box, put-down 0 of "a" (q = -0.1, 0.5, 0) lies apart.
  p.backends.component_of = [](const pb::JointConfig& q, const std::string& holding) {
    return holding == "box" && Is(q, -0.1, 0.5, 0.0) ? 3u : 1u;
  };
  const PlanContext ctx = p.ctx();
  ConnectivityAdvisor advisor;
  const auto path = Path({NodeId::Start(), NodeId::Grasp(0, 0), NodeId::Putaway(0, 0), NodeId::End()});
  const Arc carry{NodeId::Grasp(0, 0), NodeId::Putaway(0, 0)};
  Advice advice = advisor.Check(ctx, *p.graph, path, std::nullopt, {}, kNothingCovered);
  EXPECT_EQ(advice.forbidden, 1u);
  ASSERT_EQ(advisor.rules().forbidden.size(), 1u);
  EXPECT_EQ(advisor.rules().forbidden[0], carry);
  EXPECT_FALSE(advisor.Check(ctx, *p.graph, path, std::nullopt, {}, kNothingCovered).changed);
  // Already a verdict of the path planner: not forbidden twice.
  ConnectivityAdvisor fresh;
  EXPECT_FALSE(fresh.Check(ctx, *p.graph, path, std::nullopt, {carry}, kNothingCovered).changed);
  // A move already dispatched needs no advice.
  ConnectivityAdvisor covered;
  EXPECT_FALSE(covered.Check(ctx, *p.graph, path, std::nullopt, {},
                             [&](const Arc& a) { return a == carry; }).changed);
}

TEST(ConnectivityAdvisor, AnIncompleteRoadmapSaysNothing) {
  StagePlan p({"a"});
  p.Solve();  // the fake's roadmap is incomplete unless component_of is set
  const PlanContext ctx = p.ctx();
  ConnectivityAdvisor advisor;
  const auto path = Path({NodeId::Start(), NodeId::Grasp(0, 0), NodeId::Putaway(0, 0), NodeId::End()});
  EXPECT_FALSE(advisor.Check(ctx, *p.graph, path, std::nullopt, {}, kNothingCovered).changed);
  EXPECT_EQ(advisor.ComponentOf(NodeId::Start(), ""), 0u);
  EXPECT_GT(p.backends.locate_calls.load(), 0);
}

TEST(ConnectivityAdvisor, ChooseConnectedTakesBackTheRoundThatLeavesNoOrder) {
  StagePlan p({"a"});
  p.Solve();
  // Holding the box, no put-down is in the grasps' component: every carry move is ruled out
  // in turn until none is left; the last round is taken back.
  p.backends.component_of = [](const pb::JointConfig& q, const std::string& holding) {
    return holding == "box" && q.q(1) > 0 ? 3u : 1u;
  };
  const PlanContext ctx = p.ctx();
  SequenceQuery base;
  base.remaining = {0};
  SequenceChoice first;
  SequencerStats stats;
  ASSERT_TRUE(ChooseSequence(ctx, *p.graph, p.input, base, &first, &stats).ok());
  const ConnectivityAdvisor before;
  ConnectedChoice c = ChooseConnected(ctx, *p.graph, p.input, before, base, {}, first, stats,
                                      kNothingCovered);
  EXPECT_TRUE(c.changed);
  EXPECT_EQ(c.rounds, 3u);
  EXPECT_EQ(c.advisor.rules().forbidden.size(), 3u);
  EXPECT_TRUE(before.rules().forbidden.empty());  // the caller's copy is untouched
  ASSERT_EQ(c.choice.path.size(), 4u);
  EXPECT_EQ(c.choice.path[1], NodeId::Grasp(0, 1));
  EXPECT_EQ(c.choice.path[2], NodeId::Putaway(0, 1));
  EXPECT_EQ(p.backends.seq_requests.size(), 5u);  // the first order and four rounds
  EXPECT_GT(c.stats.ms, stats.ms);
}

TEST(ConnectivityAdvisor, ChooseConnectedStopsWhenAskedTo) {
  StagePlan p({"a"});
  p.Solve();
  p.backends.component_of = [](const pb::JointConfig& q, const std::string& holding) {
    return holding == "box" && q.q(1) > 0 ? 3u : 1u;
  };
  const PlanContext ctx = p.ctx();
  SequenceQuery base;
  base.remaining = {0};
  SequenceChoice first;
  SequencerStats stats;
  ASSERT_TRUE(ChooseSequence(ctx, *p.graph, p.input, base, &first, &stats).ok());
  const std::atomic<bool> stop{true};
  ConnectedChoice c = ChooseConnected(ctx, *p.graph, p.input, ConnectivityAdvisor(), base, {},
                                      first, stats, kNothingCovered, &stop);
  EXPECT_FALSE(c.changed);
  EXPECT_EQ(c.choice.path, first.path);
}

}  // namespace
}  // namespace cellplan::gateway::plan
