#pragma once
// The arm's joint vector: the one definition of kDof and Joints (rad, one entry per joint from
// the base to the last wrist), shared by kinematics, collision, motion time and path planning.
#include <Eigen/Core>

namespace cellplan::kinematics {

inline constexpr int kDof = 6;
using Joints = Eigen::Matrix<double, kDof, 1>;

}  // namespace cellplan::kinematics
