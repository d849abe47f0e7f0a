#pragma once
// What the path planner needs to know about the arm in one collision context (empty-handed or
// holding one workpiece type): joint limits, speed limits, a state checker and, optionally, the TCP
// position (for the 5 mm TCP step of the dense check). Injected so that the planner is testable
// without the FCL model, and so one CollisionModel can serve every context.
#include <Eigen/Core>
#include <functional>
#include <string>

#include "common/kinematics/joints.h"

namespace cellplan::path {

using kinematics::Joints;
using kinematics::kDof;

struct StateCheck {
  bool valid = true;
  std::string body_a;  // the two bodies that collide, when not valid
  std::string body_b;
};

struct PlanningSpace {
  Joints lower = Joints::Constant(-2 * M_PI);
  Joints upper = Joints::Constant(2 * M_PI);
  Joints v_max = Joints::Constant(M_PI);  // rad/s
  Joints a_max = Joints::Constant(M_PI);  // rad/s^2
  // Must be safe to call from several threads at once.
  std::function<StateCheck(const Joints&)> check;
  // Optional: TCP position in the cell frame. When set, dense checks also keep TCP steps <= 5 mm.
  std::function<Eigen::Vector3d(const Joints&)> tcp;

  bool IsValid(const Joints& q) const { return check(q).valid; }
  bool WithinLimits(const Joints& q) const {
    return (q.array() >= lower.array()).all() && (q.array() <= upper.array()).all();
  }
};

// The planner's distance: time-like (joint travel over v_max), max-norm plus a small Euclidean
// term so that ties are broken towards shorter moves. A metric, so A* with it as heuristic is exact.
inline double MotionCost(const PlanningSpace& space, const Joints& a, const Joints& b) {
  const Eigen::Array<double, kDof, 1> d = ((b - a).array().abs() / space.v_max.array());
  return d.maxCoeff() + 0.1 * d.matrix().norm();
}

}  // namespace cellplan::path
