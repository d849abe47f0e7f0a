#pragma once
// Forward kinematics along the robot's kinematic chain (RobotModel::chain): the one FK of the
// project, for presets (chain built from the DH table) and URDF robots alike.
#include <array>

#include "common/kinematics/robot_model.h"

namespace cellplan::kinematics {

// The standard DH transform of one row at joint angle q (theta = q + theta_offset):
// Rz(theta) * Tz(d) * Tx(a) * Rx(alpha). Used by the closed-form IK's model, not by FK.
Eigen::Isometry3d DhTransform(const DhRow& row, double q);

// The flange in the robot base frame: chain.root * prod_i (origin_i * Rot(axis_i, q_i)) * chain.tip.
Eigen::Isometry3d FlangeInBase(const RobotModel& robot, const Joints& q);

// TCP pose in the cell frame: base * flange(q) * Translation(0, 0, tcp_offset_z).
Eigen::Isometry3d ForwardKinematics(const RobotModel& robot, const Joints& q);

// Indices into LinkFrames.
inline constexpr int kRootFrame = 0;           // the chain's root link (presets: the base frame)
inline constexpr int kFlangeFrame = kDof + 1;  // 7
inline constexpr int kTcpFrame = kDof + 2;     // 8

// Frames in the cell frame: [0] the root link, [i] the child link frame of joint i (i = 1..6),
// [7] the flange, [8] the TCP.
std::array<Eigen::Isometry3d, kDof + 3> LinkFrames(const RobotModel& robot, const Joints& q);

// Geometric Jacobian of the flange in the base frame (rows: linear velocity, angular velocity).
Eigen::Matrix<double, 6, kDof> FlangeJacobian(const RobotModel& robot, const Joints& q);

}  // namespace cellplan::kinematics
