#pragma once
// Stage 3a: move costs for path-aware sequencing. The sequencer's own cost is the straight joint
// move, which the path planner's detours (round the post of the demo cell) exceed by 30 %; the
// path service's EstimateMoves answers the roadmap's shortest-path time for a blocked move (the
// straight move's when it is free), cheaply and in batches. Planned durations, once known, win
// over estimates.
#include <cstddef>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "gateway/plan/pick_graph.h"
#include "gateway/plan/plan_context.h"
#include "gateway/plan/plan_input.h"
#include "gateway/plan/sequencer_stage.h"  // NodeSet

namespace cellplan::gateway::plan {

// Moves per EstimateMoves call (the path service answers a few hundred per 100 ms under load).
inline constexpr size_t kEstimateChunk = 256;

// What one Estimate call did.
struct EstimateReport {
  size_t asked = 0;      // moves sent (not asked before)
  size_t estimated = 0;  // of them answered with a time
  size_t no_path = 0;    // the roadmap joins the two nowhere (left to the planner and advisor)
  bool roadmap_unknown = false;  // a roadmap is still being built: nothing learnt for its moves
  double ms = 0;
};

// Thread model: a value, not thread-safe; one thread at a time owns it (the first-segment chooser
// works on its own copy and hands it back).
class MoveCosts {
 public:
  // Estimates the `moves` not asked before, each as the transfer the dispatcher plans (from
  // PickGraph::Exit(from) to Entry(to), the linear moves' ends): EstimateMoves calls per
  // collision context (empty-handed; holding a workpiece type on carry moves) of at most
  // kEstimateChunk moves, in the order given (the chunk of the first move first); one call after
  // the other, so they share the path service with at most one segment at a time. A move whose
  // context's roadmap is still being built is asked again by a later call. Errors are the
  // backends' (DEADLINE_EXCEEDED once `deadline` passes); what was answered before is kept.
  Status Estimate(const PlanContext& ctx, const PickGraph& graph, const std::vector<Arc>& moves,
                  Clock::time_point deadline, EstimateReport* report);
  // The estimate of `move`, or null.
  const double* Find(const Arc& move) const;
  // The costs to send: `planned` (durations of planned moves) and the estimates of every other
  // move, in a fixed order (planned first, then estimates by arc).
  std::vector<std::pair<Arc, double>> With(const std::vector<std::pair<Arc, double>>& planned) const;
  size_t size() const { return estimates_.size(); }

 private:
  std::unordered_map<Arc, double, ArcHash> estimates_;
  std::unordered_set<Arc, ArcHash> asked_;  // answered with a time or no path
};

// The candidates an improvement round considers, per workpiece and stage.
struct KeptCandidates {
  std::unordered_map<int, std::vector<uint32_t>> grasp, putaway;
};

// Each workpiece of `remaining`: the candidates `path` uses, plus the first `extra` of each stage
// that are not in `excluded` (the candidate filter orders them best first).
KeptCandidates KeepCandidates(const PickGraph& graph, const std::vector<NodeId>& path,
                              const std::vector<int>& remaining, const NodeSet& excluded, int extra);

// Every move an order over the kept candidates may use from `at` to the end: `at` to each grasp,
// each put-down to every other workpiece's grasps and to the end, each carry move.
std::vector<Arc> KeptMoves(const NodeId& at, const std::vector<int>& remaining,
                           const KeptCandidates& kept);

// The candidates of `remaining` that are not kept.
NodeSet LeftOut(const PickGraph& graph, const std::vector<int>& remaining,
                const KeptCandidates& kept);

// Costs for the `moves` that `known` lacks: the straight move's time scaled by what the known
// ones of the same kind (carry or empty-handed) took over their straight moves (1 when none is
// known). Without them a move the budget left unestimated would look cheaper than every
// estimated detour, and the sequencer would pick it for that alone.
std::vector<std::pair<Arc, double>> ScaledStraight(const PickGraph& graph, const PlanInput& input,
                                                   const std::vector<Arc>& moves,
                                                   const std::unordered_map<Arc, double, ArcHash>& known);

// The motion time of `path` (dwells and linear moves not included): each move's cost from
// `costs` where known (planned durations, then estimates), else the straight joint move's between
// the transfer's ends (Exit(from), Entry(to)).
double PathMotionTime(const PickGraph& graph, const PlanInput& input,
                      const std::vector<NodeId>& path,
                      const std::unordered_map<Arc, double, ArcHash>& costs);

}  // namespace cellplan::gateway::plan
