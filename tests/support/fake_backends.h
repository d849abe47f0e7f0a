#pragma once
// In-process stand-ins for the three services, for the gateway's orchestrator and stage tests,
// and the small request builders those tests share.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gateway/plan_orchestrator.h"

namespace cellplan::gateway::fake {

namespace pb = cellplan::v1;

inline pb::JointConfig Q(double a, double b = 0, double c = 0) {
  pb::JointConfig q;
  for (double v : {a, b, c, 0.0, 0.0, 0.0}) q.add_q(v);
  return q;
}

// In-process stand-ins for the three services. IK: two candidates per pose (a workpiece whose id
// starts with "bad" is unreachable); sequencing: task order (precedence respected), first
// candidates not forbidden; path: a straight 1 s move, later segments answering sooner.
class FakeBackends : public Backends {
 public:
  std::function<bool(const pb::SegmentSpec&)> fail_segment = [](const pb::SegmentSpec&) {
    return false;
  };
  // Overrides fail_segment/fail_outcome when set: the outcome of a whole request (PLANNED to
  // succeed), or a non-OK status for a transport error.
  std::function<Status(const pb::PlanSegmentRequest&, pb::SegmentOutcome*)> segment_answer;
  std::function<Status(const pb::WorkpieceRequest&)> ik_error;
  // Overrides the task-order sequencer when set (recorded in seq_requests all the same).
  std::function<Status(const pb::SequenceRequest&, pb::SequenceResponse*)> sequence_answer;
  // The outcome of a failing segment: a verdict the gateway does not retry, unless a test says.
  pb::SegmentOutcome fail_outcome = pb::SEGMENT_DISCONNECTED;
  int extra_candidates = 0;
  std::vector<std::vector<double>> extra_grasp_configs;  // added as-is to every workpiece
  int hold_successes_until_failures = 0;
  std::atomic<int> failures_returned{0};  // more grasp candidates per workpiece, on branches 1..

  // Scenes: off unless a test turns them on.
  bool scenes = false;
  std::atomic<int> registered{0}, unregistered{0};
  std::atomic<int> carried_scene{0}, named_scene{0};  // requests with robot+cell / scene_hash only
  bool RegisterScene(const std::string& hash, const pb::RobotModel&, const pb::CellModel&) override {
    if (!scenes) return false;
    EXPECT_EQ(hash.size(), 16u);
    registered++;
    return true;
  }
  void UnregisterScene(const std::string&) override { unregistered++; }
  template <class Req>
  void CountScene(const Req& r) {
    if (r.has_robot() && r.has_cell() && r.scene_hash().empty()) carried_scene++;
    if (!r.has_robot() && !r.has_cell() && r.scene_hash().size() == 16) named_scene++;
  }

  Status SolveWorkpieces(const pb::SolveWorkpiecesRequest& req, pb::SolveWorkpiecesResponse* resp,
                         Clock::time_point deadline) override {
    Record(deadline);
    CountScene(req);
    ik_calls++;
    for (const auto& w : req.workpieces()) {
      if (ik_error) {
        Status s = ik_error(w);
        if (!s.ok()) return s;
      }
      auto* s = resp->add_workpieces();
      s->set_id(w.id());
      if (w.id().rfind("bad", 0) == 0) {
        s->set_feasible(false);
        s->set_reason("no grasp configuration: out of reach");
        continue;
      }
      s->set_feasible(true);
      const double x = w.grasp_poses(0).m(3), px = w.putaway_poses(0).m(3);
      for (uint32_t c = 0; c < 2; ++c) {
        auto* g = s->add_grasp();
        *g->mutable_config() = Q(x, -0.5, 0.1 * c);
        g->set_symmetry_step(c);
        auto* p = s->add_putaway();
        *p->mutable_config() = Q(px, 0.5, 0.1 * c);
        p->set_symmetry_step(c);
      }
      for (const auto& q : extra_grasp_configs) {
        auto* g = s->add_grasp();
        for (double v : q) g->mutable_config()->add_q(v);
        g->set_branch(7);
      }
      for (int k = 0; k < extra_candidates; ++k) {  // farther from the start as k grows
        auto* g = s->add_grasp();
        *g->mutable_config() = Q(x + 1.0 + 0.1 * k, -0.5, 0.0);
        g->set_branch(1 + k % 3);
      }
    }
    return Status::Ok();
  }

  Status Sequence(const pb::SequenceRequest& req, pb::SequenceResponse* resp,
                  Clock::time_point deadline) override {
    Record(deadline);
    {
      std::lock_guard<std::mutex> lock(mu);
      seq_requests.push_back(req);
    }
    if (sequence_answer) return sequence_answer(req, resp);
    auto forbidden = [&](pb::SeqNode::Kind fk, const std::string& fw, uint32_t fc,
                         pb::SeqNode::Kind tk, const std::string& tw, uint32_t tc) {
      for (const auto& a : req.forbidden()) {
        bool from = a.from().kind() == fk &&
                    (fk == pb::SeqNode::START || (a.from().workpiece() == fw && a.from().candidate() == fc));
        bool to = a.to().kind() == tk &&
                  (tk == pb::SeqNode::END || (a.to().workpiece() == tw && a.to().candidate() == tc));
        if (from && to) return true;
      }
      return false;
    };
    // Precedence: repeatedly take the first workpiece with no unplaced predecessor.
    std::vector<const pb::SeqWorkpiece*> todo;
    for (const auto& w : req.workpieces()) todo.push_back(&w);
    pb::SeqNode::Kind pk = pb::SeqNode::START;
    std::string pw;
    uint32_t pc = 0;
    while (!todo.empty()) {
      auto it = std::find_if(todo.begin(), todo.end(), [&](const pb::SeqWorkpiece* w) {
        for (const auto& p : req.precedence())
          if (p.after() == w->id())
            for (auto* o : todo)
              if (o->id() == p.before()) return false;
        return true;
      });
      if (it == todo.end()) return {StatusCode::kFailedPrecondition, "precedence cycle", "precedence"};
      const auto* w = *it;
      todo.erase(it);
      bool found = false;
      for (uint32_t g = 0; g < static_cast<uint32_t>(w->grasp_size()) && !found; ++g) {
        if (forbidden(pk, pw, pc, pb::SeqNode::GRASP, w->id(), g)) continue;
        for (uint32_t p = 0; p < static_cast<uint32_t>(w->putaway_size()) && !found; ++p) {
          if (forbidden(pb::SeqNode::GRASP, w->id(), g, pb::SeqNode::PUTAWAY, w->id(), p)) continue;
          if (todo.empty() && forbidden(pb::SeqNode::PUTAWAY, w->id(), p, pb::SeqNode::END, "", 0))
            continue;
          resp->add_order(w->id());
          resp->add_grasp_index(g);
          resp->add_putaway_index(p);
          pk = pb::SeqNode::PUTAWAY;
          pw = w->id();
          pc = p;
          found = true;
        }
      }
      if (!found) return {StatusCode::kFailedPrecondition, "every choice is forbidden", ""};
    }
    resp->set_motion_time_s(1.0);
    resp->mutable_stats()->set_solver("fake-greedy");
    return Status::Ok();
  }

  Status PlanSegment(const pb::PlanSegmentRequest& req, pb::PlanSegmentResponse* resp,
                     Clock::time_point deadline) override {
    Record(deadline);
    CountScene(req);
    const auto& spec = req.segment();
    {
      std::lock_guard<std::mutex> lock(mu);
      path_requests.push_back(spec);
      path_budgets.push_back(req.options().time_budget_ms());
    }
    const int now_in_flight = ++path_in_flight;
    for (int seen = max_path_in_flight.load(); now_in_flight > seen &&
                                               !max_path_in_flight.compare_exchange_weak(seen, now_in_flight);) {
    }
    struct Leave {
      std::atomic<int>& n;
      ~Leave() { --n; }
    } leave{path_in_flight};
    std::this_thread::sleep_for(path_delay);
    // Later dispatches answer first, so the gateway must re-order.
    std::this_thread::sleep_for(std::chrono::microseconds(300 * std::max(0, 12 - int(spec.index()))));
    if (segment_answer) {
      pb::SegmentOutcome o = pb::SEGMENT_PLANNED;
      const Status st = segment_answer(req, &o);
      if (!st.ok()) return st;
      if (o != pb::SEGMENT_PLANNED) {
        failures_returned++;
        resp->set_outcome(o);
        resp->set_detail("no path within " + std::to_string(req.options().time_budget_ms()) + " ms");
        return Status::Ok();
      }
    } else if (fail_segment(spec)) {
      failures_returned++;
      resp->set_outcome(fail_outcome);
      resp->set_detail("no path: tried direct:blocked(forearm/post)");
      return Status::Ok();
    }
    // Optionally, successes wait until so many failures have been answered (a fixed interleaving).
    for (int i = 0; i < 2000 && failures_returned.load() < hold_successes_until_failures; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    // ... and a little longer, so the gateway has recorded those failures too.
    if (hold_successes_until_failures > 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    resp->set_outcome(pb::SEGMENT_PLANNED);
    auto* seg = resp->mutable_segment();
    seg->set_planner("direct");
    for (int i = 0; i <= 2; ++i) {
      auto* p = seg->add_points();
      p->set_t(0.5 * i);
      for (int j = 0; j < 6; ++j) {
        p->add_q(spec.start().q(j) + (spec.goal().q(j) - spec.start().q(j)) * i / 2.0);
        p->add_qd(0);
      }
    }
    seg->set_duration_s(1.0);
    return Status::Ok();
  }

  // Roadmap components: by default nothing is known (LOCATION_UNKNOWN), as with a roadmap still
  // being built.
  std::function<uint32_t(const pb::JointConfig&, const std::string& holding)> component_of;
  std::function<uint64_t(int call)> fingerprint_of;  // default: one roadmap (7)
  Status LocateConfigs(const pb::LocateConfigsRequest& req, pb::LocateConfigsResponse* resp,
                       Clock::time_point deadline) override {
    Record(deadline);
    CountScene(req);
    locate_calls++;
    resp->set_roadmap_complete(static_cast<bool>(component_of));
    resp->set_roadmap_fingerprint(fingerprint_of ? fingerprint_of(locate_calls.load()) : 7);
    for (const auto& q : req.configs()) {
      auto* loc = resp->add_locations();
      if (!component_of) continue;
      loc->set_status(pb::LOCATION_LOCATED);
      loc->set_component(component_of(q, req.holding()));
      loc->set_component_size(100);
    }
    return Status::Ok();
  }

  // EstimateMoves: UNIMPLEMENTED (as Backends' default) unless `estimate` is set; then each move
  // is answered by it.
  std::function<pb::MoveTimeEstimate(const pb::JointConfig& from, const pb::JointConfig& to,
                                     const std::string& holding)>
      estimate;
  std::vector<pb::EstimateMovesRequest> estimate_requests;
  Status EstimateMoves(const pb::EstimateMovesRequest& req, pb::EstimateMovesResponse* resp,
                       Clock::time_point deadline) override {
    if (!estimate) return Backends::EstimateMoves(req, resp, deadline);
    Record(deadline);
    {
      std::lock_guard<std::mutex> lock(mu);
      estimate_requests.push_back(req);
    }
    resp->set_roadmap_complete(true);
    for (const auto& m : req.moves())
      *resp->add_estimates() = estimate(req.configs(m.from()), req.configs(m.to()), req.holding());
    return Status::Ok();
  }

  void Record(Clock::time_point d) {
    std::lock_guard<std::mutex> lock(mu);
    deadlines.push_back(d);
  }

  std::mutex mu;
  std::vector<pb::SequenceRequest> seq_requests;
  std::vector<pb::SegmentSpec> path_requests;
  std::vector<double> path_budgets;  // options.time_budget_ms of each, in the same order
  std::vector<Clock::time_point> deadlines;
  std::atomic<int> ik_calls{0};
  std::atomic<int> locate_calls{0};
  std::chrono::milliseconds path_delay{0};  // every PlanSegment takes at least this long
  std::atomic<int> path_in_flight{0};
  std::atomic<int> in_flight{0};  // PlanSegment calls under way through a cancellable view
  std::atomic<int> max_path_in_flight{0};
};

inline pb::Pose At(double x) {
  pb::Pose p;
  for (int i = 0; i < 16; ++i) p.add_m(i % 5 == 0 ? 1.0 : 0.0);
  p.set_m(3, x);
  return p;
}

inline pb::PlanRequest Request(const std::vector<std::string>& ids) {
  pb::PlanRequest r;
  r.mutable_robot()->set_preset("ur5");
  r.mutable_cell()->add_workpiece_types()->set_name("box");
  *r.mutable_task()->mutable_start() = Q(0);
  *r.mutable_task()->mutable_end() = Q(0.05);
  for (size_t i = 0; i < ids.size(); ++i) {
    auto* w = r.mutable_task()->add_workpieces();
    w->set_id(ids[i]);
    *w->add_grasp_poses() = At(0.1 * (i + 1));
    *w->add_putaway_poses() = At(-0.1 * (i + 1));
    w->set_symmetry(2);
  }
  return r;
}

}  // namespace cellplan::gateway::fake
