#pragma once
// Closed-form inverse kinematics for arms of the UR geometry: up to 8 branches, each expanded into
// every +-2pi variant inside the joint limits, each checked by forward kinematics.
#include <array>
#include <string>
#include <vector>

#include "common/kinematics/robot_model.h"

namespace cellplan::kinematics {

struct IkOptions {
  double position_tolerance = 1e-6;  // m
  double rotation_tolerance = 1e-6;  // rad
};

enum class IkRejectReason { kOutOfReach, kFkMiss, kJointLimit };
const char* IkRejectReasonName(IkRejectReason reason);

struct IkSolution {
  Joints q;
  int branch = 0;  // 0..7
};

struct IkRejection {
  int branch = -1;  // -1: the pose as a whole is out of reach
  IkRejectReason reason = IkRejectReason::kOutOfReach;
  Joints q = Joints::Zero();  // the offending solution, when there is one
  std::string detail;
};

struct IkResult {
  std::vector<IkSolution> solutions;  // within limits, FK-verified
  std::vector<IkRejection> rejected;  // why each branch (or the pose) was dropped
};

// Position (m) and rotation angle (rad) between two poses.
struct PoseError {
  double position = 0;
  double rotation = 0;
};
PoseError ComparePoses(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

// `tcp_pose` is the TCP in the cell frame. Wrist singularities (q5 ~ 0) give a defined answer
// (q6 = 0 convention), never NaN. Solutions of one branch are consecutive and differ only by
// multiples of 2pi (same geometry). Branches the elbow cannot reach are rejected as kOutOfReach;
// a pose with no solution at all gives one kOutOfReach rejection with branch -1.
IkResult SolveIk(const RobotModel& robot, const Eigen::Isometry3d& tcp_pose,
                 const IkOptions& options = {});

// The raw closed form on DH frame 6 in DH frame 0 (for presets: the flange in the robot base
// frame; in general dh_base^-1 * flange * dh_tool^-1): writes up to 8 solutions, wrapped to
// (-pi, pi], and returns how many. No limit or FK checks; for benchmarks and SolveIk.
// `robot.dh` must have the UR geometry (CheckUrGeometry; presets and RobotFromProto ensure it).
// For a calibrated UR (IkSolverKind::kUrClosedFormRefined) SolveIk refines each solution with
// RefineOnChain.
// `reach_slack`: how far beyond +-1 the elbow's cosine may be clamped (rounding at the boundary).
int ClosedFormIk(const RobotModel& robot, const Eigen::Isometry3d& flange_in_base,
                 std::array<Joints, 8>* solutions, std::array<int, 8>* branches,
                 double reach_slack = 1e-9);

// Newton on the six joints along the chain until the flange (robot base frame) is within
// `tolerance` (m and rad) of the target. Returns false if it does not get there (then `q` holds the
// last iterate, which SolveIk's FK check rejects).
bool RefineOnChain(const RobotModel& robot, const Eigen::Isometry3d& flange_in_base, Joints* q,
                   double tolerance = 1e-12, int max_iterations = 20);

}  // namespace cellplan::kinematics
