#include "gateway/plan_orchestrator.h"

#include "tests/support/fake_backends.h"

#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

namespace cellplan::gateway {
namespace {

namespace pb = cellplan::v1;
using fake::At;
using fake::FakeBackends;
using fake::Q;
using fake::Request;

struct Events {
  std::vector<pb::PlanEvent> all;
  std::vector<pb::SegmentPlanned> segments;
  pb::PlanSummary summary;
  int ik_done = 0;
  int sequences = 0;
};

Events RunIt(const pb::PlanRequest& req, FakeBackends& fake, Status* status,
           Clock::time_point deadline = Clock::time_point::max(),
           const OrchestratorOptions& options = {}) {
  Events ev;
  *status = RunPlan(req, deadline, fake, [&](const pb::PlanEvent& e) {
    ev.all.push_back(e);
    if (e.has_segment()) ev.segments.push_back(e.segment());
    if (e.has_ik_done()) ev.ik_done++;
    if (e.has_sequence()) ev.sequences++;
    if (e.has_summary()) ev.summary = e.summary();
  }, options);
  return ev;
}

bool IsPutBack(const pb::SegmentPlanned& s) {
  return s.from() == s.to() && !s.holding().empty();
}

// Chained, in execution order, t running on, holding right.
// A put-back (grasp:X -> grasp:X holding X, right after the move to grasp:X, X unreachable)
// is allowed anywhere; it and the move to grasp:X are not counted in the 2N+1.
void ExpectWellFormed(const Events& ev, const pb::PlanRequest& req) {
  const auto& order = ev.summary.order();
  // Each put-back adds itself and the move to that grasp.
  size_t put_backs = 0;
  for (const auto& s : ev.segments) put_backs += IsPutBack(s);
  ASSERT_EQ(ev.segments.size() - 2 * put_backs, 2u * order.size() + 1);
  std::string prev_to = "start";
  double t = 0;
  std::vector<double> q = {req.task().start().q().begin(), req.task().start().q().end()};
  size_t m = 0;  // index among the segments that are not put-backs
  const size_t moves = ev.segments.size() - 2 * put_backs;
  for (size_t k = 0; k < ev.segments.size(); ++k) {
    const auto& s = ev.segments[k];
    EXPECT_EQ(s.index(), k);
    EXPECT_EQ(s.from(), prev_to);
    if (k + 1 < ev.segments.size() && IsPutBack(ev.segments[k + 1])) {
      EXPECT_EQ(s.to(), "grasp:" + ev.segments[k + 1].holding());
      EXPECT_EQ(s.holding(), "");
    } else if (IsPutBack(s)) {
      EXPECT_EQ(s.to(), "grasp:" + s.holding());
      EXPECT_EQ(s.segment().planner(), "put-back");
      bool reported = false;
      for (const auto& u : ev.summary.unreachable()) reported |= u.workpiece() == s.holding();
      EXPECT_TRUE(reported) << s.holding() << " was put back but is not reported unreachable";
      for (const auto& id : order) EXPECT_NE(id, s.holding());
    } else {
      const std::string want_to = m + 1 == moves ? "end"
                                  : m % 2 == 0   ? "grasp:" + order[m / 2]
                                                 : "putaway:" + order[m / 2];
      if (k > 0 && IsPutBack(ev.segments[k - 1])) {
        // After a put-back the next move leaves that grasp, with the gripper empty.
        EXPECT_EQ(m % 2, 0u);
      }
      EXPECT_EQ(s.to(), want_to);
      EXPECT_EQ(s.holding(), m % 2 == 1 && m + 1 < moves ? order[m / 2] : "");
      ++m;
    }
    ASSERT_GE(s.segment().points_size(), 2);
    EXPECT_DOUBLE_EQ(s.segment().points(0).t(), t);
    for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(s.segment().points(0).q(j), q[j]);
    for (int i = 1; i < s.segment().points_size(); ++i)
      EXPECT_GT(s.segment().points(i).t(), s.segment().points(i - 1).t());
    const auto& last = s.segment().points(s.segment().points_size() - 1);
    t = last.t();
    q.assign(last.q().begin(), last.q().end());
    prev_to = s.to();
  }
  EXPECT_DOUBLE_EQ(ev.summary.motion_time_s(), t);
  ASSERT_EQ(ev.summary.picks_size(), order.size());
  for (int i = 0; i < order.size(); ++i) EXPECT_EQ(ev.summary.picks(i).workpiece(), order[i]);
}

TEST(Orchestrator, StreamsEventsInOrderWithSegmentsInExecutionOrder) {
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_TRUE(ev.all.front().has_accepted());
  EXPECT_EQ(ev.all.front().accepted().workpieces(), 3u);
  EXPECT_TRUE(ev.all[1].has_ik_done());
  EXPECT_EQ(ev.ik_done, 3);
  EXPECT_EQ(fake.ik_calls.load(), 3);  // one call per workpiece
  EXPECT_TRUE(ev.all[4].has_sequence());
  EXPECT_TRUE(ev.all.back().has_summary());
  EXPECT_EQ(ev.summary.status(), pb::PLAN_OK);
  EXPECT_EQ(ev.summary.order_size(), 3);
  EXPECT_EQ(ev.summary.solver(), "fake-greedy");
  EXPECT_DOUBLE_EQ(ev.summary.motion_time_s(), 7.0);
  for (const auto& seg : ev.segments) EXPECT_EQ(seg.count(), 7u);
  ExpectWellFormed(ev, req);
  // The path service is told the workpiece TYPE held; plan events carry the workpiece id.
  int holding = 0;
  for (const auto& spec : fake.path_requests) holding += spec.holding() == "box";
  EXPECT_EQ(holding, 3);
  // The pick's pose is the task pose turned by the candidate's symmetry step (here 0).
  EXPECT_DOUBLE_EQ(ev.summary.picks(0).grasp_pose().m(3), 0.1);
  EXPECT_GT(ev.summary.timing().total_ms(), 0);
  EXPECT_GE(ev.summary.timing().first_segment_ms(), 0);
}

TEST(Orchestrator, UnreachableWorkpieceGivesPartialWithReason) {
  FakeBackends fake;
  auto req = Request({"a", "bad1", "c"});
  auto* p = req.mutable_task()->add_precedence();
  p->set_before("bad1");
  p->set_after("c");
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(ev.summary.status(), pb::PLAN_PARTIAL);
  ASSERT_EQ(ev.summary.unreachable_size(), 1);
  EXPECT_EQ(ev.summary.unreachable(0).workpiece(), "bad1");
  EXPECT_NE(ev.summary.unreachable(0).reason().find("out of reach"), std::string::npos);
  EXPECT_EQ(ev.summary.order_size(), 2);
  ExpectWellFormed(ev, req);
  ASSERT_EQ(fake.seq_requests.size(), 1u);
  EXPECT_EQ(fake.seq_requests[0].workpieces_size(), 2);
  EXPECT_EQ(fake.seq_requests[0].precedence_size(), 0);  // about a left-out workpiece
}

TEST(Orchestrator, FailedCarryMoveIsForbiddenAndTheRestResequenced) {
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  // b's carry move with grasp candidate 0 to put-down candidate 0 has no path.
  fake.fail_segment = [](const pb::SegmentSpec& spec) {
    return std::abs(spec.start().q(0) - 0.2) < 1e-9 && spec.start().q(2) == 0 &&
           std::abs(spec.goal().q(0) + 0.2) < 1e-9 && spec.goal().q(2) == 0;
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(ev.summary.status(), pb::PLAN_OK);
  EXPECT_EQ(ev.summary.resequence_rounds(), 1u);
  ExpectWellFormed(ev, req);
  ASSERT_EQ(fake.seq_requests.size(), 2u);
  const auto& second = fake.seq_requests[1];
  // The move to b's grasp was streamed before its carry move failed: the robot holds b there,
  // so the rest is re-sequenced from that grasp, b first with that same grasp.
  EXPECT_DOUBLE_EQ(second.start().q(0), 0.2);
  EXPECT_DOUBLE_EQ(second.start().q(1), -0.5);
  EXPECT_DOUBLE_EQ(second.start().q(2), 0.0);
  ASSERT_EQ(second.workpieces_size(), 2);
  EXPECT_EQ(second.workpieces(0).id(), "b");
  ASSERT_EQ(second.precedence_size(), 1);
  EXPECT_EQ(second.precedence(0).before(), "b");
  EXPECT_EQ(second.precedence(0).after(), "c");
  int failed_carry = 0, other_grasp = 0;
  for (const auto& f : second.forbidden()) {
    if (f.from().kind() == pb::SeqNode::GRASP && f.from().workpiece() == "b" &&
        f.from().candidate() == 0 && f.to().kind() == pb::SeqNode::PUTAWAY &&
        f.to().candidate() == 0)
      failed_carry++;
    if (f.from().kind() == pb::SeqNode::START && f.to().kind() == pb::SeqNode::GRASP &&
        f.to().workpiece() == "b" && f.to().candidate() == 1)
      other_grasp++;
  }
  EXPECT_EQ(failed_carry, 1);
  EXPECT_EQ(other_grasp, 1);
  EXPECT_EQ(second.forbidden_size(), 2);
  // Path-aware: moves planned so far come with their planned durations, only among what is left
  // (nothing of the finished a, not the failed carry move).
  for (const auto& c : second.arc_costs()) {
    EXPECT_NE(c.from().workpiece(), "a");
    EXPECT_NE(c.to().workpiece(), "a");
    EXPECT_GT(c.time_s(), 0);
    EXPECT_FALSE(c.from().kind() == pb::SeqNode::GRASP && c.from().workpiece() == "b" &&
                 c.from().candidate() == 0 && c.to().kind() == pb::SeqNode::PUTAWAY &&
                 c.to().candidate() == 0);
  }
  EXPECT_TRUE(fake.seq_requests[0].arc_costs().empty());  // nothing planned before the first
  EXPECT_EQ(ev.sequences, 2);
  // b keeps its grasp and gets the other put-down; no zero-length move is streamed.
  const auto& pick_b = ev.summary.picks(1);
  EXPECT_EQ(pick_b.workpiece(), "b");
  EXPECT_EQ(pick_b.grasp_config().q(2), 0.0);
  EXPECT_NE(pick_b.putaway_config().q(2), 0.0);
  EXPECT_EQ(ev.segments[3].from(), "grasp:b");
  EXPECT_EQ(ev.segments[3].to(), "putaway:b");
}

bool Is(const pb::JointConfig& q, double q0, double q1, double q2) {
  return std::abs(q.q(0) - q0) < 1e-9 && std::abs(q.q(1) - q1) < 1e-9 && std::abs(q.q(2) - q2) < 1e-9;
}

// b's carry move with grasp candidate 0 to put-down candidate 0.
bool IsCarryB00(const pb::SegmentSpec& spec) {
  return std::abs(spec.start().q(0) - 0.2) < 1e-9 && spec.start().q(2) == 0 &&
         std::abs(spec.goal().q(0) + 0.2) < 1e-9 && spec.goal().q(2) == 0;
}

int CountCarryB00(const FakeBackends& fake) {
  int n = 0;
  for (const auto& spec : fake.path_requests) n += IsCarryB00(spec);
  return n;
}

TEST(Orchestrator, BudgetSpentSegmentIsRetriedOnceWithMoreBudgetAndThenUsed) {
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  req.mutable_options()->set_segment_budget_ms(100);
  // The carry move needs more than 100 ms: found with the retry's larger budget.
  fake.segment_answer = [](const pb::PlanSegmentRequest& r, pb::SegmentOutcome* o) {
    if (IsCarryB00(r.segment()) && r.options().time_budget_ms() < 150)
      *o = pb::SEGMENT_NO_PATH_IN_BUDGET;
    return Status::Ok();
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(ev.summary.status(), pb::PLAN_OK);
  EXPECT_EQ(ev.summary.resequence_rounds(), 0u);  // not forbidden
  EXPECT_EQ(fake.seq_requests.size(), 1u);
  EXPECT_EQ(CountCarryB00(fake), 2);
  std::vector<double> budgets;
  for (size_t i = 0; i < fake.path_requests.size(); ++i)
    if (IsCarryB00(fake.path_requests[i])) budgets.push_back(fake.path_budgets[i]);
  ASSERT_EQ(budgets.size(), 2u);
  EXPECT_DOUBLE_EQ(budgets[0], 100);
  EXPECT_DOUBLE_EQ(budgets[1], 200);  // OrchestratorOptions::segment_retry_budget_factor
  EXPECT_EQ(ev.segments[3].from(), "grasp:b");
  EXPECT_EQ(ev.summary.picks(1).putaway_config().q(2), 0.0);  // the retried move was used
}

TEST(Orchestrator, BudgetSpentTwiceForbidsTheMoveAndDisconnectedIsNotRetried) {
  for (const pb::SegmentOutcome outcome : {pb::SEGMENT_NO_PATH_IN_BUDGET, pb::SEGMENT_DISCONNECTED,
                                           pb::SEGMENT_START_OR_GOAL_INVALID}) {
    SCOPED_TRACE(pb::SegmentOutcome_Name(outcome));
    FakeBackends fake;
    auto req = Request({"a", "b", "c"});
    fake.segment_answer = [outcome](const pb::PlanSegmentRequest& r, pb::SegmentOutcome* o) {
      if (IsCarryB00(r.segment())) *o = outcome;
      return Status::Ok();
    };
    Status s;
    Events ev = RunIt(req, fake, &s);
    ASSERT_TRUE(s.ok()) << s.ToString();
    EXPECT_EQ(ev.summary.status(), pb::PLAN_OK);
    EXPECT_EQ(ev.summary.resequence_rounds(), 1u);
    EXPECT_EQ(CountCarryB00(fake), outcome == pb::SEGMENT_NO_PATH_IN_BUDGET ? 2 : 1);
    ASSERT_EQ(fake.seq_requests.size(), 2u);
    EXPECT_NE(ev.summary.picks(1).putaway_config().q(2), 0.0);  // the other put-down
  }
}

TEST(Orchestrator, TransportErrorOfASegmentEndsThePlanInsteadOfForbiddingTheMove) {
  // DEADLINE_EXCEEDED as a status is the call's deadline, never "no path": it is not guessed at.
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  fake.segment_answer = [](const pb::PlanSegmentRequest& r, pb::SegmentOutcome*) {
    if (IsCarryB00(r.segment()))
      return Status{StatusCode::kDeadlineExceeded, "deadline exceeded waiting for PlanSegment", ""};
    return Status::Ok();
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  EXPECT_EQ(s.code, StatusCode::kDeadlineExceeded) << s.ToString();
  EXPECT_NE(s.message.find("path: "), std::string::npos) << s.message;
  EXPECT_EQ(fake.seq_requests.size(), 1u);  // no re-sequencing around it
  EXPECT_EQ(CountCarryB00(fake), 1);        // and no retry
  EXPECT_FALSE(ev.summary.has_timing());
}

TEST(Orchestrator, CandidateOutsideTheStartsComponentIsLeftOutBeforeAnyPathIsAsked) {
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  // Empty-handed, b's grasp candidate 0 lies in another part of the free space.
  fake.component_of = [](const pb::JointConfig& q, const std::string& holding) -> uint32_t {
    return holding.empty() && Is(q, 0.2, -0.5, 0.0) ? 2 : 1;
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(ev.summary.status(), pb::PLAN_OK);
  EXPECT_EQ(ev.summary.resequence_rounds(), 0u);
  EXPECT_EQ(ev.summary.connectivity_rounds(), 1u);
  ExpectWellFormed(ev, req);
  for (const auto& spec : fake.path_requests) EXPECT_FALSE(Is(spec.goal(), 0.2, -0.5, 0.0));
  ASSERT_EQ(fake.seq_requests.size(), 2u);
  // Left out of the request, not forbidden arc by arc; the first pick stays committed.
  EXPECT_EQ(fake.seq_requests[1].workpieces(1).id(), "b");
  EXPECT_EQ(fake.seq_requests[1].workpieces(1).grasp_size(), 1);
  EXPECT_EQ(fake.seq_requests[1].precedence_size(), 2);  // a before b, a before c
  EXPECT_EQ(ev.summary.picks(0).workpiece(), "a");
  EXPECT_EQ(ev.summary.picks(1).grasp_config().q(2), 0.1);
}

TEST(Orchestrator, CarryMoveBetweenComponentsIsForbiddenAndSegmentZeroStreamsMeanwhile) {
  FakeBackends fake;
  auto req = Request({"a", "b"});
  // Holding a box, a's put-down candidate 0 cannot be reached from its grasps.
  fake.component_of = [](const pb::JointConfig& q, const std::string& holding) -> uint32_t {
    return holding == "box" && Is(q, -0.1, 0.5, 0.0) ? 2 : 1;
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ExpectWellFormed(ev, req);
  EXPECT_EQ(ev.summary.connectivity_rounds(), 1u);
  EXPECT_EQ(ev.summary.resequence_rounds(), 0u);
  for (const auto& spec : fake.path_requests)
    EXPECT_FALSE(spec.holding() == "box" && Is(spec.goal(), -0.1, 0.5, 0.0));
  EXPECT_EQ(ev.summary.picks(0).workpiece(), "a");
  EXPECT_EQ(ev.summary.picks(0).grasp_config().q(2), 0.0);  // the committed first pick
  EXPECT_EQ(ev.summary.picks(0).putaway_config().q(2), 0.1);
  // Segment 0 went out before the order was chosen again.
  std::vector<char> kinds;
  for (const auto& e : ev.all)
    if (e.has_sequence() || e.has_segment()) kinds.push_back(e.has_sequence() ? 'q' : 's');
  ASSERT_GE(kinds.size(), 3u);
  EXPECT_EQ(std::string(kinds.begin(), kinds.begin() + 3), "qsq");
}

TEST(Orchestrator, LabelsOfDifferentlyBuiltRoadmapsAreNotCompared) {
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  // Every answer comes from another roadmap (replicas built with other options): the labels say
  // b's grasp 0 is elsewhere, but no two of them may be compared, so nothing is left out.
  fake.component_of = [](const pb::JointConfig& q, const std::string& holding) -> uint32_t {
    return holding.empty() && Is(q, 0.2, -0.5, 0.0) ? 2 : 1;
  };
  fake.fingerprint_of = [](int call) { return static_cast<uint64_t>(100 + call); };
  OrchestratorOptions options;
  options.locate_parallel_calls = 100;  // one call, so one roadmap, per configuration
  Status s;
  Events ev = RunIt(req, fake, &s, Clock::time_point::max(), options);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ExpectWellFormed(ev, req);
  EXPECT_EQ(ev.summary.connectivity_rounds(), 0u);
  EXPECT_EQ(fake.seq_requests.size(), 1u);
}

TEST(Orchestrator, RoadmapAdviceThatLeavesNoOrderIsTakenBack) {
  FakeBackends fake;
  auto req = Request({"a"});
  // Holding a box, a's grasps lie in components 1 and 2 and both put-downs in 3: taken at its
  // word, the roadmap leaves no carry move at all. Its advice gives way; the path planner (here:
  // every move has a path) decides.
  fake.component_of = [](const pb::JointConfig& q, const std::string& holding) -> uint32_t {
    if (holding.empty()) return 1;
    if (q.q(1) > 0) return 3;              // put-downs
    return q.q(2) == 0 ? 1 : 2;            // grasp 0, grasp 1
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ExpectWellFormed(ev, req);
  EXPECT_EQ(ev.summary.status(), pb::PLAN_OK);
  EXPECT_EQ(ev.summary.connectivity_rounds(), 1u);  // g0 -> p0 forbidden; g0 -> p1 taken back
  ASSERT_EQ(fake.seq_requests.size(), 3u);
  EXPECT_EQ(ev.summary.picks(0).grasp_config().q(2), 0.0);  // the committed first pick
  EXPECT_EQ(ev.summary.picks(0).putaway_config().q(2), 0.1);
}

TEST(Orchestrator, SegmentsAfterTheFirstArePlannedConcurrently) {
  FakeBackends fake;
  // Long enough that every job of the burst has started before the first ends, also under
  // ThreadSanitizer's slow thread start (20 ms gave 7 of 8 there).
  fake.path_delay = std::chrono::milliseconds(200);
  auto req = Request({"a", "b", "c", "d", "e"});
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ExpectWellFormed(ev, req);
  // Segment 0 alone, then the other ten at once (the pool must not run them one by one behind
  // the thread that planned segment 0).
  EXPECT_GE(fake.max_path_in_flight.load(), 8);
}

TEST(Orchestrator, FailedApproachForbidsTheArcFromTheStreamedPrefix) {
  FakeBackends fake;
  auto req = Request({"a", "b"});
  // a's put-down (candidate 0) to b's grasp candidate 0 has no path.
  fake.fail_segment = [](const pb::SegmentSpec& spec) {
    return std::abs(spec.start().q(0) + 0.1) < 1e-9 && spec.start().q(2) == 0 &&
           std::abs(spec.goal().q(0) - 0.2) < 1e-9 && spec.goal().q(2) == 0;
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ExpectWellFormed(ev, req);
  ASSERT_EQ(fake.seq_requests.size(), 2u);
  ASSERT_EQ(fake.seq_requests[1].forbidden_size(), 1);
  // The arc out of the prefix's last put-down becomes an arc out of the new START.
  EXPECT_EQ(fake.seq_requests[1].forbidden(0).from().kind(), pb::SeqNode::START);
  EXPECT_EQ(fake.seq_requests[1].forbidden(0).to().workpiece(), "b");
}

TEST(Orchestrator, EveryKnownFailureIsForbiddenWhenResequencing) {
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  // The carry moves of b and c (candidates 0 -> 0) both fail in the first round.
  fake.fail_segment = [](const pb::SegmentSpec& spec) {
    const double x = spec.start().q(0);
    return (std::abs(x - 0.2) < 1e-9 || std::abs(x - 0.3) < 1e-9) && spec.start().q(2) == 0 &&
           spec.goal().q(1) > 0 && spec.goal().q(2) == 0;
  };
  fake.hold_successes_until_failures = 2;
  OrchestratorOptions options;
  options.first_segment_alone = false;  // the fixed interleaving needs all segments in flight
  Status s;
  Events ev = RunIt(req, fake, &s, Clock::time_point::max(), options);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(ev.summary.status(), pb::PLAN_OK);
  ExpectWellFormed(ev, req);
  // Both failures are known before the second round (all segments were dispatched at once), so
  // one re-sequencing round suffices: b's and c's carry moves, and b's other grasp (b is held).
  ASSERT_EQ(fake.seq_requests.size(), 2u);
  EXPECT_EQ(fake.seq_requests[1].forbidden_size(), 3);
  EXPECT_EQ(ev.summary.resequence_rounds(), 1u);
}

TEST(Orchestrator, OutOfRoundsLeavesTheWorkpieceOutAsPartial) {
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  req.mutable_options()->set_max_resequence_rounds(1);
  // Nothing reaches b's put-downs.
  fake.fail_segment = [](const pb::SegmentSpec& spec) {
    return std::abs(spec.goal().q(0) + 0.2) < 1e-9;
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(ev.summary.status(), pb::PLAN_PARTIAL);
  ASSERT_EQ(ev.summary.unreachable_size(), 1);
  EXPECT_EQ(ev.summary.unreachable(0).workpiece(), "b");
  EXPECT_NE(ev.summary.unreachable(0).reason().find("no collision-free path"), std::string::npos);
  EXPECT_NE(ev.summary.unreachable(0).reason().find("put back"), std::string::npos);
  EXPECT_EQ(ev.summary.order_size(), 2);
  ExpectWellFormed(ev, req);
  // b was held when its carry moves failed: it is put back, then c is picked from there.
  ASSERT_EQ(ev.segments.size(), 7u);
  EXPECT_TRUE(IsPutBack(ev.segments[3]));
  EXPECT_EQ(ev.segments[4].from(), "grasp:b");
  EXPECT_EQ(ev.segments[4].to(), "grasp:c");
}

TEST(Orchestrator, DwellIsAHoldAndTimeRunsOn) {
  FakeBackends fake;
  auto req = Request({"a", "b"});
  req.mutable_task()->set_grasp_dwell_s(0.25);
  req.mutable_task()->set_putaway_dwell_s(0.5);
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ExpectWellFormed(ev, req);
  EXPECT_DOUBLE_EQ(ev.summary.motion_time_s(), 5 + 2 * 0.25 + 2 * 0.5);
  EXPECT_DOUBLE_EQ(ev.segments[1].segment().points(1).t() - ev.segments[1].segment().points(0).t(), 0.25);
  EXPECT_GE(ev.summary.motion_time_s(), ev.summary.sequence_motion_time_s());
}

TEST(Orchestrator, SegmentZeroIsStreamedBeforeTheFirstCarryMoveIsPlanned) {
  FakeBackends fake;
  auto req = Request({"a", "b"});
  std::mutex mu;
  std::condition_variable cv;
  bool segment0_seen = false, seen_before_carry_answered = false;
  // a's carry move answers only once segment 0 was streamed (or after 2 s, failing the test).
  fake.fail_segment = [&](const pb::SegmentSpec& spec) {
    if (std::abs(spec.goal().q(0) + 0.1) < 1e-9) {
      std::unique_lock<std::mutex> lock(mu);
      seen_before_carry_answered =
          cv.wait_for(lock, std::chrono::seconds(2), [&] { return segment0_seen; });
    }
    return false;
  };
  Events ev;
  Status s = RunPlan(req, Clock::time_point::max(), fake, [&](const pb::PlanEvent& e) {
    if (e.has_segment()) ev.segments.push_back(e.segment());
    if (e.has_summary()) ev.summary = e.summary();
    if (e.has_segment() && e.segment().index() == 0) {
      std::lock_guard<std::mutex> lock(mu);
      segment0_seen = true;
      cv.notify_all();
    }
  });
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_TRUE(seen_before_carry_answered);
  ExpectWellFormed(ev, req);
}

TEST(Orchestrator, SegmentZeroIsDispatchedAlone) {
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  std::atomic<int> in_flight{0}, max_with_first{0};
  std::atomic<bool> first_running{false};
  fake.fail_segment = [&](const pb::SegmentSpec& spec) {
    const bool first = spec.index() == 0;
    if (first) first_running = true;
    const int now = ++in_flight;
    if (first_running) max_with_first = std::max(max_with_first.load(), now);
    std::this_thread::sleep_for(std::chrono::milliseconds(first ? 20 : 1));
    --in_flight;
    if (first) first_running = false;
    return false;
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ExpectWellFormed(ev, req);
  EXPECT_EQ(max_with_first.load(), 1);
  ASSERT_GE(fake.path_requests.size(), 1u);
  EXPECT_EQ(fake.path_requests[0].index(), 0u);
  EXPECT_DOUBLE_EQ(fake.path_requests[0].start().q(0), 0.0);  // start -> a's grasp
  EXPECT_DOUBLE_EQ(fake.path_requests[0].goal().q(0), 0.1);
}

TEST(Orchestrator, HeldWorkpieceTriesEveryPutDownAtOnce) {
  FakeBackends fake;
  auto req = Request({"a", "b"});
  // a's carry move fails from grasp 0 to put-down 0 only; the sequencer (first candidates not
  // forbidden) would then need one round per put-down if they were not all tried at once.
  fake.fail_segment = [](const pb::SegmentSpec& spec) {
    return std::abs(spec.start().q(0) - 0.1) < 1e-9 && spec.start().q(1) < 0 &&
           std::abs(spec.goal().q(0) + 0.1) < 1e-9 && spec.goal().q(2) == 0;
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(ev.summary.status(), pb::PLAN_OK);
  ExpectWellFormed(ev, req);
  int carries_of_a = 0;
  for (const auto& spec : fake.path_requests)
    carries_of_a += std::abs(spec.start().q(0) - 0.1) < 1e-9 && spec.start().q(1) < 0 &&
                    std::abs(spec.goal().q(0) + 0.1) < 1e-9;
  EXPECT_EQ(carries_of_a, 2);  // the failed one, then the other put-down; nothing twice
  EXPECT_EQ(ev.summary.resequence_rounds(), 1u);
  EXPECT_EQ(ev.summary.picks(0).grasp_config().q(2), 0.0);
  EXPECT_NE(ev.summary.picks(0).putaway_config().q(2), 0.0);
}

TEST(Orchestrator, PutBackHoldsForTheGripperAndTimeRunsOn) {
  FakeBackends fake;
  auto req = Request({"a", "b", "c"});
  req.mutable_task()->set_grasp_dwell_s(0.25);
  req.mutable_task()->set_putaway_dwell_s(0.5);
  fake.fail_segment = [](const pb::SegmentSpec& spec) {
    return std::abs(spec.goal().q(0) + 0.2) < 1e-9;  // no put-down of b has a path
  };
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(ev.summary.status(), pb::PLAN_PARTIAL);
  ExpectWellFormed(ev, req);
  ASSERT_EQ(ev.segments.size(), 7u);
  const auto& back = ev.segments[3];
  ASSERT_TRUE(IsPutBack(back));
  EXPECT_EQ(back.holding(), "b");
  EXPECT_DOUBLE_EQ(back.segment().duration_s(), 0.75);  // close, then open again
  for (const auto& p : back.segment().points())
    for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(p.q(j), back.segment().points(0).q(j));
  // The next move leaves b's grasp at once: the dwell was spent in the put-back.
  EXPECT_EQ(ev.segments[4].segment().points_size(), 3);
  EXPECT_DOUBLE_EQ(ev.segments[4].segment().duration_s(), 1.0);
  // 6 moves of 1 s, 2 picks' dwell, the put-back.
  EXPECT_DOUBLE_EQ(ev.summary.motion_time_s(), 6 + 2 * 0.75 + 0.75);
}

TEST(Orchestrator, DeadlineIsPassedToEveryCall) {
  FakeBackends fake;
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  Status s;
  RunIt(Request({"a", "b"}), fake, &s, deadline);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_GT(fake.locate_calls.load(), 0);
  EXPECT_EQ(fake.deadlines.size(), 2u + 1u + 5u + static_cast<size_t>(fake.locate_calls.load()));
  for (auto d : fake.deadlines) EXPECT_EQ(d, deadline);
}

TEST(Orchestrator, WithoutSceneSupportEveryCallCarriesTheRobotAndCell) {
  FakeBackends fake;
  Status s;
  RunIt(Request({"a", "b"}), fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(fake.named_scene.load(), 0);
  EXPECT_EQ(fake.carried_scene.load(), 2 + 5 + fake.locate_calls.load());
}

TEST(Orchestrator, ARegisteredSceneIsNamedByHashInEveryCall) {
  FakeBackends fake;
  fake.scenes = true;
  Status s;
  RunIt(Request({"a", "b"}), fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(fake.registered.load(), 1);
  EXPECT_EQ(fake.unregistered.load(), 1);  // for the plan's duration only
  EXPECT_EQ(fake.carried_scene.load(), 0);
  EXPECT_EQ(fake.named_scene.load(), 2 + 5 + fake.locate_calls.load());
  // Turned off: carried as before.
  FakeBackends off;
  off.scenes = true;
  OrchestratorOptions o;
  o.scenes = false;
  RunIt(Request({"a", "b"}), off, &s, Clock::time_point::max(), o);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(off.registered.load(), 0);
  EXPECT_EQ(off.named_scene.load(), 0);
}

// The fake's calls through a cancellable view: CANCELLED once the flag is raised, also while a
// slow call is under way (as rpc::Client does).
class CancellableFake : public Backends {
 public:
  CancellableFake(FakeBackends& inner, const std::atomic<bool>* cancel) : inner_(inner), cancel_(cancel) {}
  Status SolveWorkpieces(const pb::SolveWorkpiecesRequest& r, pb::SolveWorkpiecesResponse* o,
                         Clock::time_point d) override {
    return Cut(inner_.SolveWorkpieces(r, o, d));
  }
  Status Sequence(const pb::SequenceRequest& r, pb::SequenceResponse* o, Clock::time_point d) override {
    return Cut(inner_.Sequence(r, o, d));
  }
  Status PlanSegment(const pb::PlanSegmentRequest& r, pb::PlanSegmentResponse* o,
                     Clock::time_point d) override {
    if (cancel_->load()) return Cut(Status::Ok());
    inner_.in_flight++;
    Status s = inner_.PlanSegment(r, o, d);
    inner_.in_flight--;
    return Cut(s);
  }
  Status LocateConfigs(const pb::LocateConfigsRequest& r, pb::LocateConfigsResponse* o,
                       Clock::time_point d) override {
    return Cut(inner_.LocateConfigs(r, o, d));
  }

 private:
  Status Cut(Status s) const {
    return cancel_->load() ? Status{StatusCode::kCancelled, "cancelled by the caller", ""} : s;
  }
  FakeBackends& inner_;
  const std::atomic<bool>* cancel_;
};

class FakeWithCancel : public FakeBackends {
 public:
  std::unique_ptr<Backends> WithCancel(const std::atomic<bool>* cancel) override {
    return std::make_unique<CancellableFake>(*this, cancel);
  }
};

TEST(Orchestrator, CancelStopsThePlanWithCancelledAndNoFurtherCalls) {
  FakeWithCancel fake;
  fake.path_delay = std::chrono::milliseconds(20);
  std::atomic<bool> cancel{false};
  Events ev;
  const Status s = RunPlan(Request({"a", "b", "c", "d"}), Clock::time_point::max(), fake,
                           [&](const pb::PlanEvent& e) {
                             ev.all.push_back(e);
                             if (e.has_segment()) cancel = true;  // the caller gives up
                           },
                           {}, &cancel);
  EXPECT_EQ(s.code, StatusCode::kCancelled) << s.ToString();
  EXPECT_NE(s.message.find("cancelled"), std::string::npos) << s.message;
  int segments = 0, summaries = 0;
  for (const auto& e : ev.all) {
    segments += e.has_segment();
    summaries += e.has_summary();
  }
  EXPECT_EQ(segments, 1);
  EXPECT_EQ(summaries, 0);
  EXPECT_EQ(fake.in_flight.load(), 0);  // nothing left running behind the plan
}

TEST(Orchestrator, PassedDeadlineFailsWithDeadlineExceeded) {
  FakeBackends fake;
  fake.fail_segment = [](const pb::SegmentSpec&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    return false;
  };
  Status s;
  RunIt(Request({"a", "b"}), fake, &s, Clock::now() + std::chrono::milliseconds(20));
  EXPECT_EQ(s.code, StatusCode::kDeadlineExceeded) << s.ToString();
}

TEST(Orchestrator, IkErrorNamesTheTaskField) {
  FakeBackends fake;
  fake.ik_error = [](const pb::WorkpieceRequest& w) {
    return w.id() == "c" ? InvalidArgument("workpieces[0].grasp_poses[0]", "not orthonormal")
                         : Status::Ok();
  };
  Status s;
  Events ev = RunIt(Request({"a", "b", "c"}), fake, &s);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field, "task.workpieces[2].grasp_poses[0]");
  EXPECT_FALSE(ev.all.back().has_summary());
}

TEST(Orchestrator, BadInputIsInvalidArgument) {
  FakeBackends fake;
  Status s;
  auto req = Request({"a", "a"});
  RunIt(req, fake, &s);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field, "task.workpieces[1].id");
  req = Request({"a"});
  req.mutable_task()->mutable_start()->add_q(1);
  RunIt(req, fake, &s);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field.rfind("task.start", 0), 0u) << s.field;
  req = Request({"a"});
  req.mutable_robot()->set_preset("ur99");
  RunIt(req, fake, &s);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(fake.ik_calls.load(), 0);
}

TEST(Orchestrator, SequencerGetsTheBestCandidatesOfEveryBranch) {
  FakeBackends fake;
  fake.extra_candidates = 30;
  auto req = Request({"a", "b"});
  Status s;
  OrchestratorOptions options;
  options.max_candidates = 5;
  Events ev;
  s = RunPlan(req, Clock::time_point::max(), fake, [&](const pb::PlanEvent& e) {
    // Reported as handed to the sequencer: 5 of the 32.
    if (e.has_ik_done()) EXPECT_EQ(e.ik_done().workpiece().grasp_size(), 5);
    if (e.has_segment()) ev.segments.push_back(e.segment());
    if (e.has_summary()) ev.summary = e.summary();
  }, options);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ExpectWellFormed(ev, req);
  ASSERT_EQ(fake.seq_requests.size(), 1u);
  const auto& w = fake.seq_requests[0].workpieces(0);
  ASSERT_EQ(w.grasp_size(), 5);
  EXPECT_EQ(w.putaway_size(), 2);
  // Branch 0: both near ones; branches 1, 2, 3: their nearest (k = 0, 1, 2), in IK order.
  const double x = 0.1;
  const double want[5] = {x, x, x + 1.0, x + 1.1, x + 1.2};
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(w.grasp(k).q(0), want[k], 1e-12) << k;
}

TEST(Orchestrator, OnlyCandidatesWithinHalfATurnOfTheStartReachTheSequencer) {
  FakeBackends fake;
  // The start is all zeros. Full-turn copies of shoulder..wrist 2 are unreachable from it; base and
  // wrist 3 copies are fine; exactly half a turn keeps only the principal value.
  fake.extra_grasp_configs = {
      {2 * M_PI, 0, 0, 0, 0, 2 * M_PI},  // base and wrist 3 turned: kept
      {0, 0, 0, 0, M_PI, 0},             // wrist 2 at +pi: kept (principal)
      {0, 0, 0, 0, -M_PI, 0},            // wrist 2 at -pi: the other copy, dropped
      {0, 0, 0, 2 * M_PI - 0.1, 0, 0},   // wrist 1 nearly a full turn: dropped
      {0, -2 * M_PI + 0.2, 0, 0, 0, 0},  // shoulder: dropped
  };
  auto req = Request({"a"});
  Events ev;
  Status s = RunPlan(req, Clock::time_point::max(), fake, [&](const pb::PlanEvent& e) {
    if (e.has_summary()) ev.summary = e.summary();
  });
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_EQ(fake.seq_requests.size(), 1u);
  const auto& w = fake.seq_requests[0].workpieces(0);
  ASSERT_EQ(w.grasp_size(), 4);  // the two near ones and the two kept copies
  EXPECT_NEAR(w.grasp(2).q(0), 2 * M_PI, 1e-12);
  EXPECT_NEAR(w.grasp(3).q(4), M_PI, 1e-12);

  // --any-turn hands over every copy.
  FakeBackends all;
  all.extra_grasp_configs = fake.extra_grasp_configs;
  OrchestratorOptions options;
  options.same_turn_as_start = false;
  s = RunPlan(req, Clock::time_point::max(), all, [](const pb::PlanEvent&) {}, options);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(all.seq_requests[0].workpieces(0).grasp_size(), 7);
}

TEST(Orchestrator, EmptyTaskIsOneMoveToTheEnd) {
  FakeBackends fake;
  auto req = Request({});
  Status s;
  Events ev = RunIt(req, fake, &s);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ExpectWellFormed(ev, req);
  EXPECT_EQ(ev.summary.status(), pb::PLAN_OK);
}

TEST(Orchestrator, ConcurrentPlansShareTheBackends) {
  FakeBackends fake;
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int i = 0; i < 6; ++i) {
    threads.emplace_back([&] {
      Status s;
      auto req = Request({"a", "b", "c", "d"});
      Events ev = RunIt(req, fake, &s);
      if (s.ok() && ev.summary.order_size() == 4 && ev.segments.size() == 9) ok++;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), 6);
}

}  // namespace
}  // namespace cellplan::gateway
