#pragma once
// Timing of a joint-space polyline within v_max and a_max per joint, without stopping at interior
// waypoints.
//
// Default (kTimeOptimal): the polyline's corners are rounded by circular blends of at most
// `max_deviation` (BlendedPath, Kunz & Stilman 2012) and the speed along that path is the
// time-optimal one under the joint limits (TimeOptimalSpeed, reachability analysis). Each blend arc
// is densely checked; one that collides is retried with a quarter of its deviation, down to 1/64
// of max_deviation, and then becomes a stop at its waypoint. The straight pieces are parts of the polyline's segments,
// which the caller has checked, so the whole executed path is validated. A single segment is the
// time-optimal trapezoid along it (equal to MoveTime when v_max/a_max is the same on every joint,
// as on the UR presets).
//
// kParabolicBlends: the former linear segments with parabolic blends (LSPB, Craig's multi-point
// scheme) with blend times shared by all joints; kept for the A/B bench.
//
// Output: samples every `sample_period` (default 8 ms, the UR servoj period at 125 Hz) from t = 0,
// plus the exact final point at rest. Positions at a sample are exact, not integrated.
#include <vector>

#include "services/path/lib/dense_validator.h"
#include "services/path/lib/path_velocity.h"
#include "services/path/lib/planning_space.h"

namespace cellplan::path {

enum class TimingMethod { kTimeOptimal, kParabolicBlends };

struct TimingOptions {
  TimingMethod method = TimingMethod::kTimeOptimal;
  double sample_period = 0.008;  // s
  bool blend = true;             // false: stop at every waypoint
  bool check_blends = true;      // dense-check each blend's curve (needs space.check)
  // kTimeOptimal: largest distance (rad, joint-space Euclidean) of a blend arc from its waypoint.
  double max_deviation = 1.0;
  SpeedProfileOptions speed;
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
  double max_deviation = 0;  // largest distance of the executed path from a waypoint it blends
};

// The duration TimeParameterize gives the polyline when every blend is allowed (no checks, no
// samples): the cheap objective of time-aware smoothing. Tens of microseconds.
double BlendedDuration(const PlanningSpace& space, const std::vector<Joints>& path,
                       const TimingOptions& options = {});

Trajectory TimeParameterize(const PlanningSpace& space, const std::vector<Joints>& path,
                            const TimingOptions& options = {});

}  // namespace cellplan::path
