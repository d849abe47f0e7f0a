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
  while (Clock::now() < until && !(stop && stop->load())) {
    const Clock::time_point t0 = Clock::now();
    const KeptCandidates kept = KeepCandidates(graph, out.choice.path, query.remaining,
                                               query.excluded, settings.extra_candidates);
    EstimateReport report;
    if (!costs->Estimate(ctx, graph, KeptMoves(query.at, query.remaining, kept), until, &report)
             .ok())
      break;
    SequenceQuery q = query;
    q.planned = costs->With(planned);
    q.left_out = LeftOut(graph, query.remaining, kept);
    const std::unordered_map<Arc, double, ArcHash> known(q.planned.begin(), q.planned.end());
    const double before = PathMotionTime(graph, input, out.choice.path, known);
    SequenceChoice next;
    if (!ChooseSequence(ctx, graph, input, q, &next, stats).ok() ||
        (q.held >= 0 && !DropHeldZeroMove(&next.path, q.at)))
      break;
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
    if (report.roadmap_unknown && report.estimated == 0) break;  // nothing to learn yet
    if (before <= 0 || (before - after) / before < settings.min_gain) break;
  }
  return out;
}

bool PathAware(const PlanContext& ctx) {
  return !ctx.request.options().straight_line_sequencing();
}

ImproveSettings ImproveSettingsFor(const PlanContext& ctx) {
  const double ms = ctx.request.options().improve_budget_ms() > 0
                        ? ctx.request.options().improve_budget_ms()
                        : ctx.options.default_improve_budget_ms;
  ImproveSettings s;
  s.until = Clock::now() + std::chrono::microseconds(static_cast<int64_t>(ms * 1000));
  s.extra_candidates = ctx.options.improve_extra_candidates;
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
