#pragma once
#include <array>

#include "common/kinematics/robot_model.h"

namespace cellplan::kinematics {

// TCP pose in the cell frame: base * flange(q) * Translation(0, 0, tcp_offset_z).
Eigen::Isometry3d ForwardKinematics(const RobotModel& robot, const Joints& q);

// Frames in the cell frame: [0] the base, [i] the DH frame after joint i (i = 1..6, [6] = flange),
// [7] the TCP.
std::array<Eigen::Isometry3d, kDof + 2> LinkFrames(const RobotModel& robot, const Joints& q);

}  // namespace cellplan::kinematics
