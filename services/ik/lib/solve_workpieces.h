#pragma once
// SolveWorkpieces: every grasp and put-down pose of every workpiece turned into the joint
// configurations the arm can take in the cell, and why the others were dropped.
//
// Per workpiece, per pose, per symmetry step k (the pose turned by k * 2pi / symmetry about its own
// z axis): closed-form IK (all branches, every 2pi variant inside the limits, FK-checked), then
// the collision filter. Grasp configurations are checked with the gripper open and nothing held
// (the workpiece being grasped is not an obstacle); put-down configurations holding the
// workpiece's type. The 2pi variants of a branch share one geometry, so a branch is checked once
// and a colliding branch gives ONE rejection (its first variant as config).
// With WorkpieceRequest.linear (issue #15) each collision-free branch's approach and retreat are
// traced (kinematics::TraceLine: within 1 mm of the line, no joint jump) and checked densely
// (grasp approach open-handed; grasp retreat holding the type and open-handed, for a put-back;
// put-down approach holding; put-down retreat open-handed); an infeasible line rejects the branch
// with LINEAR_MOVE and the reason, a 2pi variant whose line leaves the joint limits likewise.
// With SolveWorkpiecesRequest.tray (issue #15) a grasp candidate whose robot touches another tray
// piece (open-handed at the grasp, or anywhere along its linear approach and retreat, in the same
// contexts as the cell check) is kept with blocked_by = those pieces' ids (sorted): usable once
// they have been picked. Put-down candidates are not checked against the tray.
#include <atomic>
#include <chrono>
#include <memory>

#include "cellplan/v1/ik.pb.h"
#include "common/limits/memory_budget.h"
#include "services/ik/lib/model_cache.h"

namespace cellplan::ik {

// Size caps of one SolveWorkpieces request (documented in proto/cellplan/v1/ik.proto and
// services/ik/README.md); over a cap is RESOURCE_EXHAUSTED naming the field and the cap, checked
// before anything is solved. A "pose step" is one (pose, symmetry step) IK problem.
inline constexpr int kMaxIkWorkpieces = 1000;
inline constexpr int kMaxIkPosesPerSide = 1000;  // grasp_poses or putaway_poses of one workpiece
inline constexpr uint32_t kMaxIkSymmetry = 360;
inline constexpr uint64_t kMaxIkPoseSteps = 50000;  // sum of (grasp + put-down poses) x symmetry

// What one call may spend. The reply is measured while it is built: when it would pass
// `max_reply_bytes` (the server's payload limit) or the memory budget, the call stops with
// RESOURCE_EXHAUSTED naming the limit; `deadline` and `cancel` are checked every few pose steps.
struct SolveLimits {
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  size_t max_reply_bytes = 64u << 20;
  limits::MemoryBudget* memory = nullptr;  // null = not accounted
  // Raised when the caller gave up (rpc::CallContext::cancelled): CANCELLED at the next check.
  const std::atomic<bool>* cancel = nullptr;
};

struct SolverOptions {
  size_t cache_capacity = 4;  // distinct (robot, cell) pairs kept
  size_t cache_max_bytes = size_t{512} << 20;  // and their estimated size (ModelCache)
  // Threads per request, working over workpieces (ParallelFor). 1 = on the calling thread only.
  int threads = 1;
};

// Thread model: Solve may be called from any number of threads at once (the RPC server's workers);
// the model cache is the only state they share and guards itself. Within one call the workpieces
// are solved on common/concurrency's ParallelFor, each writing only its own WorkpieceSolution.
class WorkpieceSolver {
 public:
  explicit WorkpieceSolver(SolverOptions options = {});

  // Throws StatusError(INVALID_ARGUMENT) naming the field for bad input: "robot.dh",
  // "cell.obstacles[2]...", "workpieces[3].grasp_poses[0]", "workpieces[1].id" (empty or
  // duplicate), "workpieces[0].type" (unknown), "options.position_tolerance". A workpiece without
  // a valid grasp or put-down is reported (feasible = false, reason), not an error. Past
  // `deadline` (checked every few pose steps) it throws StatusError(DEADLINE_EXCEEDED); over a
  // cap or a limit of SolveLimits, StatusError(RESOURCE_EXHAUSTED).
  // A request naming its scene by scene_hash alone that is not cached gets a response with only
  // scene = SCENE_UNKNOWN (the caller resends it with robot and cell); a scene_hash that does not
  // match the robot and cell sent is INVALID_ARGUMENT "scene_hash".
  cellplan::v1::SolveWorkpiecesResponse Solve(
      const cellplan::v1::SolveWorkpiecesRequest& request,
      std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());
  // The same, into `*response` (no copy of the large answer; untouched when it throws).
  // `cancel` raised (the caller gave up): StatusError CANCELLED at the next check.
  void SolveInto(
      const cellplan::v1::SolveWorkpiecesRequest& request,
      cellplan::v1::SolveWorkpiecesResponse* response,
      std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max(),
      const std::atomic<bool>* cancel = nullptr);
  void SolveInto(const cellplan::v1::SolveWorkpiecesRequest& request,
                 cellplan::v1::SolveWorkpiecesResponse* response, const SolveLimits& limits);

  const ModelCache& cache() const { return cache_; }

 private:
  SolverOptions options_;
  ModelCache cache_;
};

}  // namespace cellplan::ik
