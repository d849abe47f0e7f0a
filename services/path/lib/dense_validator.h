#pragma once
// The independent dense check of joint-space motions: our own linear interpolation and the state
// checker, no OMPL. Steps are at most 0.5 deg on every joint and, when the space knows the TCP, at
// most 5 mm of TCP travel (both hold, so the finer one decides).
#include <vector>

#include "services/path/lib/planning_space.h"

namespace cellplan::path {

struct DenseCheckOptions {
  double max_joint_step = 0.5 * M_PI / 180;  // rad
  double max_tcp_step = 0.005;               // m
};

struct MotionCheck {
  bool valid = true;
  Joints q_fail = Joints::Zero();  // first invalid configuration found (not necessarily the first along)
  StateCheck failure;
  int states_checked = 0;
};

// Checks the straight joint-space segment a -> b, both ends included. Samples are visited coarse
// to fine (bisection order) so that invalid segments are usually rejected after a few checks.
MotionCheck CheckMotion(const PlanningSpace& space, const Joints& a, const Joints& b,
                        const DenseCheckOptions& options = {});

// Checks the polyline through `path` (every segment, every vertex).
MotionCheck CheckPath(const PlanningSpace& space, const std::vector<Joints>& path,
                      const DenseCheckOptions& options = {});

// The interpolation parameters in (0, 1) CheckMotion uses between a and b (ends excluded), in
// increasing order. Exposed for tests of the step bound.
std::vector<double> DenseSamples(const PlanningSpace& space, const Joints& a, const Joints& b,
                                 const DenseCheckOptions& options = {});

}  // namespace cellplan::path
