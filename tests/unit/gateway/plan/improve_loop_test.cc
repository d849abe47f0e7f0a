#include "gateway/plan/improve_loop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <tuple>

#include "stage_fixture.h"

namespace cellplan::gateway::plan {
namespace {

namespace pb = cellplan::v1;

// A sequencer that honours arc_costs: every order of the workpieces and every candidate choice
// (precedence and forbidden moves respected), cost = the given move time, else the largest joint
// difference. Ties go to the first found (task order, first candidates).
Status BruteForceSequence(const pb::SequenceRequest& req, pb::SequenceResponse* resp) {
  using Key = std::tuple<int, std::string, uint32_t, int, std::string, uint32_t>;
  const auto key = [](const pb::SeqNode& a, const pb::SeqNode& b) {
    return Key{a.kind(), a.workpiece(), a.candidate(), b.kind(), b.workpiece(), b.candidate()};
  };
  std::map<Key, double> given;
  for (const auto& c : req.arc_costs()) given[key(c.from(), c.to())] = c.time_s();
  std::set<Key> forbidden;
  for (const auto& f : req.forbidden()) forbidden.insert(key(f.from(), f.to()));
  const auto node = [](pb::SeqNode::Kind k, const std::string& w = "", uint32_t c = 0) {
    pb::SeqNode n;
    n.set_kind(k);
    n.set_workpiece(w);
    n.set_candidate(c);
    return n;
  };
  const auto config = [&](const pb::SeqNode& n) -> const pb::JointConfig& {
    if (n.kind() == pb::SeqNode::START) return req.start();
    if (n.kind() == pb::SeqNode::END) return req.end();
    for (const auto& w : req.workpieces())
      if (w.id() == n.workpiece())
        return n.kind() == pb::SeqNode::GRASP ? w.grasp(n.candidate()) : w.putaway(n.candidate());
    throw std::runtime_error("unknown node");
  };
  const auto cost = [&](const pb::SeqNode& a, const pb::SeqNode& b) {
    const auto it = given.find(key(a, b));
    if (it != given.end()) return it->second;
    double d = 0;
    for (int j = 0; j < config(a).q_size(); ++j) d = std::max(d, std::abs(config(a).q(j) - config(b).q(j)));
    return d;
  };
  const int n = req.workpieces_size();
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  double best = INFINITY;
  std::vector<std::pair<uint32_t, uint32_t>> best_choice;
  std::vector<int> best_perm;
  do {
    bool ok = true;
    for (const auto& p : req.precedence()) {
      int bi = -1, ai = -1;
      for (int k = 0; k < n; ++k) {
        if (req.workpieces(perm[k]).id() == p.before()) bi = k;
        if (req.workpieces(perm[k]).id() == p.after()) ai = k;
      }
      ok = ok && bi < ai;
    }
    if (!ok) continue;
    // Every candidate choice: each workpiece's (grasp, put-down), as one counter.
    std::vector<std::pair<uint32_t, uint32_t>> ch(n, {0, 0});
    for (;;) {
      double t = 0;
      pb::SeqNode at = node(pb::SeqNode::START);
      bool allowed = true;
      for (int k = 0; k < n && allowed; ++k) {
        const auto& w = req.workpieces(perm[k]);
        const pb::SeqNode g = node(pb::SeqNode::GRASP, w.id(), ch[perm[k]].first);
        const pb::SeqNode p = node(pb::SeqNode::PUTAWAY, w.id(), ch[perm[k]].second);
        allowed = !forbidden.count(key(at, g)) && !forbidden.count(key(g, p));
        t += cost(at, g) + cost(g, p);
        at = p;
      }
      t += cost(at, node(pb::SeqNode::END));
      if (allowed && t < best - 1e-12) {
        best = t;
        best_perm = perm;
        best_choice = ch;
      }
      int k = 0;
      for (; k < n; ++k) {
        auto& [g, p] = ch[k];
        if (++p < static_cast<uint32_t>(req.workpieces(k).putaway_size())) break;
        p = 0;
        if (++g < static_cast<uint32_t>(req.workpieces(k).grasp_size())) break;
        g = 0;
      }
      if (k == n) break;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  if (best_perm.empty()) return {StatusCode::kFailedPrecondition, "no order", ""};
  for (int k = 0; k < n; ++k) {
    resp->add_order(req.workpieces(best_perm[k]).id());
    resp->add_grasp_index(best_choice[best_perm[k]].first);
    resp->add_putaway_index(best_choice[best_perm[k]].second);
  }
  resp->set_motion_time_s(best);
  resp->mutable_stats()->set_solver("test-brute-force");
  return Status::Ok();
}

// Estimates: the straight move's largest joint difference, except that every move from a's
// put-downs to b's grasps is a detour of 10 s.
pb::MoveTimeEstimate DetourFromAToB(const pb::JointConfig& from, const pb::JointConfig& to,
                                    const std::string&) {
  pb::MoveTimeEstimate e;
  double d = 0;
  for (int j = 0; j < from.q_size(); ++j) d = std::max(d, std::abs(from.q(j) - to.q(j)));
  const bool a_put = std::abs(from.q(0) + 0.1) < 1e-9 && from.q(1) > 0;
  const bool b_grasp = std::abs(to.q(0) - 0.2) < 1e-9 && to.q(1) < 0;
  e.set_source(a_put && b_grasp ? pb::ESTIMATE_ROADMAP : pb::ESTIMATE_STRAIGHT);
  e.set_time_s(a_put && b_grasp ? 10.0 : d);
  return e;
}

std::vector<int> Order(const SequenceChoice& c) {
  std::vector<int> out;
  for (const NodeId& n : c.path)
    if (n.kind == pb::SeqNode::GRASP) out.push_back(n.workpiece);
  return out;
}

struct Rounds : ::testing::Test {
  Rounds() : p({"a", "b", "c"}) {
    p.backends.sequence_answer = BruteForceSequence;
    p.backends.estimate = DetourFromAToB;
    p.Solve();
  }
  // The straight-line order with a pinned as the first pick.
  void ChooseFirst() {
    ctx.emplace(p.ctx());
    query.at = NodeId::Start();
    query.remaining = {0, 1, 2};
    SequencerStats stats;
    ASSERT_TRUE(ChooseSequence(*ctx, *p.graph, p.input, query, &first, &stats).ok());
    ASSERT_EQ(Order(first), (std::vector<int>{0, 1, 2}));
    query.first = first.path[1];
  }
  StagePlan p;
  std::optional<PlanContext> ctx;
  SequenceQuery query;
  SequenceChoice first;
};

TEST_F(Rounds, AnOrderFasterByTheEstimatesIsTakenAndTheRoundsStopWhenTheyGainNothing) {
  ChooseFirst();
  MoveCosts costs;
  SequencerStats stats;
  ImproveSettings settings;
  settings.until = Clock::now() + std::chrono::seconds(10);
  const ImproveResult r = Improve(*ctx, *p.graph, p.input, query, first, {}, settings, &costs, &stats);
  EXPECT_TRUE(r.changed);
  EXPECT_EQ(Order(r.choice), (std::vector<int>{0, 2, 1}));  // round the detour; a still first
  ASSERT_EQ(r.rounds.size(), 1u);
  EXPECT_GT(r.rounds[0].before_s(), r.rounds[0].after_s() + 8.0);  // the 10 s detour is gone
  EXPECT_GT(r.rounds[0].estimated_moves(), 0u);
  // Both candidates of every stage were kept in round 1: round 2 has nothing new to estimate.
  EXPECT_EQ(r.stopped, "no new move to estimate");
  EXPECT_TRUE(r.left_out.empty());
  // The sequencer was given the estimates, and kept the pinned first pick.
  const pb::SequenceRequest& last = p.backends.seq_requests.back();
  EXPECT_GT(last.arc_costs_size(), 0);
  EXPECT_EQ(r.choice.path[1], first.path[1]);
  EXPECT_GT(costs.size(), 0u);
}

TEST_F(Rounds, ABudgetThatHasRunOutRunsNoRound) {
  ChooseFirst();
  MoveCosts costs;
  SequencerStats stats;
  ImproveSettings settings;
  settings.until = Clock::now();
  const size_t calls = p.backends.seq_requests.size();
  const ImproveResult r = Improve(*ctx, *p.graph, p.input, query, first, {}, settings, &costs, &stats);
  EXPECT_FALSE(r.changed);
  EXPECT_TRUE(r.rounds.empty());
  EXPECT_EQ(p.backends.seq_requests.size(), calls);
  EXPECT_TRUE(p.backends.estimate_requests.empty());
}

TEST_F(Rounds, WithoutEstimatesNoRoundRunsAndTheOrderStands) {
  p.backends.estimate = nullptr;  // UNIMPLEMENTED
  ChooseFirst();
  MoveCosts costs;
  SequencerStats stats;
  ImproveSettings settings;
  settings.until = Clock::now() + std::chrono::seconds(10);
  const size_t calls = p.backends.seq_requests.size();
  const ImproveResult r = Improve(*ctx, *p.graph, p.input, query, first, {}, settings, &costs, &stats);
  EXPECT_FALSE(r.changed);
  EXPECT_TRUE(r.rounds.empty());
  EXPECT_EQ(p.backends.seq_requests.size(), calls);
}

TEST_F(Rounds, APlannedDurationOverridesAnEstimate) {
  ChooseFirst();
  MoveCosts costs;
  SequencerStats stats;
  ImproveSettings settings;
  settings.until = Clock::now() + std::chrono::seconds(10);
  // The detour a -> b was planned, and is fast after all: the straight-line order stands.
  std::vector<std::pair<Arc, double>> planned;
  for (uint32_t pc = 0; pc < 2; ++pc)
    for (uint32_t gc = 0; gc < 2; ++gc)
      planned.push_back({{NodeId::Putaway(0, pc), NodeId::Grasp(1, gc)}, 1.0});
  const ImproveResult r =
      Improve(*ctx, *p.graph, p.input, query, first, planned, settings, &costs, &stats);
  EXPECT_EQ(Order(r.choice), (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(r.rounds.size(), 1u);
  EXPECT_DOUBLE_EQ(r.rounds[0].before_s(), r.rounds[0].after_s());
  EXPECT_EQ(r.stopped, "gain below 0.50 %");
}

// The whole plan: segment 0 is the straight-line order's first pick, streamed as before; the
// rest follows the improved order, and the summary reports the rounds.
std::vector<std::string> PlannedOrder(const pb::PlanRequest& request, fake::FakeBackends& b,
                                      pb::PlanSummary* summary, std::string* first_to) {
  std::vector<std::string> order;
  const Status s = RunPlan(request, Clock::now() + std::chrono::seconds(30), b,
                           [&](const pb::PlanEvent& e) {
                             if (e.has_segment() && e.segment().index() == 0)
                               *first_to = e.segment().to();
                             if (e.has_summary()) *summary = e.summary();
                           });
  EXPECT_TRUE(s.ok()) << s.ToString();
  for (const auto& w : summary->order()) order.push_back(w);
  return order;
}

TEST(PathAwarePlan, TheImprovedOrderIsPlannedAfterTheFirstSegmentAndTheAbCanTurnItOff) {
  pb::PlanRequest request = fake::Request({"a", "b", "c"});
  {
    // Off by default (OrchestratorOptions::default_improve_budget_ms = 0): no estimates asked.
    fake::FakeBackends b;
    b.sequence_answer = BruteForceSequence;
    b.estimate = DetourFromAToB;
    pb::PlanSummary summary;
    std::string first_to;
    EXPECT_EQ(PlannedOrder(request, b, &summary, &first_to),
              (std::vector<std::string>{"a", "b", "c"}));
    EXPECT_TRUE(b.estimate_requests.empty());
  }
  request.mutable_options()->set_improve_budget_ms(5000);
  {
    fake::FakeBackends b;
    b.sequence_answer = BruteForceSequence;
    b.estimate = DetourFromAToB;
    pb::PlanSummary summary;
    std::string first_to;
    EXPECT_EQ(PlannedOrder(request, b, &summary, &first_to),
              (std::vector<std::string>{"a", "c", "b"}));
    EXPECT_EQ(first_to, "grasp:a");
    ASSERT_GE(summary.improve_rounds_size(), 1);
    EXPECT_LT(summary.improve_rounds(0).after_s(), summary.improve_rounds(0).before_s());
    EXPECT_NEAR(b.path_requests.front().goal().q(0), 0.1, 1e-9);  // segment 0 (to a) went first
    EXPECT_FALSE(b.estimate_requests.empty());
  }
  {
    request.mutable_options()->set_straight_line_sequencing(true);
    fake::FakeBackends b;
    b.sequence_answer = BruteForceSequence;
    b.estimate = DetourFromAToB;
    pb::PlanSummary summary;
    std::string first_to;
    EXPECT_EQ(PlannedOrder(request, b, &summary, &first_to),
              (std::vector<std::string>{"a", "b", "c"}));
    EXPECT_EQ(summary.improve_rounds_size(), 0);
    EXPECT_TRUE(b.estimate_requests.empty());
    for (const auto& r : b.seq_requests) EXPECT_EQ(r.arc_costs_size(), 0);
  }
}

}  // namespace
}  // namespace cellplan::gateway::plan
