#pragma once
// A six-joint arm of the Universal Robots geometry (three parallel axes), described by a standard
// DH table, with its limits and its place in the cell.
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace cellplan::kinematics {

inline constexpr int kDof = 6;
using Joints = Eigen::Matrix<double, kDof, 1>;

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

// ur3, ur3e, ur5, ur5e, ur10, ur10e. Throws StatusError(INVALID_ARGUMENT, field) for other names.
RobotModel MakePresetRobot(std::string_view preset, std::string_view field = "robot.preset");
const std::vector<std::string>& PresetNames();

}  // namespace cellplan::kinematics
