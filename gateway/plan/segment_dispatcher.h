#pragma once
// Stage 5: path planning. Each move goes to the path service once per plan (later asks for the
// same move get the same result; a move whose budget ran out is asked once more with more budget,
// PlanSegmentWithRetry); calls run on the dispatcher's own pool, any number at once.
#include <condition_variable>
#include <map>
#include <memory>
#include <tuple>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "common/concurrency/task_pool.h"
#include "gateway/plan/pick_graph.h"
#include "gateway/plan/plan_context.h"
#include "gateway/plan/world_state.h"

namespace cellplan::gateway::plan {

// One move's answer. Thread model: written once, by its pool job under the dispatcher's mutex,
// which then sets `done`; `done` is read through the dispatcher only (Done, WaitDone, ...), and the
// other fields are immutable once it is true, so they may then be read without a lock.
// A linear move of a pick (approach or retreat, linear_moves.h) and its planned segment.
struct LinearPiece {
  cellplan::v1::SegmentKind kind = cellplan::v1::SEGMENT_KIND_TRANSFER;
  cellplan::v1::Segment segment;
};

// One move's answer: the free transfer from the retreat end of `move.from` to the approach start
// of `move.to` (`segment`), then the linear moves of `move.to` in execution order (`linear`),
// planned in the same job. A linear move without a path fails the move like its transfer would.
struct SegmentResult {
  Arc move;
  std::string world;      // WorldState::Key() of the world it was planned in
  bool done = false;
  Status status;          // not OK: failed, for the reason in `message`
  bool no_path = false;   // the failure is the path service's typed verdict on this move
  cellplan::v1::Segment segment;
  std::vector<LinearPiece> linear;
};
using SegmentTicket = std::shared_ptr<const SegmentResult>;

// A failed segment that ends the plan (transport, bad input, the deadline), as opposed to a move
// the path service found no path for, which is forbidden and re-sequenced around.
inline bool IsFatal(const SegmentResult& r, Clock::time_point deadline) {
  return !r.no_path || Clock::now() >= deadline;
}

// Thread model: every method may be called from any thread of the plan. The dispatcher is the
// only owner of its mutex, which guards the cache, the results' `done` and the dispatch count.
// Destroying it drops the calls not yet started and joins the running ones.
class SegmentDispatcher {
 public:
  SegmentDispatcher(const PlanContext& ctx, const PickGraph& graph);
  ~SegmentDispatcher();

  // The move planned in `world` (its present workpieces go with the request, issue #15); once per
  // (move, world). Without `world`: the world where the streamed prefix ends (Streamed).
  SegmentTicket Dispatch(const Arc& move, const WorldState& world);
  SegmentTicket Dispatch(const Arc& move);
  // The world where the streamed prefix ends; the plan's thread advances it as it streams.
  WorldState StreamedWorld() const;
  void Streamed(const Arc& move);
  void StreamedPutBack();
  // Until `t` is done (true) or the plan's deadline has passed (false).
  bool WaitDone(const SegmentTicket& t);
  // Until one of `tickets` has a path or all are done (true), or the deadline (false).
  bool WaitAnyPathOrAll(const std::vector<SegmentTicket>& tickets);
  bool Done(const SegmentTicket& t) const;
  bool DoneOk(const SegmentTicket& t) const;
  bool DoneFailed(const SegmentTicket& t) const;
  // Dispatched and not known to have failed: a roadmap check would tell nothing new.
  bool Covered(const Arc& move) const;
  // Every move known to have no path (failed, not fatally) in some world, in a fixed order: the
  // simplest correct rule forbids it in every order.
  std::vector<Arc> KnownFailures() const;
  // Every move planned so far with its planned duration (the transfer's), in the same fixed order.
  std::vector<std::pair<Arc, double>> KnownDurations() const;
  // The linear move of `kind` at node n as streamed with the last streamed move (into n), in the
  // world that move was planned in; null if there is none (for a put-back: the grasp retreat).
  const cellplan::v1::Segment* StreamedLinear(const NodeId& n, cellplan::v1::SegmentKind kind) const;
  Clock::time_point deadline() const { return ctx_.deadline; }

 private:
  const PlanContext& ctx_;
  const PickGraph& graph_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  // Per move, one result per world it was asked in.
  std::unordered_map<Arc, std::vector<std::shared_ptr<SegmentResult>>, ArcHash> cache_;  // mu_
  WorldState streamed_;  // guarded by mu_
  std::string before_streamed_;  // the world key before the last streamed move; mu_
  uint32_t dispatched_ = 0;                                                 // guarded by mu_
  // Linear moves are the node's, whatever the move into it: planned once per node, kind and world
  // (WorldState::Key() before the move: a line is valid only among the same pieces).
  using LinearKey = std::tuple<int, int, uint32_t, int, std::string>;  // node kind, workpiece,
                                                                      // candidate, kind, world
  std::map<LinearKey, std::shared_ptr<const cellplan::v1::Segment>> linear_;  // guarded by mu_

  // In a pool job: the linear moves of move.to into `result` (from linear_ or planned now), the
  // move starting in `world`. `first_index`: the segment index of the first (reserved by
  // Dispatch, in dispatch order).
  void PlanLinear(const Arc& move, const WorldState& world, uint32_t first_index,
                  SegmentResult* result, Status* status, bool* no_path);
  concurrency::TaskPool pool_;  // last: joined before the rest goes
};

}  // namespace cellplan::gateway::plan
