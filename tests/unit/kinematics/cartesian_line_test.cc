// kinematics::TraceLine: the joint path of a straight TCP line stays within 1 mm of the line, on
// the branch it starts on, and a line the arm cannot follow is refused with a reason.
#include "common/kinematics/cartesian_line.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"

namespace cellplan::kinematics {
namespace {

RobotModel Ur5() {
  RobotModel r = MakePresetRobot("ur5");
  r.tcp_offset_z = 0.15;
  return r;
}

Eigen::Isometry3d ToolDown(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return t;
}

double FromSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double u = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (a + u * (b - a) - p).norm();
}

// Equal up to whole turns on every joint.
bool SameUpToTurns(const Joints& a, const Joints& b, double tol) {
  for (int j = 0; j < kDof; ++j) {
    const double d = std::remainder(a[j] - b[j], 2 * M_PI);
    if (std::abs(d) > tol) return false;
  }
  return true;
}

TEST(CartesianLine, EveryBranchTracesAStraightLineAndEndsOnItsOwnBranch) {
  const RobotModel robot = Ur5();
  const Eigen::Isometry3d grasp = ToolDown(0.40, -0.30, 0.04);
  const IkResult at_grasp = SolveIk(robot, grasp);
  ASSERT_FALSE(at_grasp.solutions.empty());
  // 5 cm up in the cell frame (a retreat), then 5 cm back along the tool z (an approach start).
  Eigen::Isometry3d up = grasp;
  up.pretranslate(Eigen::Vector3d(0, 0, 0.05));
  const IkResult at_up = SolveIk(robot, up);
  int traced = 0;
  for (const IkSolution& s : at_grasp.solutions) {
    const LineTrace t = TraceLine(robot, s.q, up);
    if (!t.ok) continue;  // some branches meet a singularity or a limit: refused, with a reason
    ++traced;
    ASSERT_GE(t.q.size(), 25u);  // 2 mm steps over 5 cm
    EXPECT_LE(t.max_deviation, 0.001);
    for (size_t i = 0; i < t.q.size(); ++i) {
      const Eigen::Vector3d p = ForwardKinematics(robot, t.q[i]).translation();
      EXPECT_LE(FromSegment(p, grasp.translation(), up.translation()), 0.001);
      if (i > 0) {
        EXPECT_LE((t.q[i] - t.q[i - 1]).cwiseAbs().maxCoeff(), 0.05) << "a joint jumps";
        const Eigen::Vector3d mid = ForwardKinematics(robot, 0.5 * (t.q[i] + t.q[i - 1])).translation();
        EXPECT_LE(FromSegment(mid, grasp.translation(), up.translation()), 0.001);
      }
    }
    // One branch: the end is the closed-form solution of the start's branch at the end pose.
    bool same_branch = false, other_branch = false;
    for (const IkSolution& e : at_up.solutions) {
      if (!SameUpToTurns(e.q, t.q.back(), 1e-6)) continue;
      (e.branch == s.branch ? same_branch : other_branch) = true;
    }
    EXPECT_TRUE(same_branch) << "branch " << s.branch;
    EXPECT_FALSE(other_branch);
    EXPECT_LT((ForwardKinematics(robot, t.q.back()).translation() - up.translation()).norm(), 1e-9);
  }
  EXPECT_GE(traced, 4);
}

TEST(CartesianLine, ALineOutOfReachIsRefusedWithItsReason) {
  const RobotModel robot = Ur5();
  const Eigen::Isometry3d grasp = ToolDown(0.40, -0.30, 0.04);
  const IkResult ik = SolveIk(robot, grasp);
  ASSERT_FALSE(ik.solutions.empty());
  Eigen::Isometry3d far = grasp;
  far.pretranslate(Eigen::Vector3d(2.0, 0, 0));  // beyond the UR5's reach
  const LineTrace t = TraceLine(robot, ik.solutions[0].q, far);
  EXPECT_FALSE(t.ok);
  EXPECT_NE(t.reason.find("% of the line"), std::string::npos) << t.reason;
}

TEST(CartesianLine, JointLimitsAreChecked) {
  RobotModel robot = Ur5();
  const Eigen::Isometry3d grasp = ToolDown(0.40, -0.30, 0.04);
  const IkResult ik = SolveIk(robot, grasp);
  ASSERT_FALSE(ik.solutions.empty());
  const Joints q = ik.solutions[0].q;
  Eigen::Isometry3d up = grasp;
  up.pretranslate(Eigen::Vector3d(0, 0, 0.05));
  const LineTrace free = TraceLine(robot, q, up);
  ASSERT_TRUE(free.ok) << free.reason;
  // Limits that admit the start but not the rest of the line.
  const Joints moved = free.q.back() - q;
  int j = 0;
  moved.cwiseAbs().maxCoeff(&j);
  (moved[j] > 0 ? robot.upper[j] : robot.lower[j]) = q[j] + 0.5 * moved[j];
  const LineTrace limited = TraceLine(robot, q, up);
  EXPECT_FALSE(limited.ok);
  EXPECT_NE(limited.reason.find("leaves its limits"), std::string::npos) << limited.reason;
  LineOptions unchecked;
  unchecked.check_limits = false;
  EXPECT_TRUE(TraceLine(robot, q, up, unchecked).ok);
}

}  // namespace
}  // namespace cellplan::kinematics
