#include "gateway/plan/recovery.h"

#include <algorithm>

namespace cellplan::gateway::plan {

void Verdicts::Forbid(const Arc& move) {
  if (std::find(arcs_.begin(), arcs_.end(), move) == arcs_.end()) arcs_.push_back(move);
}

Status RecoverCarry(const PickGraph& graph, SegmentDispatcher& dispatcher, const NodeId& at,
                    int held, CarryRecovery* out) {
  std::vector<SegmentTicket> tries;
  for (uint32_t p = 0; p < graph.Candidates(cellplan::v1::SeqNode::PUTAWAY, held); ++p)
    tries.push_back(dispatcher.Dispatch(Arc{at, NodeId::Putaway(held, p)}));
  if (!dispatcher.WaitAnyPathOrAll(tries)) return SegmentDeadlinePassed();
  Status fatal;
  out->any_path = false;
  out->no_path.clear();
  for (const auto& r : tries) {
    if (dispatcher.DoneOk(r)) {
      out->any_path = true;
    } else {
      // Done results are immutable: their status may be read without the lock.
      if (dispatcher.Done(r) && IsFatal(*r, dispatcher.deadline())) fatal = r->status;
      out->no_path.push_back(r->move);
    }
  }
  if (!out->any_path && !fatal.ok()) {
    fatal.message = "path: " + fatal.message;
    return fatal;
  }
  return Status::Ok();
}

}  // namespace cellplan::gateway::plan
