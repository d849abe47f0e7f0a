#pragma once
// A detour that costs (almost) nothing in time: the straight joint move a -> b with a bump, i.e.
// one via point a + t (b - a) + d (t = 1/2), or two (t = 0.3 and 0.7, the same offset d), timed
// time-optimally. A move's duration is set by its slowest joint; an obstacle across the straight
// move (the demo cell's post) can usually be passed by moving the other joints out of the way and
// back while the slowest one travels, so the bumped move lasts about as long as the straight one.
// A roadmap path goes around the obstacle and is then smoothed locally, which does not find this:
// on the demo cell's blocked tray <-> fixture transfers its plans took 1.15 x the straight move,
// the bump 1.03 x (median 1.12 / 1.01; tests/bench/path/detour_bench.cc, REPORT.md).
//
// Search: a bounded number of random offsets d (seeded; uniform within `range` per joint, or,
// once a detour is found, perturbations of the best one). A candidate's blended duration is
// computed first (BlendedDuration with every blend allowed, microseconds) and only a faster one is
// collision-checked: a few spot states on every segment, then coarsely (`screen`, bisection
// order: blocked ones fail after a few states), then timed with its blend arcs checked as
// coarsely (a blend cutting into the obstacle shrinks, which is slower). The search stops when a detour is within `good_enough` of the straight move.
// The fastest coarse-valid candidates are then checked as every planned path is (the polyline by
// `dense`, its blends by TimeParameterize at `dense`), fastest first: the fastest that passes is
// the answer. Deterministic for a given seed unless the CPU budget (a safety net, in this thread's
// CPU time so that load does not cut it) does.
#include <chrono>
#include <cstdint>
#include <vector>

#include "common/concurrency/thread_cpu_clock.h"

#include "services/path/lib/dense_validator.h"
#include "services/path/lib/planning_space.h"
#include "services/path/lib/time_parameterization.h"

namespace cellplan::path {

struct BumpDetourOptions {
  int max_candidates = 120;  // offsets drawn, in all (each costs a blended duration at least)
  // Give up after this many draws without any coarse-valid detour: the obstacle is not one a bump
  // passes (e.g. the arm folding onto itself), and the roadmap should have the time.
  int max_candidates_without_detour = 40;
  int max_dense_checks = 3;  // coarse-valid candidates dense-checked at most
  uint64_t seed = 1;
  // Largest offset per joint, rad (sized on the UR5: shoulder and elbow move most, the base and
  // the last wrist little, as the offsets the demo cell's detours needed).
  Joints range = (Joints() << 0.3, 1.2, 1.5, 1.5, 0.6, 0.3).finished();
  double local_share = 0.6;  // once a detour is found: share of draws perturbing the best one
  double local_scale = 0.15;  // their size, times `range`
  double good_enough = 1.02;  // stop when duration <= good_enough x the straight move's
  DenseCheckOptions screen{2.0 * M_PI / 180, 0.02};  // coarse, as the roadmap's Locate
  DenseCheckOptions dense;
  TimingOptions timing;  // the duration minimised (its sample period and checks are set here)
};

struct BumpDetour {
  std::vector<Joints> path;  // empty: none found; else a, the via point(s), b (dense-checked)
  double duration = 0;       // path's time-optimal duration, blends dense-checked, s
  double straight = 0;       // the straight move's, s
  int candidates = 0;        // offsets drawn
  int screened = 0;          // coarse checks run
  int dense_checked = 0;
};

// a and b must be valid in `space`; meant for a blocked straight move (callers check the direct
// move first: every candidate has via points).
BumpDetour FindBumpDetour(const PlanningSpace& space, const Joints& a, const Joints& b,
                          const BumpDetourOptions& options,
                          concurrency::ThreadCpuClock::time_point cpu_deadline);

}  // namespace cellplan::path
