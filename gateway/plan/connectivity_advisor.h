#pragma once
// Stage 4: roadmap advice. Before a chosen order's segments are dispatched, its configurations are
// located in the path service's roadmaps; a move between two components has no path, so it is
// ruled out (a candidate outside the start's empty-handed component is left out, a carry move
// between components forbidden) and the order chosen again (OrchestratorOptions::
// connectivity_rounds). The advice is an optimisation: the path planner stays the judge.
#include <atomic>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "gateway/plan/pick_graph.h"
#include "gateway/plan/plan_context.h"
#include "gateway/plan/sequencer_stage.h"

namespace cellplan::gateway::plan {

// A configuration in one collision context: a node and the type held there ("" = none).
struct Placement {
  NodeId node;
  std::string holding;
  bool operator==(const Placement& o) const { return node == o.node && holding == o.holding; }
};
struct PlacementHash {
  size_t operator()(const Placement& p) const {
    return NodeIdHash()(p.node) ^ (std::hash<std::string>()(p.holding) << 1);
  }
};

// What one check concluded.
struct Advice {
  bool changed = false;  // a rule was added: the order must be chosen again
  size_t excluded = 0;   // candidates left out
  size_t forbidden = 0;  // carry moves forbidden
};

// What the advisor knows of the roadmaps, and the rules it gave.
// Thread model: a value, not thread-safe. One thread at a time owns it; the first-segment chooser
// works on its own copy and hands it back (ChooseConnected takes and returns it by value).
class ConnectivityAdvisor {
 public:
  struct Rules {
    NodeSet excluded;            // candidates left out of orders
    std::vector<Arc> forbidden;  // moves between components
  };
  const Rules& rules() const { return rules_; }
  void Restore(Rules rules) { rules_ = std::move(rules); }
  bool HasRules() const { return !rules_.excluded.empty() || !rules_.forbidden.empty(); }
  // The advice left no order: it is dropped for the rest of the plan.
  void DropRules();
  bool off() const { return off_; }

  // Locates the configurations of `path` and rules out every move not `covered` yet (dispatched
  // and not failed) between two components. `pin` (and path[0]) are never left out; `verdicts`
  // (moves without a path) are not forbidden twice.
  Advice Check(const PlanContext& ctx, const PickGraph& graph, const std::vector<NodeId>& path,
               const std::optional<NodeId>& pin, const std::vector<Arc>& verdicts,
               const std::function<bool(const Arc&)>& covered);
  // The trusted component of `node` in context `holding` (0: nothing known).
  uint32_t ComponentOf(const NodeId& node, const std::string& holding) const;

 private:
  void Locate(const PlanContext& ctx, const PickGraph& graph, const std::vector<Placement>& wanted);
  bool Exclude(const PickGraph& graph, const NodeId& n);

  Rules rules_;
  bool off_ = false;
  std::unordered_map<Placement, uint32_t, PlacementHash> located_;  // 0: asked, unknown
  std::map<std::string, uint64_t> roadmap_of_;  // holding -> fingerprint of the labels' roadmap
};

// The query as the sequencer gets it: `base` with `verdicts` and the advisor's rules added.
SequenceQuery WithRules(SequenceQuery base, const std::vector<Arc>& verdicts,
                        const ConnectivityAdvisor& advisor);

// The result of ChooseConnected, handed back by value.
struct ConnectedChoice {
  ConnectivityAdvisor advisor;  // with what it learnt and the rules that stood
  bool changed = false;         // `choice` is a new order
  SequenceChoice choice;
  SequencerStats stats;         // the caller's, with this work's calls added
  uint32_t rounds = 0;          // orders chosen again
};

// Re-chooses the order while its moves cross roadmap components, at most connectivity_rounds
// times. A round's rules are taken back when no order can be chosen with them; the last order
// then stands. `stop`, when raised, ends it after the current round. Reads nothing but its
// arguments (and the thread-safe `covered`), so it may run beside the stream.
ConnectedChoice ChooseConnected(const PlanContext& ctx, const PickGraph& graph,
                                const PlanInput& input, ConnectivityAdvisor advisor,
                                const SequenceQuery& base, const std::vector<Arc>& verdicts,
                                SequenceChoice current, SequencerStats stats,
                                const std::function<bool(const Arc&)>& covered,
                                const std::atomic<bool>* stop = nullptr);

}  // namespace cellplan::gateway::plan
