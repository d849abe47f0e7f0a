#include "gateway/plan_orchestrator.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <memory>
#include <vector>

#include "gateway/plan/candidates.h"
#include "gateway/plan/connectivity_advisor.h"
#include "gateway/plan/first_segment.h"
#include "gateway/plan/ik_stage.h"
#include "gateway/plan/linear_moves.h"
#include "gateway/plan/improve_loop.h"
#include "gateway/plan/pick_graph.h"
#include "gateway/plan/plan_context.h"
#include "gateway/plan/plan_input.h"
#include "gateway/plan/recovery.h"
#include "gateway/plan/segment_dispatcher.h"
#include "gateway/plan/sequencer_stage.h"
#include "gateway/plan/trajectory_stream.h"
#include "gateway/plan_scene.h"

namespace cellplan::gateway {
namespace {

namespace pb = cellplan::v1;
using namespace plan;  // NOLINT: the stages are this file's vocabulary

// Segments are streamed one by one, each as soon as it and all before it are planned, so the
// robot can start on segment 0 while the rest are still being planned. The streamed prefix
// therefore may end at a grasp with the workpiece in the gripper; a carry move that then fails
// is recovered from there (RecoverCarry). A failed move is forbidden and the rest re-sequenced.
Status PlanPicks(const PlanContext& ctx, const PickGraph& graph, const PlanInput& input,
                 const std::vector<bool>& feasible, TrajectoryStream& stream,
                 const EventSink& sink, SummaryInputs* summary) {
  std::vector<int> remaining;
  for (int i = 0; i < graph.workpieces(); ++i)
    if (feasible[i]) remaining.push_back(i);
  const auto& o = ctx.request.options();
  const uint32_t max_rounds = o.max_resequence_rounds() > 0 ? o.max_resequence_rounds()
                                                            : ctx.options.default_resequence_rounds;
  const Clock::time_point t_paths = Clock::now();
  SegmentDispatcher dispatcher(ctx, graph);
  const auto covered = [&](const Arc& a) { return dispatcher.Covered(a); };
  Learnt learnt;
  NodeId at = NodeId::Start();  // where the streamed prefix ends
  uint32_t round = 0;
  const auto put_back = [&](const std::string& why) {
    const int k = stream.holding();
    stream.PutBack(at, why, dispatcher.StreamedLinear(at, pb::SEGMENT_KIND_GRASP_RETREAT));
    dispatcher.StreamedPutBack();
    remaining.erase(std::remove(remaining.begin(), remaining.end(), k), remaining.end());
  };
  for (;;) {
    std::vector<NodeId> path;
    if (stream.holding() >= 0) {
      CarryRecovery recovery;
      Status s = RecoverCarry(graph, dispatcher, at, stream.holding(), &recovery);
      if (!s.ok()) return s;
      learnt.verdicts.ForbidAll(recovery.no_path);
      if (!recovery.any_path)
        put_back("no collision-free path from " + graph.Label(at) + " to any put-down of " +
                 graph.Id(stream.holding()) + "; put back at its grasp pose");
    }
    if (remaining.empty()) {
      path = {at, NodeId::End()};
    } else {
      SequenceQuery base;
      base.at = at;
      base.remaining = remaining;
      base.round = round;
      base.held = stream.holding();
      // Path-aware: planned durations, else the improvement rounds' estimates (improve_loop.h).
      if (PathAware(ctx)) base.planned = learnt.costs.With(dispatcher.KnownDurations());
      SequenceChoice choice;
      const auto choose = [&] {
        return ChooseSequence(ctx, graph, input,
                              WithRules(base, learnt.verdicts.arcs(), learnt.advisor), &choice,
                              &learnt.stats);
      };
      Status s = choose();
      if (!s.ok() && !IsFatal(s, ctx.deadline) && learnt.advisor.HasRules()) {
        // The roadmap's advice may be what leaves no order: plan without it from here on.
        learnt.advisor.DropRules();
        s = choose();
      }
      if (!s.ok()) {
        if (IsFatal(s, ctx.deadline) || s.code == StatusCode::kInternal) return s;
        if (stream.holding() >= 0) {
          // No order lets the held workpiece be put down: it goes back where it was picked.
          put_back("no put-down of " + graph.Id(stream.holding()) + " has a path (" + s.message +
                   "); put back at its grasp pose");
          continue;
        }
        if (round == 0) return s;
        // The forbidden moves left no order: give up on the rest, but still reach the end.
        for (int i : remaining)
          stream.Drop(i, "no order avoids the moves the path planner failed on (" + s.message + ")");
        remaining.clear();
        continue;
      }
      if (base.held >= 0 && !DropHeldZeroMove(&choice.path, at))
        return {StatusCode::kInternal, "sequencing did not start with the held workpiece", ""};
      sink(choice.event);
      if (stream.emitted() == 0 && ctx.options.first_segment_alone && choice.path.size() > 2) {
        // The first pick is committed now: segment 0 is planned and streamed while the rest
        // of the order is checked against the roadmap and chosen again (with that pick first).
        Status f = StreamFirstWhileChoosing(ctx, graph, input, dispatcher, stream, sink, base,
                                            std::move(choice), &learnt, &path, &at);
        if (!f.ok()) return f;
      } else {
        ConnectedChoice c = ChooseConnected(ctx, graph, input, std::move(learnt.advisor), base,
                                            learnt.verdicts.arcs(), std::move(choice),
                                            learnt.stats, covered);
        if (c.changed) sink(c.choice.event);
        path = std::move(c.choice.path);
        learnt.Adopt(std::move(c));
      }
    }
    // Everything not yet streamed at once, in execution order.
    std::vector<SegmentTicket> results;
    WorldState world = dispatcher.StreamedWorld();  // each move sees the pieces placed before it
    for (size_t k = 0; k + 1 < path.size(); ++k) {
      results.push_back(dispatcher.Dispatch({path[k], path[k + 1]}, world));
      world.Apply({path[k], path[k + 1]});
      // Behind a first move already known to have no path, the rest would be planned for nothing.
      if (k == 0 && dispatcher.DoneFailed(results[0])) break;
    }
    const size_t segs = results.size();
    const uint32_t count = stream.emitted() + SegmentCount(graph, path, segs);
    size_t next = 0;
    Status failure;
    bool failed = false, failure_fatal = false;
    while (next < segs) {
      if (!dispatcher.WaitDone(results[next])) return SegmentDeadlinePassed();
      if (!results[next]->status.ok()) {
        failure = results[next]->status;
        failure_fatal = IsFatal(*results[next], ctx.deadline);
        failed = true;
        break;
      }
      // Everything already planned in a row goes out together.
      size_t until = next + 1;
      while (until < segs && dispatcher.DoneOk(results[until])) ++until;
      for (size_t k = next; k < until; ++k) {
        stream.Emit(path[k], path[k + 1], *results[k], count);
        dispatcher.Streamed({path[k], path[k + 1]});
      }
      next = until;
      at = path[next];
    }
    if (!failed) break;  // all streamed
    if (failure_fatal) {
      failure.message = "path: " + failure.message;
      return failure;
    }
    const Arc move{path[next], path[next + 1]};
    const std::string why = "no collision-free path " + graph.Label(move.from) + " -> " +
                            graph.Label(move.to) + " (" + failure.message + ")";
    // What is not yet put down is re-sequenced from `at` (incl. a held workpiece).
    std::vector<int> rest;
    for (int i : remaining)
      if (!stream.Finished(i)) rest.push_back(i);
    if (move.from.kind == pb::SeqNode::START && move.to.kind == pb::SeqNode::END)
      return {StatusCode::kAborted, why, ""};
    if (rest.empty() && move.to.kind == pb::SeqNode::END) return {StatusCode::kAborted, why, ""};
    // Every move known to have no path is forbidden, not only this one: segments of the old
    // order that failed meanwhile would otherwise cost a round each.
    learnt.verdicts.ForbidAll(dispatcher.KnownFailures());
    ++round;
    if (round > max_rounds) {
      // Out of rounds: the workpiece this move serves is left out, so each further failure
      // still shrinks the problem. A held one is always recovered (one round, bounded by
      // its put-down candidates) or put back, never left in the gripper.
      const int victim = ServedWorkpiece(move);
      if (victim != stream.holding()) {
        stream.Drop(victim, why);
        rest.erase(std::remove(rest.begin(), rest.end(), victim), rest.end());
      }
    }
    remaining = rest;
    learnt.resequence_rounds = round;
  }
  summary->timing.set_path_planning_ms(MsBetween(t_paths, Clock::now()));
  summary->sequencer = learnt.stats;
  summary->resequence_rounds = learnt.resequence_rounds;
  summary->connectivity_rounds = learnt.connectivity_rounds;
  summary->improve_rounds = std::move(learnt.improve_rounds);
  summary->improve_stopped = std::move(learnt.improve_stopped);
  return Status::Ok();
}

Status Plan(const pb::PlanRequest& request, Clock::time_point deadline, Backends& backends,
            const EventSink& sink, const OrchestratorOptions& options) {
  const Clock::time_point t_begin = Clock::now();
  const PlanScene scene(backends, request, options.scenes);
  const PlanContext ctx{request, options, backends, deadline, scene};
  PlanInput input;
  Status s = CheckInput(request, options, &input);
  if (!s.ok()) return s;
  pb::PlanEvent accepted;
  accepted.mutable_accepted()->set_workpieces(request.task().workpieces_size());
  sink(accepted);

  IkResult ik;
  s = SolveIk(ctx, input, [&](const pb::WorkpieceSolution& solution) {
    pb::PlanEvent e;
    *e.mutable_ik_done()->mutable_workpiece() = solution;
    sink(e);
  }, &ik);
  if (!s.ok()) return s;
  const PickGraph graph(request.task(), input.types, std::move(ik.solutions));
  TrajectoryStream stream(graph, input, sink, t_begin);
  for (const auto& [wp, why] : ik.unreachable) stream.Drop(wp, why);

  SummaryInputs summary;
  summary.timing.set_ik_ms(ik.ms);
  s = PlanPicks(ctx, graph, input, ik.feasible, stream, sink, &summary);
  if (!s.ok()) return s;
  stream.EmitSummary(std::move(summary));
  return Status::Ok();
}

}  // namespace

Status RunPlan(const pb::PlanRequest& request, Clock::time_point deadline, Backends& backends,
               const EventSink& sink, const OrchestratorOptions& options,
               const std::atomic<bool>* cancel) {
  try {
    // Once cancelled, every call in flight or still to come ends with CANCELLED, which ends the
    // plan like any other service error.
    const std::unique_ptr<Backends> cancellable = cancel ? backends.WithCancel(cancel) : nullptr;
    Backends& calls = cancellable ? *cancellable : backends;
    Status s = Plan(request, deadline, calls, sink, options);
    if (!s.ok() && cancel && cancel->load())
      return {StatusCode::kCancelled, "the plan was cancelled (" + s.message + ")", s.field};
    return s;
  } catch (const StatusError& e) {
    return e.status();
  } catch (const std::exception& e) {
    return {StatusCode::kInternal, std::string("gateway: ") + e.what(), ""};
  }
}

}  // namespace cellplan::gateway
