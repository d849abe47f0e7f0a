#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_model.h"
#include "common/status/status.h"

namespace cellplan::kinematics {
namespace {

Joints RandomConfig(const RobotModel& robot, std::mt19937_64& rng) {
  Joints q;
  for (int j = 0; j < kDof; ++j) {
    q[j] = std::uniform_real_distribution<double>(robot.lower[j], robot.upper[j])(rng);
  }
  return q;
}

// Largest joint difference modulo 2pi.
double AngleDistance(const Joints& a, const Joints& b) {
  double worst = 0;
  for (int j = 0; j < kDof; ++j) {
    worst = std::max(worst, std::abs(std::remainder(a[j] - b[j], 2 * M_PI)));
  }
  return worst;
}

TEST(ForwardKinematics, Ur5ZeroConfigGivesPublishedFlange) {
  const RobotModel ur5 = MakePresetRobot("ur5");
  const Eigen::Isometry3d f = ForwardKinematics(ur5, Joints::Zero());
  // a2 + a3, -(d4 + d6), d1 - d5 with the flange z axis along -y.
  EXPECT_NEAR(f.translation().x(), -0.81725, 1e-9);
  EXPECT_NEAR(f.translation().y(), -0.19145, 1e-9);
  EXPECT_NEAR(f.translation().z(), -0.005491, 1e-9);
  EXPECT_NEAR(f.linear().col(2).y(), -1, 1e-12);
}

TEST(ForwardKinematics, TcpOffsetAndBasePose) {
  RobotModel ur5 = MakePresetRobot("ur5");
  const Joints q = (Joints() << 0.3, -1.2, 1.1, -0.4, 0.9, 0.2).finished();
  const Eigen::Isometry3d flange = ForwardKinematics(ur5, q);
  ur5.tcp_offset_z = 0.15;
  ur5.base = Eigen::Translation3d(1, 2, 3) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  const Eigen::Isometry3d tcp = ForwardKinematics(ur5, q);
  const Eigen::Isometry3d expected = ur5.base * flange * Eigen::Translation3d(0, 0, 0.15);
  EXPECT_TRUE(tcp.isApprox(expected, 1e-12));
  const auto frames = LinkFrames(ur5, q);
  EXPECT_TRUE(frames[0].isApprox(ur5.base, 1e-12));
  EXPECT_TRUE(frames[kTcpFrame].isApprox(tcp, 1e-12));
  EXPECT_TRUE((ur5.base.inverse() * frames[kFlangeFrame]).isApprox(FlangeInBase(ur5, q), 1e-12));
}

TEST(ForwardKinematics, DemoParkConfig) {
  // The issue: UR5 with a 0.15 m TCP at (pi/2, -pi/2, pi/2, -pi/2, -pi/2, 0) parks near
  // (0.11, -0.49, 0.28).
  RobotModel ur5 = MakePresetRobot("ur5");
  ur5.tcp_offset_z = 0.15;
  const Joints q = (Joints() << M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0).finished();
  const Eigen::Vector3d p = ForwardKinematics(ur5, q).translation();
  EXPECT_NEAR(p.x(), 0.11, 0.01);
  EXPECT_NEAR(p.y(), -0.49, 0.01);
  EXPECT_NEAR(p.z(), 0.28, 0.01);
}

class RoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(RoundTrip, TenThousandRandomConfigs) {
  const RobotModel robot = MakePresetRobot(GetParam());
  std::mt19937_64 rng(12345);
  int missing = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const Joints q = RandomConfig(robot, rng);
    const Eigen::Isometry3d pose = ForwardKinematics(robot, q);
    const IkResult r = SolveIk(robot, pose);
    ASSERT_FALSE(r.solutions.empty()) << "trial " << trial;
    bool found = false;
    // FK of each branch's first solution; its 2pi variants must equal it modulo 2pi (same FK).
    const Joints* representative = nullptr;
    int last_branch = -1;
    for (const IkSolution& s : r.solutions) {
      if (s.branch != last_branch) {
        const PoseError e = ComparePoses(ForwardKinematics(robot, s.q), pose);
        ASSERT_LE(e.position, 1e-6) << "trial " << trial << " branch " << s.branch;
        ASSERT_LE(e.rotation, 1e-6) << "trial " << trial << " branch " << s.branch;
        representative = &s.q;
        last_branch = s.branch;
      } else {
        ASSERT_LT(AngleDistance(s.q, *representative), 1e-9);
      }
      ASSERT_TRUE(((s.q - robot.lower).array() >= 0).all());
      ASSERT_TRUE(((robot.upper - s.q).array() >= 0).all());
      if (AngleDistance(s.q, q) < 1e-6) found = true;
    }
    // Only at an exact wrist singularity may the original q6 be replaced by the q6 = 0 convention.
    if (!found) {
      ++missing;
      EXPECT_LT(std::abs(std::sin(q[4])), 1e-6) << "trial " << trial;
    }
  }
  EXPECT_EQ(missing, 0);
}

INSTANTIATE_TEST_SUITE_P(Presets, RoundTrip,
                         ::testing::Values("ur3", "ur3e", "ur5", "ur5e", "ur10", "ur10e"));

TEST(InverseKinematics, EightBranchesAndTwoPiVariants) {
  const RobotModel ur5 = MakePresetRobot("ur5");
  const Joints q = (Joints() << 0.3, -1.2, 1.1, -0.4, 0.9, 0.2).finished();
  const IkResult r = SolveIk(ur5, ForwardKinematics(ur5, q));
  std::array<int, 8> per_branch{};
  for (const IkSolution& s : r.solutions) per_branch[s.branch]++;
  // 5 joints with +-2pi limits, each with two variants; the elbow (+-pi) has one.
  for (int b = 0; b < 8; ++b) EXPECT_EQ(per_branch[b], 32) << "branch " << b;
  EXPECT_TRUE(r.rejected.empty());
}

TEST(InverseKinematics, RawClosedFormWrapsToPi) {
  const RobotModel ur10 = MakePresetRobot("ur10");
  const Joints q = (Joints() << -2.5, -0.7, 2.0, 1.0, -1.5, 3.0).finished();
  std::array<Joints, 8> sols;
  std::array<int, 8> branches;
  const int n = ClosedFormIk(ur10, FlangeInBase(ur10, q), &sols, &branches);
  ASSERT_EQ(n, 8);
  bool found = false;
  for (int i = 0; i < n; ++i) {
    EXPECT_TRUE((sols[i].array() > -M_PI - 1e-12).all() && (sols[i].array() <= M_PI + 1e-12).all());
    if (AngleDistance(sols[i], q) < 1e-9) found = true;
  }
  EXPECT_TRUE(found);
}

TEST(InverseKinematics, WristSingularityGivesDefinedAnswer) {
  const RobotModel ur5 = MakePresetRobot("ur5");
  const Joints q = (Joints() << 0.4, -1.0, 1.2, -0.7, 0.0, 0.8).finished();
  const Eigen::Isometry3d pose = ForwardKinematics(ur5, q);
  const IkResult r = SolveIk(ur5, pose);
  ASSERT_FALSE(r.solutions.empty());
  bool has_zero_q6 = false;
  for (const IkSolution& s : r.solutions) {
    EXPECT_TRUE(s.q.allFinite());
    const PoseError e = ComparePoses(ForwardKinematics(ur5, s.q), pose);
    EXPECT_LE(e.position, 1e-6);
    EXPECT_LE(e.rotation, 1e-6);
    if (std::abs(std::remainder(s.q[5], 2 * M_PI)) < 1e-12 &&
        std::abs(std::remainder(s.q[4], 2 * M_PI)) < 1e-9) {
      has_zero_q6 = true;
    }
  }
  EXPECT_TRUE(has_zero_q6);
}

TEST(InverseKinematics, OutOfReachPose) {
  const RobotModel ur5 = MakePresetRobot("ur5");
  const Eigen::Isometry3d far(Eigen::Translation3d(2.0, 0, 0.3));
  const IkResult r = SolveIk(ur5, far);
  EXPECT_TRUE(r.solutions.empty());
  ASSERT_FALSE(r.rejected.empty());
  for (const IkRejection& rej : r.rejected) EXPECT_EQ(rej.reason, IkRejectReason::kOutOfReach);
  // The wrist centre on the base axis: inside the d4 cylinder, no shoulder solution.
  const Eigen::Isometry3d on_axis(Eigen::Translation3d(0, 0, 0.5));
  const IkResult r2 = SolveIk(ur5, on_axis);
  EXPECT_TRUE(r2.solutions.empty());
  ASSERT_EQ(r2.rejected.size(), 1u);
  EXPECT_EQ(r2.rejected[0].branch, -1);
}

TEST(InverseKinematics, NonFinitePoseGivesNoSolutionNotACrash) {
  const RobotModel ur5 = MakePresetRobot("ur5");
  for (double bad : {std::nan(""), HUGE_VAL}) {
    Eigen::Isometry3d pose(Eigen::Translation3d(0.3, 0.2, 0.1));
    pose.linear()(1, 1) = bad;
    const IkResult r = SolveIk(ur5, pose);
    EXPECT_TRUE(r.solutions.empty());
    EXPECT_FALSE(r.rejected.empty());
  }
}

TEST(InverseKinematics, JointLimitRejection) {
  RobotModel ur5 = MakePresetRobot("ur5");
  const Joints q = (Joints() << 0.3, -1.2, 1.1, -0.4, 0.9, 0.2).finished();
  ur5.lower[0] = 0.2;
  ur5.upper[0] = 0.4;  // only base angles near 0.3 allowed
  const IkResult r = SolveIk(ur5, ForwardKinematics(ur5, q));
  ASSERT_FALSE(r.solutions.empty());
  for (const IkSolution& s : r.solutions) {
    EXPECT_GE(s.q[0], 0.2);
    EXPECT_LE(s.q[0], 0.4);
  }
  int limit_rejections = 0;
  for (const IkRejection& rej : r.rejected) {
    if (rej.reason == IkRejectReason::kJointLimit) {
      ++limit_rejections;
      EXPECT_NE(rej.detail.find("shoulder_pan_joint"), std::string::npos) << rej.detail;
    }
  }
  EXPECT_EQ(limit_rejections, 4);  // the other shoulder branch: 4 solutions
}

TEST(InverseKinematics, FkMissWithImpossibleTolerance) {
  const RobotModel ur5 = MakePresetRobot("ur5");
  const Joints q = (Joints() << 0.3, -1.2, 1.1, -0.4, 0.9, 0.2).finished();
  IkOptions opt;
  opt.position_tolerance = -1;  // nothing passes
  const IkResult r = SolveIk(ur5, ForwardKinematics(ur5, q), opt);
  EXPECT_TRUE(r.solutions.empty());
  ASSERT_EQ(r.rejected.size(), 8u);
  for (const IkRejection& rej : r.rejected) EXPECT_EQ(rej.reason, IkRejectReason::kFkMiss);
}

TEST(InverseKinematics, CustomDhWithOffsetsBaseAndTcp) {
  // A made-up arm of the UR geometry, with theta offsets, d2/d3 offsets, a base pose and a TCP.
  RobotModel robot = MakeDefaultRobot();
  auto dh = UrDhTable(0.2, -0.5, -0.45, 0.12, 0.1, 0.09);
  dh[1].d = 0.03;
  dh[2].d = -0.01;
  dh[1].theta_offset = -M_PI / 2;
  dh[3].theta_offset = 0.3;
  dh[5].theta_offset = 1.0;
  SetDhTable(&robot, dh);
  robot.base = Eigen::Translation3d(0.5, -0.2, 0.8) *
               Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());  // mounted upside down
  robot.tcp_offset_z = 0.2;
  EXPECT_NO_THROW(CheckUrGeometry(robot.dh, "robot.dh"));
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    const Joints q = RandomConfig(robot, rng);
    const Eigen::Isometry3d pose = ForwardKinematics(robot, q);
    const IkResult r = SolveIk(robot, pose);
    bool found = false;
    for (const IkSolution& s : r.solutions) {
      const PoseError e = ComparePoses(ForwardKinematics(robot, s.q), pose);
      ASSERT_LE(e.position, 1e-6);
      ASSERT_LE(e.rotation, 1e-6);
      if (AngleDistance(s.q, q) < 1e-6) found = true;
    }
    EXPECT_TRUE(found) << "trial " << trial;
  }
}

TEST(RobotModel, PresetsAndErrors) {
  EXPECT_EQ(PresetNames().size(), 6u);
  const RobotModel ur5 = MakePresetRobot("ur5");
  EXPECT_DOUBLE_EQ(ur5.dh[0].d, 0.089159);
  EXPECT_DOUBLE_EQ(ur5.dh[1].a, -0.425);
  EXPECT_DOUBLE_EQ(ur5.dh[2].a, -0.39225);
  EXPECT_DOUBLE_EQ(ur5.dh[3].d, 0.10915);
  EXPECT_DOUBLE_EQ(ur5.dh[4].d, 0.09465);
  EXPECT_DOUBLE_EQ(ur5.dh[5].d, 0.0823);
  EXPECT_NEAR(ur5.v_max[0], M_PI, 1e-12);
  EXPECT_NEAR(ur5.upper[2], M_PI, 1e-12);
  EXPECT_NEAR(ur5.upper[0], 2 * M_PI, 1e-12);
  EXPECT_EQ(ur5.joint_names[0], "shoulder_pan_joint");
  const RobotModel ur10 = MakePresetRobot("ur10");
  EXPECT_NEAR(ur10.v_max[0], 120 * M_PI / 180, 1e-12);
  EXPECT_NEAR(ur10.v_max[5], M_PI, 1e-12);
  try {
    MakePresetRobot("ur7", "robot.preset");
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, "robot.preset");
  }
  auto dh = ur5.dh;
  dh[3].alpha = 0;
  try {
    CheckUrGeometry(dh, "robot.dh");
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.dh[3].alpha");
  }
}

}  // namespace
}  // namespace cellplan::kinematics
