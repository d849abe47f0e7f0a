#pragma once
#include <array>

#include "common/kinematics/robot_model.h"

namespace cellplan::kinematics {

// The standard DH transform of one row at joint angle q (theta = q + theta_offset):
// Rz(theta) * Tz(d) * Tx(a) * Rx(alpha).
Eigen::Isometry3d DhTransform(const DhRow& row, double q);

// The flange (DH frame 6) in the robot base frame.
Eigen::Isometry3d FlangeInBase(const RobotModel& robot, const Joints& q);

// TCP pose in the cell frame: base * flange(q) * Translation(0, 0, tcp_offset_z).
Eigen::Isometry3d ForwardKinematics(const RobotModel& robot, const Joints& q);

// Frames in the cell frame: [0] the base, [i] the DH frame after joint i (i = 1..6, [6] = flange),
// [7] the TCP.
std::array<Eigen::Isometry3d, kDof + 2> LinkFrames(const RobotModel& robot, const Joints& q);

}  // namespace cellplan::kinematics
