#pragma once
// The gateway's job: one PlanRequest in, a stream of PlanEvents out. IK fans out per workpiece over
// the IK replicas, the sequencer picks the order and the configurations, every segment goes to the
// path replicas at once (segment 0 first and alone), and each segment is streamed in execution
// order as soon as it and all before it are planned. A segment that cannot be planned forbids that
// move and re-sequences the rest from where the streamed prefix ends; if that is a grasp (the
// carry move failed with the workpiece in the gripper), the held workpiece comes first with that
// grasp and another put-down, or, if none has a path, is put back at its grasp pose (a segment
// "grasp:ID" -> "grasp:ID" holding ID, planner "put-back") and reported unreachable: PARTIAL.
// RunPlan is a loop over the named stages of gateway/plan/ (one header per stage).
#include <chrono>
#include <cstdint>
#include <functional>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/ik.pb.h"
#include "cellplan/v1/path.pb.h"
#include "cellplan/v1/sequencing.pb.h"
#include "common/status/status.h"

namespace cellplan::gateway {

using Clock = std::chrono::steady_clock;

// The three services, as the orchestrator sees them. Implementations must be thread-safe: the
// orchestrator calls them from many threads at once. `deadline` is absolute (time_point::max():
// none); implementations pass the time remaining down with the call.
class Backends {
 public:
  virtual ~Backends() = default;
  virtual Status SolveWorkpieces(const cellplan::v1::SolveWorkpiecesRequest& request,
                                 cellplan::v1::SolveWorkpiecesResponse* response,
                                 Clock::time_point deadline) = 0;
  virtual Status Sequence(const cellplan::v1::SequenceRequest& request,
                          cellplan::v1::SequenceResponse* response,
                          Clock::time_point deadline) = 0;
  virtual Status PlanSegment(const cellplan::v1::PlanSegmentRequest& request,
                             cellplan::v1::PlanSegmentResponse* response,
                             Clock::time_point deadline) = 0;
  virtual Status LocateConfigs(const cellplan::v1::LocateConfigsRequest& request,
                               cellplan::v1::LocateConfigsResponse* response,
                               Clock::time_point deadline) = 0;
};

struct OrchestratorOptions {
  int ik_batch = 1;                 // workpieces per SolveWorkpieces call
  int max_parallel_calls = 24;      // per plan, all services together
  // Used when PlanOptions leave them 0. A small sequencing budget keeps the first segment early.
  double default_sequencing_budget_ms = 25;
  // A segment that has a path is planned in tens of ms; one that has none costs its whole budget
  // before the gateway can re-sequence around it, so the default is well below the path service's.
  double default_segment_budget_ms = 500;
  uint32_t default_resequence_rounds = 3;
  // Dispatch the plan's segment 0 alone and the rest once it is planned, so that it does not
  // share the path service's cores with them (time to first segment).
  bool first_segment_alone = true;
  int max_workpieces = 200;         // larger tasks are RESOURCE_EXHAUSTED (request_limits.h)
  // Candidates per workpiece and stage handed to the sequencer (0 = all). IK returns every 2pi
  // variant of every branch, often hundreds, and the sequencer's cost matrix grows with the
  // square: the best of each branch is kept, then the ones nearest the start in motion time.
  int max_candidates = 16;
  // Keep only candidates whose shoulder, elbow, wrist 1 and wrist 2 lie within half a turn of the
  // start configuration (ties at exactly half a turn go to the principal value in (-pi, pi]). A full
  // turn of these joints swings the arm through the table or through itself, so the 2pi copies of
  // one IK solution lie in separate parts of the free space and no path joins them; base and wrist 3
  // turn freely and keep every copy. If no candidate of a stage passes, all are kept.
  bool same_turn_as_start = true;
  // Before a chosen order's segments are dispatched, its configurations are located in the path
  // service's roadmaps (empty-handed, and holding the workpiece for carry moves). A move between
  // two different components has no path: it would cost its whole segment budget and a
  // re-sequencing round, so it is forbidden (a candidate outside the start's component is left
  // out altogether) and the order chosen again, at most this many times (0 = off).
  int connectivity_rounds = 6;
  // Components with fewer roadmap nodes are not trusted to be separate: such a location says
  // nothing.
  uint32_t min_component_nodes = 10;
  // LocateConfigs calls in flight at once per check (the configurations are split between them).
  int locate_parallel_calls = 2;
};

using EventSink = std::function<void(const cellplan::v1::PlanEvent&)>;

// Runs one plan, writing events to `sink` from the calling thread only. Returns OK after the
// summary was written; otherwise the error that ended the plan (INVALID_ARGUMENT naming the field
// for bad input; UNAVAILABLE / DEADLINE_EXCEEDED from the services; ABORTED when no path reaches
// the end configuration). Any number of plans may run at once with the same Backends.
Status RunPlan(const cellplan::v1::PlanRequest& request, Clock::time_point deadline,
               Backends& backends, const EventSink& sink, const OrchestratorOptions& options = {});

}  // namespace cellplan::gateway
