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
#include <atomic>
#include <chrono>
#include <memory>

#include "cellplan/v1/ik.pb.h"
#include "services/ik/lib/model_cache.h"

namespace cellplan::ik {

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
  // `deadline` (checked between workpieces) it throws StatusError(DEADLINE_EXCEEDED).
  // A request naming its scene by scene_hash alone that is not cached gets a response with only
  // scene = SCENE_UNKNOWN (the caller resends it with robot and cell); a scene_hash that does not
  // match the robot and cell sent is INVALID_ARGUMENT "scene_hash".
  cellplan::v1::SolveWorkpiecesResponse Solve(
      const cellplan::v1::SolveWorkpiecesRequest& request,
      std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());
  // The same, into `*response` (no copy of the large answer; untouched when it throws).
  // `cancel` raised (the caller gave up): StatusError CANCELLED at the next workpiece.
  void SolveInto(
      const cellplan::v1::SolveWorkpiecesRequest& request,
      cellplan::v1::SolveWorkpiecesResponse* response,
      std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max(),
      const std::atomic<bool>* cancel = nullptr);

  const ModelCache& cache() const { return cache_; }

 private:
  SolverOptions options_;
  ModelCache cache_;
};

}  // namespace cellplan::ik
