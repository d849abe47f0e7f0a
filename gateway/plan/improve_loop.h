#pragma once
// Stage 3b: path-aware improvement rounds. The first order is chosen by straight moves (the first
// segment must not wait); then, while segment 0 is planned, each round re-costs the moves an
// order over the kept candidates may use (MoveCosts: planned durations, else the path service's
// estimates, else the straight move scaled as the estimated ones were) and chooses the order again with the committed first pick kept. A round's order is
// taken only when it is faster by those costs; the rounds stop when one gains less than
// min_gain, or the improvement budget, the plan's deadline or `stop` ends them.
#include <atomic>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gateway/plan/connectivity_advisor.h"
#include "gateway/plan/move_costs.h"
#include "gateway/plan/pick_graph.h"
#include "gateway/plan/plan_context.h"
#include "gateway/plan/plan_input.h"
#include "gateway/plan/sequencer_stage.h"

namespace cellplan::gateway::plan {

struct ImproveSettings {
  Clock::time_point until;  // the end of the improvement budget
  int extra_candidates = 1;  // per stage, beyond the order's own (KeepCandidates)
  double min_gain = 0.005;   // a round buying less ends the rounds (0.5 %)
  double sequencing_reserve_ms = 25;  // of the budget, kept for the round's sequencer call
};

struct ImproveResult {
  SequenceChoice choice;  // the input choice when no round was taken
  bool changed = false;
  NodeSet left_out;  // the candidates `choice` was chosen without (for later queries)
  std::vector<cellplan::v1::ImproveRound> rounds;
  std::string stopped;  // why the rounds ended (PlanSummary.improve_stopped)
};

// `query` is what the sequencer is asked (rules applied, first pick pinned); `planned` the
// durations known so far. `costs` keeps what the rounds learnt; `stats` gets the sequencer calls.
// A round whose estimate or sequencer call fails ends the rounds: the plan goes on with the best
// order so far (the improvement is an optimisation; the path planner stays the judge).
ImproveResult Improve(const PlanContext& ctx, const PickGraph& graph, const PlanInput& input,
                      const SequenceQuery& query, SequenceChoice current,
                      const std::vector<std::pair<Arc, double>>& planned,
                      const ImproveSettings& settings, MoveCosts* costs, SequencerStats* stats,
                      const std::atomic<bool>* stop = nullptr);

// Path-aware sequencing is on unless the request asks for straight-line sequencing (the A/B).
bool PathAware(const PlanContext& ctx);
// The rounds' settings, the budget counted from now (PlanOptions.improve_budget_ms, else the
// gateway's default); none when that budget is 0.
std::optional<ImproveSettings> ImproveSettingsFor(const PlanContext& ctx);

// The first-segment chooser's work: ChooseConnected; then, when `settings` is given, the
// improvement rounds and, when they changed the order, ChooseConnected on that order (its
// queries path-aware). `costs` and `rounds` get what the rounds learnt.
ConnectedChoice ChooseConnectedAndImprove(const PlanContext& ctx, const PickGraph& graph,
                                          const PlanInput& input, ConnectivityAdvisor advisor,
                                          const SequenceQuery& base,
                                          const std::vector<Arc>& verdicts, SequenceChoice current,
                                          SequencerStats stats,
                                          const std::function<bool(const Arc&)>& covered,
                                          const std::atomic<bool>* stop,
                                          const ImproveSettings* settings, MoveCosts* costs,
                                          ImproveResult* rounds);

}  // namespace cellplan::gateway::plan
