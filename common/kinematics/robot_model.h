#pragma once
// A six-joint arm of the Universal Robots geometry (three parallel axes), described by a standard
// DH table, with its limits and its place in the cell.
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "common/kinematics/joints.h"

namespace cellplan::kinematics {

// Default joint acceleration limit, rad/s^2, for every joint of every preset. Universal Robots
// publish joint speeds but no per-joint acceleration limit; pi rad/s^2 (180 deg/s^2) reaches the
// UR5's 180 deg/s in 1 s, a little above URScript's movej default (1.4 rad/s^2) and well inside
// what the arms do under load. Override per joint with RobotModel.a_max.
inline constexpr double kDefaultAccelerationLimit = M_PI;

struct DhRow {
  double d = 0;             // m
  double a = 0;             // m
  double alpha = 0;         // rad
  double theta_offset = 0;  // rad
};

struct RobotModel {
  std::string model;  // preset name, or "custom"
  std::array<DhRow, kDof> dh{};
  Joints lower = Joints::Constant(-2 * M_PI);
  Joints upper = Joints::Constant(2 * M_PI);
  Joints v_max = Joints::Constant(M_PI);      // rad/s
  Joints a_max = Joints::Constant(M_PI);      // rad/s^2
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();  // base frame in the cell frame
  double tcp_offset_z = 0;                    // m along the flange z axis
  std::array<std::string, kDof> joint_names{};
  // Radii (m) of the primitive capsule model for links 0 (base) .. 6 (wrist 3 / flange).
  std::array<double, kDof + 1> link_radius{};
};

// The standard DH table of the UR geometry: alpha = (pi/2, 0, 0, pi/2, -pi/2, 0), a1 = a4 = a5 = a6 = 0.
std::array<DhRow, kDof> UrDhTable(double d1, double a2, double a3, double d4, double d5, double d6);

// A model with the UR defaults (limits +-2pi, elbow +-pi; 180 deg/s; kDefaultAccelerationLimit;
// UR joint names; UR5-sized link radii) and an all-zero DH table to be filled in; model = "custom".
RobotModel MakeDefaultRobot();

// Throws StatusError(INVALID_ARGUMENT, "<field>[i].<member>") unless `dh` has the UR geometry the
// closed-form IK needs: alpha = (pi/2, 0, 0, pi/2, -pi/2, 0) and a1 = a4 = a5 = a6 = 0 (within
// 1e-9), a2, a3 non-zero, all finite. d2 and d3 may be non-zero (they add to d4).
void CheckUrGeometry(const std::array<DhRow, kDof>& dh, const std::string& field);

// ur3, ur3e, ur5, ur5e, ur10, ur10e. Throws StatusError(INVALID_ARGUMENT, field) for other names.
RobotModel MakePresetRobot(std::string_view preset, std::string_view field = "robot.preset");
const std::vector<std::string>& PresetNames();

}  // namespace cellplan::kinematics
