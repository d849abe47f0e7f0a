#pragma once
// Single-query fallback: OMPL's RRTConnect on the joint box, with the injected state checker. OMPL
// stays inside rrt_connect.cc.
//
// Determinism: OMPL's global ompl::RNG::setSeed is one-shot and shared by every thread, so instead
// each call installs its own state sampler whose RNG gets setLocalSeed(seed); RRTConnect draws all
// its random states from that sampler, so the same seed gives the same tree and path.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

#include "services/path/lib/planning_space.h"

namespace cellplan::path {

struct RrtOptions {
  uint64_t seed = 1;
  // OMPL motion-check step as a joint-space (L2) distance; each joint then moves at most this much.
  // <= 0 keeps OMPL's default (1% of the space extent), as the plain baseline does.
  double motion_resolution = 1.0 * M_PI / 180;
  double range = 0;  // RRTConnect step; 0 = OMPL's default (20% of the extent)
  const std::atomic<bool>* cancel = nullptr;  // raised: stop now (kTimeout)
};

enum class RrtStatus { kFound, kTimeout };

struct RrtResult {
  RrtStatus status = RrtStatus::kTimeout;
  std::vector<Joints> path;  // start ... goal
};

RrtResult PlanRrtConnect(const PlanningSpace& space, const Joints& start, const Joints& goal,
                         std::chrono::steady_clock::time_point deadline, const RrtOptions& options);

}  // namespace cellplan::path
