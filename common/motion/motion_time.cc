#include "common/motion/motion_time.h"

#include <algorithm>
#include <cmath>

namespace cellplan::motion {

double JointMoveTime(double distance, double v_max, double a_max) {
  const double d = std::abs(distance);
  if (d == 0.0) return 0.0;
  if (d >= v_max * v_max / a_max) return d / v_max + v_max / a_max;
  return 2.0 * std::sqrt(d / a_max);
}

double MoveTime(std::span<const double> from, std::span<const double> to,
                std::span<const double> v_max, std::span<const double> a_max) {
  double t = 0.0;
  for (size_t j = 0; j < from.size(); ++j) {
    t = std::max(t, JointMoveTime(to[j] - from[j], v_max[j], a_max[j]));
  }
  return t;
}

double MoveTime(const kinematics::Joints& from, const kinematics::Joints& to,
                const kinematics::Joints& v_max, const kinematics::Joints& a_max) {
  constexpr size_t n = kinematics::kDof;
  return MoveTime(std::span<const double>(from.data(), n), std::span<const double>(to.data(), n),
                  std::span<const double>(v_max.data(), n), std::span<const double>(a_max.data(), n));
}

TrapezoidProfile MakeSynchronisedProfile(double distance, double duration, double v_max,
                                         double a_max) {
  TrapezoidProfile p;
  p.distance = distance;
  p.duration = duration;
  const double d = std::abs(distance);
  if (d == 0.0 || duration <= 0.0) return p;
  const double sign = distance > 0 ? 1.0 : -1.0;
  // Choose the lowest peak speed that covers d in `duration` with acceleration a_max:
  // d = v*(T - v/a)  =>  v = (a*T - sqrt(a^2 T^2 - 4 a d)) / 2.
  const double a = a_max;
  const double disc = a * a * duration * duration - 4.0 * a * d;
  double v = disc >= 0.0 ? 0.5 * (a * duration - std::sqrt(disc)) : 0.5 * a * duration;
  v = std::min(v, v_max);
  double t_acc = v / a;
  if (2.0 * t_acc > duration) t_acc = 0.5 * duration;
  // Re-derive the acceleration so the area is exactly d (guards rounding at the triangular limit).
  const double cruise = duration - 2.0 * t_acc;
  const double v_exact = d / (t_acc + cruise);
  p.t_acc = t_acc;
  p.v_peak = sign * v_exact;
  p.accel = t_acc > 0 ? sign * v_exact / t_acc : 0.0;
  return p;
}

void TrapezoidProfile::Sample(double t, double* pos, double* vel, double* acc) const {
  t = std::clamp(t, 0.0, duration);
  double x = 0, v = 0, a = 0;
  if (duration <= 0.0 || distance == 0.0) {
    x = t >= duration ? distance : 0.0;
  } else if (t < t_acc) {
    a = accel;
    v = accel * t;
    x = 0.5 * accel * t * t;
  } else if (t <= duration - t_acc) {
    v = v_peak;
    x = 0.5 * accel * t_acc * t_acc + v_peak * (t - t_acc);
  } else {
    const double tr = duration - t;
    a = -accel;
    v = accel * tr;
    x = distance - 0.5 * accel * tr * tr;
  }
  if (pos) *pos = x;
  if (vel) *vel = v;
  if (acc) *acc = a;
}

}  // namespace cellplan::motion
