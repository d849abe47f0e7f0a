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

// The raw closed form on a flange pose in the robot base frame: writes up to 8 solutions, wrapped to
// (-pi, pi], and returns how many. No limit or FK checks; for benchmarks and SolveIk.
// `robot.dh` must have the UR geometry (CheckUrGeometry; presets and RobotFromProto ensure it).
int ClosedFormIk(const RobotModel& robot, const Eigen::Isometry3d& flange_in_base,
                 std::array<Joints, 8>* solutions, std::array<int, 8>* branches);

}  // namespace cellplan::kinematics
