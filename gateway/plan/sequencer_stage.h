#pragma once
// Stage 3: the order. Builds the sequencer's request for the workpieces still to do, from where
// the streamed prefix ends, without the moves and candidates ruled out so far; decodes the answer
// into a path through the pick graph.
#include <map>
#include <optional>
#include <unordered_set>
#include <vector>

#include "gateway/plan/pick_graph.h"
#include "gateway/plan/plan_context.h"
#include "gateway/plan/plan_input.h"

namespace cellplan::gateway::plan {

using NodeSet = std::unordered_set<NodeId, NodeIdHash>;

struct SequenceQuery {
  NodeId at;                    // the start, or where the streamed prefix ends
  std::vector<int> remaining;   // workpieces to order
  uint32_t round = 0;           // re-sequencing round, for the event
  int held = -1;                // the workpiece in the gripper at `at` (-1: none)
  std::optional<NodeId> first;  // a grasp the order must begin with (a committed first pick)
  std::vector<Arc> forbidden;   // moves ruled out (no path; between roadmap components)
  NodeSet excluded;             // candidates left out (outside the start's component)
  // Moves already planned, with their planned durations: the sequencer costs them by what will be
  // executed, not by the straight move (path-aware sequencing; detours around obstacles). Also
  // the path service's estimates of moves not yet planned (move_costs.h).
  std::vector<std::pair<Arc, double>> planned;
  // Candidates an improvement round chose without (move_costs.h KeepCandidates): their moves
  // were not estimated. Kept apart from `excluded`, which holds the connectivity rules.
  NodeSet left_out;
};

struct SequenceChoice {
  // at, grasp, put-down, ..., end. Holding a workpiece at `at`, it begins at, at, put-down: the
  // held workpiece comes first by the grasp that holds it (a zero move, see DropHeldZeroMove).
  std::vector<NodeId> path;
  cellplan::v1::PlanEvent event;  // the SequenceChosen to stream once the order is settled
  std::string solver;
  bool proven_optimal = false;  // for the whole problem, i.e. only when nothing was ruled out
};

// The request and how its candidate indices map back to the pick graph's.
struct SequenceCall {
  struct Sent {
    std::vector<uint32_t> grasp, putaway;  // graph candidate index per request index
  };
  cellplan::v1::SequenceRequest request;
  std::map<int, Sent> sent;
  bool holding = false;  // the held workpiece is at `at`
};

SequenceCall BuildSequenceRequest(const PlanContext& ctx, const PickGraph& graph,
                                  const PlanInput& input, const SequenceQuery& q);
Status DecodeSequenceResponse(const cellplan::v1::SequenceResponse& response,
                              const SequenceCall& call, const PickGraph& graph,
                              const PlanInput& input, const SequenceQuery& q, SequenceChoice* out);

// What the summary reports of the sequencer: the last answer's solver and optimality, the time
// spent in all calls.
struct SequencerStats {
  std::string solver;
  bool proven_optimal = false;
  double ms = 0;
};

// Build, call, decode. `stats` gets the call's time added, also when it fails, and the answer's
// solver and optimality when it is decoded.
Status ChooseSequence(const PlanContext& ctx, const PickGraph& graph, const PlanInput& input,
                      const SequenceQuery& q, SequenceChoice* out, SequencerStats* stats);

// The held workpiece comes first with the grasp it is held by: drops that zero move from a path
// of a query with `held` >= 0. False when the path does not begin so.
bool DropHeldZeroMove(std::vector<NodeId>* path, const NodeId& at);

}  // namespace cellplan::gateway::plan
