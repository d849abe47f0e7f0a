#pragma once
// The time-optimal speed along a fixed path under per-joint velocity and acceleration limits:
// path-velocity decomposition solved by reachability analysis (TOPP-RA, Pham & Pham, "A New
// Approach to Time-Optimal Path Parameterization Based on Reachability Analysis", IEEE T-RO 2018)
// on a grid in arc length s. With x = ds/dt^2 and u = d2s/dt2 constant over each grid interval,
// x(s_{i+1}) = x(s_i) + 2 (s_{i+1} - s_i) u_i, and the joint constraints
//   |q'(s) ds/dt| <= v_max,   |q'(s) u + q''(s) x| <= a_max
// are linear in (x, u) at each grid point. A backward pass computes the largest x from which the
// arm can still stop at the end (the controllable sets, intervals [0, K_i]); a greedy forward pass
// takes the largest admissible u that stays inside them, which is time-optimal for the grid.
// Chosen over TOTG's switching-point integration because it needs no switching-point search, which
// is where TOTG implementations fail numerically, and costs O(grid * dof).
//
// On straight pieces q'' = 0 and q' is constant, so the constraints hold exactly everywhere. On
// arcs they are imposed at both ends of every interval, which leaves a second-order excess inside
// it (measured below 4e-5 of the limit at 0.01 rad of turn per interval); the arcs' limit margin
// absorbs it.
#include <vector>

#include "services/path/lib/blended_path.h"
#include "services/path/lib/planning_space.h"

namespace cellplan::path {

struct SpeedProfileOptions {
  // Grid: on lines it only decides where the speed switches between its bounds (0.05 rad costs
  // < 0.05 % of duration against 0.005 rad); on arcs it bounds the excess between grid points.
  double line_step = 0.05;       // rad of path per grid interval on straight pieces
  double arc_step = 0.01;        // rad of turn per grid interval on arcs
  double limit_margin = 0.9999;  // fraction of the velocity and acceleration limits used on arcs
};

// The timed path: grid positions s_i, squared speeds x_i, path accelerations u_i (per interval)
// and times t_i. At rest at both ends and at every BlendedPath::Stops() position.
struct SpeedProfile {
  std::vector<double> s, x, u, t;
  std::vector<int> piece;  // piece of interval i
  double duration = 0;
  // Path position, speed and acceleration at time t (clamped to [0, duration]).
  void At(double t, double* s_out, double* sd, double* sdd, size_t* interval) const;
};

SpeedProfile TimeOptimalSpeed(const BlendedPath& path, const Joints& v_max, const Joints& a_max,
                              const SpeedProfileOptions& options = {});

}  // namespace cellplan::path
