#include "gateway/plan/move_costs.h"

#include <gtest/gtest.h>

#include "common/motion/motion_time.h"
#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

pb::MoveTimeEstimate Est(pb::EstimateSource source, double t) {
  pb::MoveTimeEstimate e;
  e.set_source(source);
  e.set_time_s(t);
  return e;
}

TEST(MoveCosts, OneCallPerCollisionContextOverDistinctConfigs) {
  StagePlan p({"a", "b"});
  p.Solve();
  p.backends.estimate = [](const pb::JointConfig&, const pb::JointConfig& to, const std::string& h) {
    return Est(pb::ESTIMATE_ROADMAP, h.empty() ? 2.0 + to.q(0) : 7.0);
  };
  const PlanContext ctx = p.ctx();
  MoveCosts costs;
  const Arc to_a{NodeId::Start(), NodeId::Grasp(0, 0)};
  const Arc carry{NodeId::Grasp(0, 0), NodeId::Putaway(0, 0)};
  const Arc to_b{NodeId::Putaway(0, 0), NodeId::Grasp(1, 0)};
  EstimateReport r;
  ASSERT_TRUE(costs.Estimate(ctx, *p.graph, {to_a, carry, to_b, to_a}, Clock::time_point::max(), &r).ok());
  EXPECT_EQ(r.asked, 3u);
  EXPECT_EQ(r.estimated, 3u);
  ASSERT_EQ(p.backends.estimate_requests.size(), 2u);  // "" (the first move's), then "box"
  const pb::EstimateMovesRequest& empty = p.backends.estimate_requests[0];
  EXPECT_EQ(empty.holding(), "");
  EXPECT_EQ(empty.moves_size(), 2);
  EXPECT_EQ(empty.configs_size(), 4);  // start, grasp a, put-down a, grasp b: each once
  EXPECT_TRUE(empty.has_robot());
  EXPECT_TRUE(empty.has_cell());
  const pb::EstimateMovesRequest& held = p.backends.estimate_requests[1];
  EXPECT_EQ(held.holding(), "box");
  EXPECT_EQ(held.moves_size(), 1);
  EXPECT_EQ(held.configs_size(), 2);
  ASSERT_NE(costs.Find(carry), nullptr);
  EXPECT_DOUBLE_EQ(*costs.Find(carry), 7.0);
  ASSERT_NE(costs.Find(to_b), nullptr);
  EXPECT_DOUBLE_EQ(*costs.Find(to_b), 2.2);  // grasp b: q0 = 0.2
  EXPECT_EQ(costs.Find({NodeId::Start(), NodeId::Grasp(1, 0)}), nullptr);

  // Asked once per plan.
  ASSERT_TRUE(costs.Estimate(ctx, *p.graph, {to_a, carry}, Clock::time_point::max(), &r).ok());
  EXPECT_EQ(r.asked, 0u);
  EXPECT_EQ(p.backends.estimate_requests.size(), 2u);
}

// A move is estimated as the dispatcher plans it: from the retreat end of `from` to the approach
// start of `to`, not between the rest poses the linear moves join.
TEST(MoveCosts, EstimatesTheTransferBetweenTheLinearMovesEnds) {
  StagePlan p({"a"});
  ASSERT_TRUE(CheckInput(p.request, p.options, &p.input).ok());
  IkResult ik;
  ASSERT_TRUE(SolveIk(p.ctx(), p.input, [](const pb::WorkpieceSolution&) {}, &ik).ok());
  for (auto& sol : ik.solutions)
    for (auto* list : {sol.mutable_grasp(), sol.mutable_putaway()})
      for (auto& c : *list) {
        *c.mutable_approach_config() = c.config();
        c.mutable_approach_config()->set_q(0, c.config().q(0) + 0.1);
        *c.mutable_retreat_config() = c.config();
        c.mutable_retreat_config()->set_q(0, c.config().q(0) + 0.2);
      }
  p.graph.emplace(p.request.task(), p.input.types, std::move(ik.solutions));
  std::vector<std::pair<double, double>> asked;  // q0 of from, to
  p.backends.estimate = [&](const pb::JointConfig& from, const pb::JointConfig& to, const std::string&) {
    asked.emplace_back(from.q(0), to.q(0));
    return Est(pb::ESTIMATE_ROADMAP, 3.0);
  };
  const PlanContext ctx = p.ctx();
  MoveCosts costs;
  const NodeId g = NodeId::Grasp(0, 0), d = NodeId::Putaway(0, 0);
  EstimateReport r;
  ASSERT_TRUE(costs.Estimate(ctx, *p.graph, {{g, d}}, Clock::time_point::max(), &r).ok());
  ASSERT_EQ(asked.size(), 1u);
  EXPECT_DOUBLE_EQ(asked[0].first, p.graph->Config(g).q(0) + 0.2);   // grasp's retreat end
  EXPECT_DOUBLE_EQ(asked[0].second, p.graph->Config(d).q(0) + 0.1);  // put-down's approach start
  // The straight fallback costs the same transfer.
  const double straight = motion::MoveTime(
      [&] { kinematics::Joints q{}; for (int j = 0; j < 6; ++j) q[j] = p.graph->Exit(g).q(j); return q; }(),
      [&] { kinematics::Joints q{}; for (int j = 0; j < 6; ++j) q[j] = p.graph->Entry(d).q(j); return q; }(),
      p.input.robot.v_max, p.input.robot.a_max);
  EXPECT_DOUBLE_EQ(PathMotionTime(*p.graph, p.input, {g, d}, {}), straight);
}

TEST(MoveCosts, NoPathIsNotACostAndAnUnbuiltRoadmapIsAskedAgain) {
  StagePlan p({"a"});
  p.Solve();
  bool built = false;
  p.backends.estimate = [&](const pb::JointConfig&, const pb::JointConfig&, const std::string& h) {
    if (!h.empty()) return Est(pb::ESTIMATE_NO_PATH, 0);
    return built ? Est(pb::ESTIMATE_STRAIGHT, 1.5) : Est(pb::ESTIMATE_UNKNOWN, 0);
  };
  const PlanContext ctx = p.ctx();
  MoveCosts costs;
  const Arc to_a{NodeId::Start(), NodeId::Grasp(0, 0)};
  const Arc carry{NodeId::Grasp(0, 0), NodeId::Putaway(0, 0)};
  EstimateReport r;
  ASSERT_TRUE(costs.Estimate(ctx, *p.graph, {to_a, carry}, Clock::time_point::max(), &r).ok());
  EXPECT_TRUE(r.roadmap_unknown);
  EXPECT_EQ(r.no_path, 1u);
  EXPECT_EQ(r.estimated, 0u);
  EXPECT_EQ(costs.size(), 0u);
  built = true;
  ASSERT_TRUE(costs.Estimate(ctx, *p.graph, {to_a, carry}, Clock::time_point::max(), &r).ok());
  EXPECT_EQ(r.asked, 1u);  // the carry move's answer (no path) stands
  EXPECT_FALSE(r.roadmap_unknown);
  ASSERT_NE(costs.Find(to_a), nullptr);
  EXPECT_DOUBLE_EQ(*costs.Find(to_a), 1.5);
  EXPECT_EQ(costs.Find(carry), nullptr);
}

TEST(MoveCosts, WithoutEstimatesFromTheBackendsItFailsAndLearnsNothing) {
  StagePlan p({"a"});
  p.Solve();  // the fake answers UNIMPLEMENTED unless `estimate` is set
  const PlanContext ctx = p.ctx();
  MoveCosts costs;
  EstimateReport r;
  const Status s = costs.Estimate(ctx, *p.graph, {{NodeId::Start(), NodeId::Grasp(0, 0)}},
                                  Clock::time_point::max(), &r);
  EXPECT_EQ(s.code, StatusCode::kUnimplemented);
  EXPECT_EQ(costs.size(), 0u);
}

TEST(MoveCosts, PlannedDurationsWinOverEstimates) {
  StagePlan p({"a", "b"});
  p.Solve();
  p.backends.estimate = [](const pb::JointConfig&, const pb::JointConfig&, const std::string&) {
    return Est(pb::ESTIMATE_ROADMAP, 3.0);
  };
  const PlanContext ctx = p.ctx();
  MoveCosts costs;
  const Arc x{NodeId::Putaway(0, 0), NodeId::Grasp(1, 1)};
  const Arc y{NodeId::Putaway(0, 0), NodeId::Grasp(1, 0)};
  EstimateReport r;
  ASSERT_TRUE(costs.Estimate(ctx, *p.graph, {x, y}, Clock::time_point::max(), &r).ok());
  const auto with = costs.With({{x, 1.25}});
  ASSERT_EQ(with.size(), 2u);
  EXPECT_EQ(with[0].first, x);
  EXPECT_DOUBLE_EQ(with[0].second, 1.25);
  EXPECT_EQ(with[1].first, y);
  EXPECT_DOUBLE_EQ(with[1].second, 3.0);
}

TEST(MoveCosts, KeptCandidatesAreThePathsPlusTheFirstExtraOnes) {
  StagePlan p({"a", "b"});
  p.backends.extra_candidates = 2;  // 4 grasp candidates per workpiece, 2 put-downs
  p.Solve();
  const std::vector<NodeId> path{NodeId::Start(), NodeId::Grasp(0, 3), NodeId::Putaway(0, 1),
                                 NodeId::Grasp(1, 0), NodeId::Putaway(1, 0), NodeId::End()};
  const NodeSet excluded{NodeId::Grasp(0, 0)};
  const KeptCandidates none = KeepCandidates(*p.graph, path, {0, 1}, excluded, 0);
  EXPECT_EQ(none.grasp.at(0), (std::vector<uint32_t>{3}));
  EXPECT_EQ(none.putaway.at(0), (std::vector<uint32_t>{1}));
  const KeptCandidates one = KeepCandidates(*p.graph, path, {0, 1}, excluded, 1);
  EXPECT_EQ(one.grasp.at(0), (std::vector<uint32_t>{3, 1}));  // 0 is excluded
  EXPECT_EQ(one.grasp.at(1), (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(one.putaway.at(0), (std::vector<uint32_t>{1, 0}));

  // Two workpieces, one candidate each: 2 from the start, 2 carries, 2 between, 2 to the end.
  EXPECT_EQ(KeptMoves(NodeId::Start(), {0, 1}, none).size(), 8u);
  // Two candidates per stage: 4 + 8 + 8 + 4.
  EXPECT_EQ(KeptMoves(NodeId::Start(), {0, 1}, one).size(), 24u);
  const NodeSet out = LeftOut(*p.graph, {0, 1}, none);
  EXPECT_EQ(out.size(), 3u + 1u + 3u + 1u);
  EXPECT_FALSE(out.count(NodeId::Grasp(0, 3)));
  EXPECT_TRUE(out.count(NodeId::Grasp(0, 0)));
}

TEST(MoveCosts, PathMotionTimeTakesKnownCostsElseTheStraightMove) {
  StagePlan p({"a"});
  p.Solve();
  const std::vector<NodeId> path{NodeId::Start(), NodeId::Grasp(0, 0), NodeId::Putaway(0, 0),
                                 NodeId::End()};
  std::unordered_map<Arc, double, ArcHash> costs{{{path[1], path[2]}, 9.0}};
  const auto joints = [&](const NodeId& n) {
    kinematics::Joints q{};
    for (int j = 0; j < kinematics::kDof; ++j) q[j] = p.graph->Config(n).q(j);
    return q;
  };
  const auto straight = [&](const NodeId& a, const NodeId& b) {
    return motion::MoveTime(joints(a), joints(b), p.input.robot.v_max, p.input.robot.a_max);
  };
  EXPECT_NEAR(PathMotionTime(*p.graph, p.input, path, costs),
              straight(path[0], path[1]) + 9.0 + straight(path[2], path[3]), 1e-12);
}

}  // namespace
}  // namespace cellplan::gateway::plan

namespace cellplan::gateway::plan {
namespace {

TEST(MoveCosts, MovesLeftUnestimatedCostTheStraightMoveScaledAsTheEstimatedOnes) {
  StagePlan p({"a", "b"});
  p.Solve();
  const auto joints = [&](const NodeId& n) {
    kinematics::Joints q{};
    for (int j = 0; j < kinematics::kDof; ++j) q[j] = p.graph->Config(n).q(j);
    return q;
  };
  const auto straight = [&](const Arc& a) {
    return motion::MoveTime(joints(a.from), joints(a.to), p.input.robot.v_max, p.input.robot.a_max);
  };
  const Arc known_empty{NodeId::Putaway(0, 0), NodeId::Grasp(1, 0)};
  const Arc other_empty{NodeId::Putaway(0, 1), NodeId::Grasp(1, 1)};
  const Arc carry{NodeId::Grasp(0, 0), NodeId::Putaway(0, 0)};  // no carry known: scale 1
  const std::unordered_map<Arc, double, ArcHash> known{{known_empty, 1.5 * straight(known_empty)}};
  const auto out = ScaledStraight(*p.graph, p.input, {known_empty, other_empty, carry}, known);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].first, other_empty);
  EXPECT_NEAR(out[0].second, 1.5 * straight(other_empty), 1e-9);
  EXPECT_EQ(out[1].first, carry);
  EXPECT_NEAR(out[1].second, straight(carry), 1e-9);
}

}  // namespace
}  // namespace cellplan::gateway::plan
