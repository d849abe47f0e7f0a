#include "gateway/plan/improve_loop.h"

#include <algorithm>
#include <chrono>
#include <unordered_map>

namespace cellplan::gateway::plan {

ImproveResult Improve(const PlanContext& ctx, const PickGraph& graph, const PlanInput& input,
                      const SequenceQuery& query, SequenceChoice current,
                      const std::vector<std::pair<Arc, double>>& planned,
                      const ImproveSettings& settings, MoveCosts* costs, SequencerStats* stats,
                      const std::atomic<bool>* stop) {
  ImproveResult out;
  out.choice = std::move(current);
  out.left_out = query.left_out;
  const Clock::time_point until = std::min(settings.until, ctx.deadline);
  out.stopped = "budget";
  for (;;) {
    if (Clock::now() >= until) break;  // "budget"
    if (stop && stop->load()) {
      out.stopped = "stopped (segment 0 failed or the plan ended)";
      break;
    }
    const Clock::time_point t0 = Clock::now();
    const KeptCandidates kept = KeepCandidates(graph, out.choice.path, query.remaining,
                                               query.excluded, settings.extra_candidates);
    // The order's own moves first: a budget that ends mid-way has re-costed the order itself.
    std::vector<Arc> moves;
    for (size_t k = 0; k + 1 < out.choice.path.size(); ++k)
      moves.push_back({out.choice.path[k], out.choice.path[k + 1]});
    const std::vector<Arc> all = KeptMoves(query.at, query.remaining, kept);
    moves.insert(moves.end(), all.begin(), all.end());
    EstimateReport report;
    // The estimates leave the sequencer its budget; what they answered by then is used.
    const Clock::time_point estimate_until = until - std::chrono::microseconds(static_cast<int64_t>(
                                                          1000 * settings.sequencing_reserve_ms));
    const Status estimated = costs->Estimate(ctx, graph, moves, estimate_until, &report);
    const bool partial = estimated.code == StatusCode::kDeadlineExceeded && Clock::now() < ctx.deadline;
    if (!estimated.ok() && !partial) {
      out.stopped = "EstimateMoves: " + estimated.ToString();
      break;
    }
    if (report.estimated == 0) {
      // Nothing learnt this round: choosing again would only reshuffle by the same costs.
      out.stopped = partial                  ? "budget (no new estimate answered)"
                    : report.roadmap_unknown ? "the path service's roadmap is still being built"
                                             : "no new move to estimate";
      break;
    }
    SequenceQuery q = query;
    q.planned = costs->With(planned);
    q.left_out = LeftOut(graph, query.remaining, kept);
    std::unordered_map<Arc, double, ArcHash> known(q.planned.begin(), q.planned.end());
    for (const auto& c : ScaledStraight(graph, input, all, known)) {
      q.planned.push_back(c);
      known.insert(c);
    }
    const double before = PathMotionTime(graph, input, out.choice.path, known);
    SequenceChoice next;
    if (const Status s = ChooseSequence(ctx, graph, input, q, &next, stats); !s.ok()) {
      out.stopped = s.message;
      break;
    }
    if (q.held >= 0 && !DropHeldZeroMove(&next.path, q.at)) {
      out.stopped = "sequencing did not start with the held workpiece";
      break;
    }
    const double after = PathMotionTime(graph, input, next.path, known);
    cellplan::v1::ImproveRound& r = out.rounds.emplace_back();
    r.set_before_s(before);
    r.set_estimated_moves(static_cast<uint32_t>(report.asked));
    if (after < before) {
      next.event.mutable_sequence()->set_round(query.round);
      out.choice = std::move(next);
      out.changed = true;
      out.left_out = std::move(q.left_out);
    }
    r.set_after_s(std::min(before, after));
    r.set_ms(MsBetween(t0, Clock::now()));
    if (partial) {
      out.stopped = "budget (estimates: " + std::to_string(costs->size()) + " moves)";
      break;
    }
    if (before <= 0 || (before - after) / before < settings.min_gain) {
      out.stopped = "gain below " + std::to_string(100 * settings.min_gain).substr(0, 4) + " %";
      break;
    }
  }
  return out;
}

bool PathAware(const PlanContext& ctx) {
  return !ctx.request.options().straight_line_sequencing();
}

std::optional<ImproveSettings> ImproveSettingsFor(const PlanContext& ctx) {
  const double ms = ctx.request.options().improve_budget_ms() > 0
                        ? ctx.request.options().improve_budget_ms()
                        : ctx.options.default_improve_budget_ms;
  if (ms <= 0) return std::nullopt;
  ImproveSettings s;
  s.until = Clock::now() + std::chrono::microseconds(static_cast<int64_t>(ms * 1000));
  s.extra_candidates = ctx.options.improve_extra_candidates;
  const double seq_ms = ctx.request.options().sequencing_budget_ms() > 0
                            ? ctx.request.options().sequencing_budget_ms()
                            : ctx.options.default_sequencing_budget_ms;
  s.sequencing_reserve_ms = std::min(seq_ms, 0.5 * ms);
  return s;
}

ConnectedChoice ChooseConnectedAndImprove(const PlanContext& ctx, const PickGraph& graph,
                                          const PlanInput& input, ConnectivityAdvisor advisor,
                                          const SequenceQuery& base,
                                          const std::vector<Arc>& verdicts, SequenceChoice current,
                                          SequencerStats stats,
                                          const std::function<bool(const Arc&)>& covered,
                                          const std::atomic<bool>* stop,
                                          const ImproveSettings* settings, MoveCosts* costs,
                                          ImproveResult* rounds) {
  ConnectedChoice c = ChooseConnected(ctx, graph, input, std::move(advisor), base, verdicts,
                                      std::move(current), std::move(stats), covered, stop);
  if (!settings) return c;
  *rounds = Improve(ctx, graph, input, WithRules(base, verdicts, c.advisor), std::move(c.choice),
                    base.planned, *settings, costs, &c.stats, stop);
  c.choice = rounds->choice;
  if (!rounds->changed) return c;
  // The improved order may cross roadmap components the first check did not see.
  SequenceQuery aware = base;
  aware.planned = costs->With(base.planned);
  aware.left_out = rounds->left_out;
  ConnectedChoice again = ChooseConnected(ctx, graph, input, std::move(c.advisor), aware, verdicts,
                                          std::move(c.choice), std::move(c.stats), covered, stop);
  again.changed = true;
  again.rounds += c.rounds;
  return again;
}

}  // namespace cellplan::gateway::plan
