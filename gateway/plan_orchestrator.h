#pragma once
// The gateway's job: one PlanRequest in, a stream of PlanEvents out. IK fans out per workpiece over
// the IK replicas, the sequencer picks the order and the configurations, every segment goes to the
// path replicas at once (segment 0 first and alone), and each segment is streamed in execution
// order as soon as it and all before it are planned. A segment the path service answers with no
// path (a typed SegmentOutcome, never guessed from a status or the clock; one whose budget ran out
// is asked once more with more budget first) forbids that move and re-sequences the rest from
// where the streamed prefix ends; if that is a grasp (the carry move failed with the workpiece in
// the gripper), the held workpiece comes first with that grasp and another put-down, or, if none
// has a path, is put back at its grasp pose (a segment "grasp:ID" -> "grasp:ID" holding ID,
// planner "put-back") and reported unreachable: PARTIAL.
// RunPlan is a loop over the named stages of gateway/plan/ (one header per stage).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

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
  // The path service's move-time estimates (path-aware sequencing). Not overridden: UNIMPLEMENTED,
  // and the plan sequences by straight moves and planned durations only.
  virtual Status EstimateMoves(const cellplan::v1::EstimateMovesRequest& /*request*/,
                               cellplan::v1::EstimateMovesResponse* /*response*/,
                               Clock::time_point /*deadline*/) {
    return {StatusCode::kUnimplemented, "EstimateMoves is not supported by these backends", ""};
  }
  // Scenes (see SceneStatus in types.proto): a plan registers its robot and cell under their
  // content hash for its duration, and its IK and path requests then carry only scene_hash; the
  // implementation answers a service's SCENE_UNKNOWN by sending the scene. false: not supported,
  // every request carries the robot and cell. Registrations nest (plans with the same scene).
  virtual bool RegisterScene(const std::string& /*hash*/, const cellplan::v1::RobotModel&,
                             const cellplan::v1::CellModel&) {
    return false;
  }
  virtual void UnregisterScene(const std::string& /*hash*/) {}
  // Cancellation: a view of these backends whose calls end with CANCELLED once `*cancel` is
  // raised, and are cancelled at the services too (they stop their work). Null: not supported,
  // calls run to their deadline. The view is used by one plan and does not outlive this object.
  virtual std::unique_ptr<Backends> WithCancel(const std::atomic<bool>* /*cancel*/) {
    return nullptr;
  }
};

struct OrchestratorOptions {
  int ik_batch = 1;                 // workpieces per SolveWorkpieces call
  int max_parallel_calls = 24;      // per plan, all services together
  // Used when PlanOptions leave them 0. A small sequencing budget keeps the first segment early.
  double default_sequencing_budget_ms = 25;
  // A segment that has a path is planned in tens of ms; one that has none costs its whole budget
  // before the gateway can re-sequence around it, so the default is well below the path service's.
  double default_segment_budget_ms = 500;
  // A segment the path service answers SEGMENT_NO_PATH_IN_BUDGET is planned once more with this
  // many times the budget before the move is forbidden (0 = never): under load a budget can run
  // out on a move that has a path, and forbidding it would make plans differ between runs.
  double segment_retry_budget_factor = 2;
  uint32_t default_resequence_rounds = 3;
  // Path-aware sequencing (gateway/plan/improve_loop.h): time for the improvement rounds while
  // segment 0 is planned, when PlanOptions leave it 0 (the gateway's --improve-budget-ms); 0 = no
  // rounds. Off by measurement (tests/bench/REPORT.md, path-aware A/B): at 100-300 ms the path
  // service answered too few estimates to change an order, at 1 s they bought 3 % of transfer
  // time for +35-50 % planning time; and rounds cut by a clock make plans differ between runs.
  double default_improve_budget_ms = 0;
  // Moves estimated per round: each workpiece's candidates of the current order plus this many
  // more per stage (the first ones, the best by the candidate filter); the others are left out
  // of the improvement rounds' orders.
  int improve_extra_candidates = 0;
  // Dispatch the plan's segment 0 alone and the rest once it is planned, so that it does not
  // share the path service's cores with them (time to first segment).
  bool first_segment_alone = true;
  // Issue #15: every segment carries the workpieces lying in the cell (obstacles). false is for
  // measuring what that fidelity costs only (--no-workpiece-obstacles): plans may then pass
  // through pieces.
  bool workpiece_obstacles = true;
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
  // Register the plan's scene with the backends and name it by hash in every IK and path call
  // (false: send the robot and cell with every call, as before scenes).
  bool scenes = true;
};

using EventSink = std::function<void(const cellplan::v1::PlanEvent&)>;

// Runs one plan, writing events to `sink` from the calling thread only. Returns OK after the
// summary was written; otherwise the error that ended the plan (INVALID_ARGUMENT naming the field
// for bad input; UNAVAILABLE / DEADLINE_EXCEEDED from the services; ABORTED when no path reaches
// the end configuration; CANCELLED once `*cancel` is raised: the caller gave up or is gone, and
// the plan's calls in flight are cancelled with it). Any number of plans may run at once with the
// same Backends.
Status RunPlan(const cellplan::v1::PlanRequest& request, Clock::time_point deadline,
               Backends& backends, const EventSink& sink, const OrchestratorOptions& options = {},
               const std::atomic<bool>* cancel = nullptr);

}  // namespace cellplan::gateway
