#pragma once
// The motion-time model: each joint follows a trapezoidal velocity profile (triangular when v_max
// is not reached); joints move together, so a move lasts as long as its slowest joint.
#include <span>

#include "common/kinematics/joints.h"

namespace cellplan::motion {

// Time for one joint to travel |distance| rad from rest to rest.
// t = d/v + v/a if d >= v^2/a, else 2*sqrt(d/a).
double JointMoveTime(double distance, double v_max, double a_max);

// Time of the synchronised move from `from` to `to`: the maximum over joints of JointMoveTime.
// All spans have the same length.
double MoveTime(std::span<const double> from, std::span<const double> to,
                std::span<const double> v_max, std::span<const double> a_max);
// The same for the arm's joint vectors: the one wrapper every caller uses.
double MoveTime(const kinematics::Joints& from, const kinematics::Joints& to,
                const kinematics::Joints& v_max, const kinematics::Joints& a_max);

// A rest-to-rest trapezoidal profile stretched to `duration` (>= the joint's minimum time), so that
// all joints of a move start and stop together. Scaling keeps the same shape: accelerate for
// t_acc, cruise, brake for t_acc.
struct TrapezoidProfile {
  double distance = 0;  // signed, rad
  double duration = 0;  // s
  double t_acc = 0;     // s; equals duration/2 for a triangular profile
  double v_peak = 0;    // signed, rad/s
  double accel = 0;     // signed, rad/s^2

  // Position offset from the start, velocity and acceleration at time t in [0, duration].
  void Sample(double t, double* pos, double* vel, double* acc) const;
};

// The profile covering `distance` in exactly `duration` while respecting v_max and a_max, using the
// same acceleration ratio as the joint's fastest profile. `duration` must be >= JointMoveTime.
TrapezoidProfile MakeSynchronisedProfile(double distance, double duration, double v_max,
                                         double a_max);

}  // namespace cellplan::motion
