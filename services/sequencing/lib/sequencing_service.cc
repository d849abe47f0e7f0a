#include "services/sequencing/lib/sequencing_service.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include "common/limits/budget_check.h"
#include "services/sequencing/lib/sequencing_solver.h"

namespace cellplan::sequencing {
namespace {

Config ToConfig(const cellplan::v1::JointConfig& q) { return Config(q.q().begin(), q.q().end()); }

SeqNodeRef ToNode(const cellplan::v1::SeqNode& n, const std::string& field) {
  SeqNodeRef out;
  switch (n.kind()) {
    case cellplan::v1::SeqNode::START: out.kind = SeqNodeRef::Kind::kStart; break;
    case cellplan::v1::SeqNode::GRASP: out.kind = SeqNodeRef::Kind::kGrasp; break;
    case cellplan::v1::SeqNode::PUTAWAY: out.kind = SeqNodeRef::Kind::kPutaway; break;
    case cellplan::v1::SeqNode::END: out.kind = SeqNodeRef::Kind::kEnd; break;
    default: ThrowInvalidArgument(field + ".kind", "unknown node kind " + std::to_string(n.kind()));
  }
  out.workpiece = n.workpiece();
  out.candidate = static_cast<int>(std::min<uint32_t>(n.candidate(), 1u << 30));
  return out;
}

}  // namespace

SequencingProblem ProblemFromProto(const cellplan::v1::SequenceRequest& r, SolveOptions* options) {
  SequencingProblem p;
  // Refuse an oversized request before copying it (the full caps are checked by validation).
  if (static_cast<size_t>(r.workpieces_size()) > kMaxSeqWorkpieces) {
    throw StatusError(Status{StatusCode::kResourceExhausted,
                             std::to_string(r.workpieces_size()) + " workpieces; at most " +
                                 std::to_string(kMaxSeqWorkpieces) + " per request",
                             "workpieces"});
  }
  p.start = ToConfig(r.start());
  p.end = ToConfig(r.end());
  p.v_max.assign(r.v_max().begin(), r.v_max().end());
  p.a_max.assign(r.a_max().begin(), r.a_max().end());
  p.grasp_dwell_s = r.grasp_dwell_s();
  p.putaway_dwell_s = r.putaway_dwell_s();
  for (const auto& w : r.workpieces()) {
    SeqWorkpiece wp;
    wp.id = w.id();
    for (const auto& q : w.grasp()) wp.grasp.push_back(ToConfig(q));
    for (const auto& q : w.putaway()) wp.putaway.push_back(ToConfig(q));
    for (const auto& q : w.grasp_entry()) wp.grasp_entry.push_back(ToConfig(q));
    for (const auto& q : w.grasp_exit()) wp.grasp_exit.push_back(ToConfig(q));
    for (const auto& q : w.putaway_entry()) wp.putaway_entry.push_back(ToConfig(q));
    for (const auto& q : w.putaway_exit()) wp.putaway_exit.push_back(ToConfig(q));
    wp.grasp_fixed_s.assign(w.grasp_fixed_s().begin(), w.grasp_fixed_s().end());
    wp.putaway_fixed_s.assign(w.putaway_fixed_s().begin(), w.putaway_fixed_s().end());
    for (const auto& after : w.grasp_after()) wp.grasp_after.emplace_back(after.workpieces().begin(), after.workpieces().end());
    p.workpieces.push_back(std::move(wp));
  }
  for (const auto& pr : r.precedence()) p.precedence.emplace_back(pr.before(), pr.after());
  for (int i = 0; i < r.forbidden_size(); ++i) {
    const std::string f = "forbidden[" + std::to_string(i) + "]";
    p.forbidden.push_back({ToNode(r.forbidden(i).from(), f + ".from"), ToNode(r.forbidden(i).to(), f + ".to")});
  }
  for (int i = 0; i < r.arc_costs_size(); ++i) {
    const std::string f = "arc_costs[" + std::to_string(i) + "]";
    p.arc_costs.push_back({ToNode(r.arc_costs(i).from(), f + ".from"),
                           ToNode(r.arc_costs(i).to(), f + ".to"), r.arc_costs(i).time_s()});
  }
  switch (r.solver()) {
    case cellplan::v1::SOLVER_AUTO: options->solver = SolverChoice::kAuto; break;
    case cellplan::v1::SOLVER_EXACT: options->solver = SolverChoice::kExact; break;
    case cellplan::v1::SOLVER_HEURISTIC: options->solver = SolverChoice::kHeuristic; break;
    default: ThrowInvalidArgument("solver", "unknown solver " + std::to_string(r.solver()));
  }
  options->time_budget_ms =
      limits::BudgetMsOrDefault(r.time_budget_ms(), kDefaultTimeBudgetMs, "time_budget_ms");
  options->seed = r.seed();
  return p;
}

Status HandleSequence(const cellplan::v1::SequenceRequest& request,
                      cellplan::v1::SequenceResponse* response,
                      std::chrono::steady_clock::time_point deadline, limits::MemoryBudget* memory) {
  try {
    SolveOptions options;
    const SequencingProblem problem = ProblemFromProto(request, &options);
    // Finish inside the caller's deadline: at most 90 % of what is left.
    if (deadline != std::chrono::steady_clock::time_point::max()) {
      const double left =
          std::chrono::duration<double, std::milli>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) return Status{StatusCode::kDeadlineExceeded, "the request's deadline passed", ""};
      options.time_budget_ms = std::min(options.time_budget_ms, std::max(1.0, 0.9 * left));
    }
    options.memory = memory;
    options.deadline = deadline;
    const SequencingSolution s = SolveSequencing(problem, options);
    response->Clear();
    for (size_t k = 0; k < s.order.size(); ++k) {
      response->add_order(s.order_ids[k]);
      response->add_grasp_index(s.grasp_index[k]);
      response->add_putaway_index(s.putaway_index[k]);
    }
    response->set_motion_time_s(s.motion_time_s);
    response->set_proven_optimal(s.proven_optimal);
    auto* st = response->mutable_stats();
    st->set_solver(s.stats.solver);
    st->set_solve_ms(s.stats.solve_ms);
    st->set_cost_matrix_ms(s.stats.cost_matrix_ms);
    st->set_iterations(s.stats.iterations);
    st->set_states(s.stats.states);
    st->set_lower_bound_s(s.stats.lower_bound);
    return Status::Ok();
  } catch (const StatusError& e) {
    return e.status();
  } catch (const std::bad_alloc&) {
    return Status{StatusCode::kResourceExhausted, "out of memory while solving", ""};
  } catch (const std::exception& e) {
    return Status{StatusCode::kInternal, e.what(), ""};
  }
}

}  // namespace cellplan::sequencing
