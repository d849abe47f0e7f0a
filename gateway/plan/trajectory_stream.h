#pragma once
// Stage 6: the stream. Planned segments go out in execution order with the trajectory time
// running on: the dwell at a grasp or put-down is a hold at the start of the next move, a held
// workpiece that cannot be put down is put back, and the summary closes the plan.
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "gateway/plan/pick_graph.h"
#include "gateway/plan/plan_context.h"
#include "gateway/plan/plan_input.h"
#include "gateway/plan/segment_dispatcher.h"
#include "gateway/plan/sequencer_stage.h"

namespace cellplan::gateway::plan {

// A put-back with no dwell still takes this long, so that t increases within the segment.
inline constexpr double kMinPutBackS = 1e-3;

// What the summary reports besides the stream's own record.
struct SummaryInputs {
  cellplan::v1::Timing timing;  // ik_ms and path_planning_ms; the rest is filled in here
  SequencerStats sequencer;
  uint32_t resequence_rounds = 0;
  uint32_t connectivity_rounds = 0;
  std::vector<cellplan::v1::ImproveRound> improve_rounds;
  std::string improve_stopped;
};

// Thread model: the plan's calling thread only (it writes to the event sink).
class TrajectoryStream {
 public:
  TrajectoryStream(const PickGraph& graph, const PlanInput& input, const EventSink& sink,
                   Clock::time_point t_begin);

  // Streams the move from -> to as segment `emitted()` of `count`. `hold_s` < 0: the dwell of the
  // node the move leaves (a grasp's or a put-down's; none right after a put-back).
  void Emit(const NodeId& from, const NodeId& to, const cellplan::v1::Segment& planned,
            uint32_t count, double hold_s = -1);
  // Streams a planned move: its transfer, then the linear moves of `to` (segments emitted() ..
  // emitted() + linear.size()). The dwell of a node with a retreat is a hold at the retreat's
  // start (the gripper closes or opens at the grasp or put-down pose), else at the next move's.
  void Emit(const NodeId& from, const NodeId& to, const SegmentResult& planned, uint32_t count);
  // The held workpiece goes back where it was picked; it is reported unreachable. With the
  // grasp's `retreat` (planned) the arm goes down it backwards holding the piece (PUT_APPROACH),
  // releases it (release dwell) and goes up it again (PUT_RETREAT); without, a move that stays at
  // `at` (its grasp), held for the grasp and release dwell, planner "put-back".
  void PutBack(const NodeId& at, const std::string& why,
               const cellplan::v1::Segment* retreat = nullptr);
  // Reports workpiece `wp` unreachable with `why` (once).
  void Drop(int wp, const std::string& why);
  // Writes the summary (PLAN_OK, or PLAN_PARTIAL if anything was dropped).
  void EmitSummary(SummaryInputs inputs);

  uint32_t emitted() const { return emitted_; }
  int holding() const { return holding_wp_; }  // in the gripper where the stream ends (-1: none)
  bool Finished(int wp) const { return done_.count(wp) > 0 || dropped_.count(wp) > 0; }
  // Joint-space time of the streamed picks plus dwell: the sequencing objective.
  double SequenceTime() const;

 private:
  void RecordPick(const NodeId& grasp, const NodeId& putaway);
  // Writes one segment event with t running on after a hold of `hold` s.
  void Push(const std::string& from, const std::string& to, const std::string& holding,
            cellplan::v1::SegmentKind kind, const cellplan::v1::Segment& planned, uint32_t count,
            double hold);

  const PickGraph& graph_;
  const PlanInput& input_;
  const EventSink& sink_;
  const Clock::time_point t_begin_;
  uint32_t emitted_ = 0;
  double t_ = 0;                        // trajectory time so far
  double linear_s_ = 0;                 // of which linear moves (their planned durations)
  double first_segment_ms_ = 0;
  int holding_wp_ = -1;
  std::optional<NodeId> put_back_at_;  // the last segment streamed was a put-back there
  std::set<int> done_, dropped_;
  google::protobuf::RepeatedPtrField<cellplan::v1::Unreachable> unreachable_;
  std::vector<cellplan::v1::PlanPick> picks_;
};

}  // namespace cellplan::gateway::plan
