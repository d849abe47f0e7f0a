#pragma once
// A six-joint arm: its kinematic chain (joint origins and axes, as a URDF gives them, or built from
// a standard DH table for the presets), the DH table of the UR geometry its closed-form IK uses,
// its limits and its place in the cell.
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

// One revolute joint of the chain: the child frame is origin * Rotation(axis, q) in the parent frame.
// Its name is RobotModel::joint_names[i].
struct ChainJoint {
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child frame at q = 0, in the parent
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit, in the child frame
};

// The chain from the robot base frame (the UR controller's base frame) to the flange. Link frame 0
// is the chain's root link (ROS UR: base_link, which is Rz(pi) from the controller's base), link
// frame i the child frame of joint i. The one forward kinematics of the project runs along it.
struct KinematicChain {
  Eigen::Isometry3d root = Eigen::Isometry3d::Identity();  // root link frame in the base frame
  std::array<ChainJoint, kDof> joints{};
  Eigen::Isometry3d tip = Eigen::Isometry3d::Identity();   // flange in link frame 6
};

// How inverse kinematics is solved for the chain.
enum class IkSolverKind {
  kUrClosedForm,         // the chain is a UR geometry: the closed form on `dh` is exact
  kUrClosedFormRefined,  // a calibrated UR: closed form on the nominal `dh`, Newton on the chain
};

struct RobotModel {
  std::string model;  // preset name, "custom", or the URDF's robot name
  KinematicChain chain;
  // The UR-geometry DH table the closed form uses (exact, or nominal for kUrClosedFormRefined):
  // flange = dh_base * DH(q) * dh_tool. Presets and custom tables: dh_base = dh_tool = identity.
  std::array<DhRow, kDof> dh{};
  Eigen::Isometry3d dh_base = Eigen::Isometry3d::Identity();  // DH frame 0 in the base frame
  Eigen::Isometry3d dh_tool = Eigen::Isometry3d::Identity();  // flange in DH frame 6
  IkSolverKind ik_solver = IkSolverKind::kUrClosedForm;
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

// The chain of a standard DH table: joint i+1's origin is DH row i's fixed part
// Rz(theta_offset) Tz(d) Tx(a) Rx(alpha), all axes z; the tip is row 6's fixed part.
KinematicChain ChainFromDh(const std::array<DhRow, kDof>& dh);
// Sets `robot->dh` and the chain built from it (exact closed form, dh_base = dh_tool = identity).
void SetDhTable(RobotModel* robot, const std::array<DhRow, kDof>& dh);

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
