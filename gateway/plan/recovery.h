#pragma once
// Recovery from moves the path planner found no path for: the verdicts the next orders must
// avoid, and the recovery of a workpiece held in the gripper when its carry move failed.
#include <string>
#include <vector>

#include "gateway/plan/pick_graph.h"
#include "gateway/plan/segment_dispatcher.h"

namespace cellplan::gateway::plan {

// Moves known to have no path, each once, in the order found. Thread model: a value, owned by
// the plan's calling thread (the first-segment chooser gets a copy).
class Verdicts {
 public:
  void Forbid(const Arc& move);
  void ForbidAll(const std::vector<Arc>& moves) {
    for (const Arc& m : moves) Forbid(m);
  }
  const std::vector<Arc>& arcs() const { return arcs_; }

 private:
  std::vector<Arc> arcs_;
};

struct CarryRecovery {
  bool any_path = false;     // some put-down of the held workpiece has a path from `at`
  std::vector<Arc> no_path;  // the carry moves from `at` without a known path
};

// The robot holds workpiece `held` at grasp `at` and its carry move failed. Every put-down of it
// is tried from there at once; as soon as one has a path (or all have answered), the ones without
// a known path are reported, so that the re-sequencing that follows (with them forbidden) can only
// choose a carry move already planned: recovery costs one round, not one per put-down candidate.
// Errors: DEADLINE_EXCEEDED, or a fatal path error when no put-down has a path.
Status RecoverCarry(const PickGraph& graph, SegmentDispatcher& dispatcher, const NodeId& at,
                    int held, CarryRecovery* out);

// The workpiece a failed move `failed` serves (the one to leave out when out of rounds).
inline int ServedWorkpiece(const Arc& failed) {
  return failed.to.kind == cellplan::v1::SeqNode::END ? failed.from.workpiece
                                                       : failed.to.workpiece;
}

}  // namespace cellplan::gateway::plan
