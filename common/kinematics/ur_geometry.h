#pragma once
// Recognises a UR-family arm in a kinematic chain: derives the DH table of the UR geometry (three
// parallel axes) from the joint origins and axes, and proves it by FK agreement, so that the
// closed-form IK can serve a robot read from a URDF.
#include <string>

#include "common/kinematics/robot_model.h"

namespace cellplan::kinematics {

struct UrFit {
  std::array<DhRow, kDof> dh{};  // exact, or the nominal table of a calibrated arm
  Eigen::Isometry3d dh_base = Eigen::Isometry3d::Identity();  // DH frame 0 in the base frame
  Eigen::Isometry3d dh_tool = Eigen::Isometry3d::Identity();  // flange in DH frame 6
  IkSolverKind kind = IkSolverKind::kUrClosedForm;
  double max_position_error = 0;  // m, DH FK vs chain FK over the random configurations
  double max_rotation_error = 0;  // rad
};

// Exact when the DH FK agrees with the chain within 1e-9 m and 1e-9 rad on 200 random
// configurations (fixed seed) and the table passes CheckUrGeometry. A chain within 20 mm /
// 0.05 rad of a UR geometry (a calibrated UR) gets the nominal table and kUrClosedFormRefined.
// Anything else throws StatusError(INVALID_ARGUMENT, field) saying which joints break the
// UR geometry.
UrFit FitUrGeometry(const KinematicChain& chain, const std::string& field);

// Sets robot->dh, dh_base, dh_tool and ik_solver from FitUrGeometry(robot->chain).
void ConfigureUrIk(RobotModel* robot, const std::string& field);

}  // namespace cellplan::kinematics
