#pragma once
// Timing of a joint-space polyline within v_max and a_max per joint.
//
// We blend through waypoints without stopping: linear segments with parabolic blends (LSPB, Craig's
// multi-point scheme), all joints sharing the segment and blend times so the arm stays on the
// joint-space line between blends. Stopping at every waypoint (synchronised trapezoids) would cost
// an extra deceleration and acceleration per waypoint, about v_max/a_max each. A blend cuts the
// corner, so each blend's curve is densely checked; where one is not collision-free the trajectory
// stops exactly at that waypoint instead (there the rest-to-rest trapezoid is used), and the chains
// in between are timed again. A single segment is the synchronised trapezoid of
// common/motion/motion_time.h, so a straight move takes exactly MoveTime.
//
// Output: samples every `sample_period` (default 8 ms, the UR servoj period at 125 Hz) from t = 0,
// plus the exact final point at rest. Positions at a sample are exact, not integrated.
#include <vector>

#include "services/path/lib/dense_validator.h"
#include "services/path/lib/planning_space.h"

namespace cellplan::path {

struct TimingOptions {
  double sample_period = 0.008;  // s
  bool blend = true;             // false: stop at every waypoint
  bool check_blends = true;      // dense-check each blend's curve (needs space.check)
  DenseCheckOptions dense;
};

struct TimedPoint {
  double t = 0;
  Joints q = Joints::Zero();
  Joints qd = Joints::Zero();
  Joints qdd = Joints::Zero();
};

struct Trajectory {
  std::vector<TimedPoint> points;
  double duration = 0;
  int blends = 0;  // waypoints passed without stopping
  int stops = 0;   // interior waypoints where the arm stops
  int blend_states_checked = 0;
};

// The duration TimeParameterize gives the polyline when every blend is allowed (no checks, no
// samples): the cheap objective of time-aware smoothing. Microseconds for a few waypoints.
double BlendedDuration(const PlanningSpace& space, const std::vector<Joints>& path);

Trajectory TimeParameterize(const PlanningSpace& space, const std::vector<Joints>& path,
                            const TimingOptions& options = {});

}  // namespace cellplan::path
