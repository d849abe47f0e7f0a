#include "gateway/plan/sequencer_stage.h"

#include <algorithm>
#include <set>

#include "gateway/plan/linear_moves.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;

namespace {

// Our node as the request's; false when it was not sent.
bool ToSent(const SequenceCall& call, const PickGraph& graph, const NodeId& n, pb::SeqNode* out) {
  out->set_kind(n.kind);
  if (!n.IsCandidate()) return true;
  const auto it = call.sent.find(n.workpiece);
  if (it == call.sent.end()) return false;
  const auto& list = n.kind == pb::SeqNode::GRASP ? it->second.grasp : it->second.putaway;
  const auto pos = std::find(list.begin(), list.end(), n.candidate);
  if (pos == list.end()) return false;
  out->set_workpiece(graph.Id(n.workpiece));
  out->set_candidate(static_cast<uint32_t>(pos - list.begin()));
  return true;
}

}  // namespace

SequenceCall BuildSequenceRequest(const PlanContext& ctx, const PickGraph& graph,
                                  const PlanInput& input, const SequenceQuery& q) {
  const pb::Task& task = graph.task();
  SequenceCall out;
  pb::SequenceRequest& call = out.request;
  *call.mutable_start() = graph.Exit(q.at);
  *call.mutable_end() = task.end();
  for (int j = 0; j < kinematics::kDof; ++j) {
    call.add_v_max(input.robot.v_max[j]);
    call.add_a_max(input.robot.a_max[j]);
  }
  call.set_grasp_dwell_s(task.grasp_dwell_s());
  call.set_putaway_dwell_s(task.putaway_dwell_s());
  const std::set<int> in(q.remaining.begin(), q.remaining.end());
  for (int i : q.remaining) {
    auto* w = call.add_workpieces();
    w->set_id(graph.Id(i));
    SequenceCall::Sent& m = out.sent[i];
    // A grasp blocked by neighbours still to pick waits for them (node precedence); blockers
    // already picked are gone. The held piece's grasp is done: it waits for nothing.
    std::vector<pb::SeqAfter> after;
    bool waits = false;
    for (uint32_t c = 0; c < graph.Candidates(pb::SeqNode::GRASP, i); ++c) {
      const NodeId n = NodeId::Grasp(i, c);
      if ((q.excluded.count(n) || q.left_out.count(n)) && !(n == q.at) &&
          !(q.first && n == *q.first))
        continue;
      m.grasp.push_back(c);
      AddSeqCandidate(graph, n, input.robot, input.linear_speed, w);
      pb::SeqAfter& a = after.emplace_back();
      if (i == q.held) continue;
      for (const std::string& b : graph.Candidate(n).blocked_by()) {
        const auto it = input.index.find(b);
        if (it != input.index.end() && in.count(it->second)) *a.add_workpieces() = b;
      }
      waits |= a.workpieces_size() > 0;
    }
    if (waits)
      for (auto& a : after) *w->add_grasp_after() = std::move(a);
    for (uint32_t c = 0; c < graph.Candidates(pb::SeqNode::PUTAWAY, i); ++c) {
      const NodeId n = NodeId::Putaway(i, c);
      if (q.excluded.count(n) || q.left_out.count(n)) continue;
      m.putaway.push_back(c);
      AddSeqCandidate(graph, n, input.robot, input.linear_speed, w);
    }
  }
  for (const auto& p : task.precedence()) {
    if (in.count(input.index.at(p.before())) && in.count(input.index.at(p.after())))
      *call.add_precedence() = p;
  }
  // A held workpiece comes first, by the grasp that holds it (a zero move from the start); so
  // does a committed first pick.
  out.holding = q.held >= 0 && q.at.kind == pb::SeqNode::GRASP && q.at.workpiece == q.held;
  const std::optional<NodeId> first = out.holding ? std::optional<NodeId>(q.at) : q.first;
  if (first) {
    for (int i : q.remaining) {
      if (i == first->workpiece) continue;
      auto* p = call.add_precedence();
      p->set_before(graph.Id(first->workpiece));
      p->set_after(graph.Id(i));
    }
    for (uint32_t c : out.sent[first->workpiece].grasp) {
      if (c == first->candidate) continue;
      auto* f = call.add_forbidden();
      f->mutable_from()->set_kind(pb::SeqNode::START);
      ToSent(out, graph, NodeId::Grasp(first->workpiece, c), f->mutable_to());
    }
  }
  const auto& o = ctx.request.options();
  call.set_solver(pb::SOLVER_AUTO);
  call.set_time_budget_ms(o.sequencing_budget_ms() > 0 ? o.sequencing_budget_ms()
                                                       : ctx.options.default_sequencing_budget_ms);
  call.set_seed(o.seed());
  // A move of the pick graph as the request names it: from `at` it starts at START; a move that
  // touches a workpiece not in this request is left out.
  const auto sent_arc = [&](const Arc& a, pb::SeqNode* from_out, pb::SeqNode* to_out) {
    NodeId from = a.from;
    if (from == q.at && !out.holding) from = NodeId::Start();
    else if (!from.IsCandidate() || !in.count(from.workpiece)) return false;
    if (a.to.kind != pb::SeqNode::END && !in.count(a.to.workpiece)) return false;
    return ToSent(out, graph, from, from_out) && ToSent(out, graph, a.to, to_out);
  };
  for (const Arc& a : q.forbidden) {
    pb::ForbiddenArc f;
    if (sent_arc(a, f.mutable_from(), f.mutable_to())) *call.add_forbidden() = std::move(f);
  }
  for (const auto& [a, time_s] : q.planned) {
    pb::ArcCost c;
    if (a.from == a.to || !sent_arc(a, c.mutable_from(), c.mutable_to())) continue;
    c.set_time_s(time_s);
    *call.add_arc_costs() = std::move(c);
  }
  return out;
}

Status DecodeSequenceResponse(const pb::SequenceResponse& response, const SequenceCall& call,
                              const PickGraph& graph, const PlanInput& input,
                              const SequenceQuery& q, SequenceChoice* out) {
  const int n = response.order_size();
  if (n != static_cast<int>(q.remaining.size()) || response.grasp_index_size() != n ||
      response.putaway_index_size() != n)
    return {StatusCode::kInternal, "sequencing answered an order of " + std::to_string(n) +
                                       " for " + std::to_string(q.remaining.size()) +
                                       " workpieces", ""};
  out->event.Clear();
  auto* chosen = out->event.mutable_sequence();
  out->path.clear();
  out->path.push_back(q.at);
  std::set<int> seen;
  for (int k = 0; k < n; ++k) {
    auto it = input.index.find(response.order(k));
    if (it == input.index.end() || !call.sent.count(it->second) || !seen.insert(it->second).second)
      return {StatusCode::kInternal,
              "sequencing answered an unknown or repeated workpiece '" + response.order(k) + "'",
              ""};
    const int i = it->second;
    const SequenceCall::Sent& m = call.sent.at(i);
    if (response.grasp_index(k) >= m.grasp.size() || response.putaway_index(k) >= m.putaway.size())
      return {StatusCode::kInternal, "sequencing chose a candidate index out of range", ""};
    const NodeId g = NodeId::Grasp(i, m.grasp[response.grasp_index(k)]);
    const NodeId p = NodeId::Putaway(i, m.putaway[response.putaway_index(k)]);
    out->path.push_back(g);
    out->path.push_back(p);
    chosen->add_order(response.order(k));
    *chosen->add_grasp_configs() = graph.Config(g);
    *chosen->add_putaway_configs() = graph.Config(p);
  }
  out->path.push_back(NodeId::End());
  chosen->set_sequence_motion_time_s(response.motion_time_s());
  chosen->set_proven_optimal(response.proven_optimal());
  chosen->set_solver(response.stats().solver());
  chosen->set_round(q.round);
  out->solver = response.stats().solver();
  // Proven for the whole problem only when nothing was taken out of it.
  out->proven_optimal = response.proven_optimal() && q.forbidden.empty() && q.excluded.empty() &&
                        q.left_out.empty() &&
                        (!q.first || call.holding);
  return Status::Ok();
}

Status ChooseSequence(const PlanContext& ctx, const PickGraph& graph, const PlanInput& input,
                      const SequenceQuery& q, SequenceChoice* out, SequencerStats* stats) {
  const SequenceCall call = BuildSequenceRequest(ctx, graph, input, q);
  const Clock::time_point t0 = Clock::now();
  pb::SequenceResponse response;
  Status s = ctx.backends.Sequence(call.request, &response, ctx.deadline);
  stats->ms += MsBetween(t0, Clock::now());
  if (!s.ok()) {
    s.message = "sequencing: " + s.message;
    return s;
  }
  s = DecodeSequenceResponse(response, call, graph, input, q, out);
  if (!s.ok()) return s;
  stats->solver = out->solver;
  stats->proven_optimal = out->proven_optimal;
  return Status::Ok();
}

bool DropHeldZeroMove(std::vector<NodeId>* path, const NodeId& at) {
  if (path->size() < 3 || !((*path)[1] == at)) return false;
  path->erase(path->begin() + 1);
  return true;
}

}  // namespace cellplan::gateway::plan
