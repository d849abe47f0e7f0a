// Forward kinematics along the chain (presets and URDFs), the UR geometry derived from a URDF, and
// IK on exact and calibrated chains.
#include <gtest/gtest.h>

#include <random>

#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/kinematics/ur_geometry.h"
#include "common/status/status.h"
#include "tests/support/ur_robots.h"

namespace cellplan::kinematics {
namespace {

Joints RandomJoints(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  Joints q;
  for (int j = 0; j < kDof; ++j) q[j] = u(rng);
  return q;
}

Eigen::Isometry3d DhProduct(const RobotModel& r, const Joints& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kDof; ++i) t = t * DhTransform(r.dh[i], q[i]);
  return t;
}

TEST(Chain, PresetChainEqualsDhProduct) {
  std::mt19937_64 rng(1);
  for (const std::string& name : PresetNames()) {
    const RobotModel r = MakePresetRobot(name);
    for (int k = 0; k < 1000; ++k) {
      const Joints q = RandomJoints(rng);
      const PoseError e = ComparePoses(FlangeInBase(r, q), DhProduct(r, q));
      ASSERT_LE(e.position, 1e-12) << name;
      ASSERT_LE(e.rotation, 1e-12) << name;
    }
  }
}

// The URDF chain in the controller's convention equals the closed-form model's FK: same joint
// values, same flange, base frame = ROS "base" (pi about z from base_link).
TEST(Chain, UrdfFkEqualsPresetFk) {
  for (const std::string model : {"ur5", "ur10"}) {
    const RobotModel urdf = RobotFromProto(testing::LoadUrRobot(model));
    const RobotModel preset = MakePresetRobot(model);
    EXPECT_EQ(urdf.ik_solver, IkSolverKind::kUrClosedForm) << model;
    std::mt19937_64 rng(2);
    double worst_p = 0, worst_r = 0;
    for (int k = 0; k < 10000; ++k) {
      const Joints q = RandomJoints(rng);
      const PoseError e = ComparePoses(FlangeInBase(urdf, q), FlangeInBase(preset, q));
      worst_p = std::max(worst_p, e.position);
      worst_r = std::max(worst_r, e.rotation);
    }
    EXPECT_LE(worst_p, 1e-9) << model;
    EXPECT_LE(worst_r, 1e-9) << model;
    // The root link (base_link) is pi about z from the controller's base frame.
    EXPECT_NEAR(urdf.chain.root.linear()(0, 0), -1, 1e-12);
    EXPECT_NEAR(urdf.chain.root.linear()(1, 1), -1, 1e-12);
    EXPECT_EQ(urdf.joint_names[0], "shoulder_pan_joint");
    EXPECT_NEAR(urdf.upper[0], 2 * M_PI, 1e-12);
    EXPECT_NEAR(urdf.upper[2], M_PI, 1e-12);
  }
}

TEST(Chain, DerivedDhAgreesWithChainOnRandomConfigs) {
  const RobotModel urdf = RobotFromProto(testing::LoadUrRobot("ur5"));
  const UrFit fit = FitUrGeometry(urdf.chain, "robot.chain");
  EXPECT_EQ(fit.kind, IkSolverKind::kUrClosedForm);
  EXPECT_LE(fit.max_position_error, 1e-9);
  EXPECT_LE(fit.max_rotation_error, 1e-9);
}

void ExpectIkReaches(const RobotModel& robot, double tol, int poses, uint64_t seed) {
  std::mt19937_64 rng(seed);
  int found_own = 0, regular_poses = 0;
  for (int k = 0; k < poses; ++k) {
    const Joints q = RandomJoints(rng);
    const Eigen::Isometry3d target = ForwardKinematics(robot, q);
    IkOptions opt;
    opt.position_tolerance = tol;
    opt.rotation_tolerance = tol;
    const IkResult r = SolveIk(robot, target, opt);
    ASSERT_FALSE(r.solutions.empty()) << k;
    bool own = false;
    for (const IkSolution& s : r.solutions) {
      const PoseError e = ComparePoses(ForwardKinematics(robot, s.q), target);
      ASSERT_LE(e.position, tol);
      ASSERT_LE(e.rotation, tol);
      own = own || (s.q - q).cwiseAbs().maxCoeff() < 1e-6;
    }
    // Away from the wrist and elbow singularities (where branches merge) the configuration the
    // pose came from is among the answers (limits +-2pi keep every variant, the elbow's +-pi the
    // sampled one).
    const bool regular = std::abs(std::sin(q[4])) > 0.1 && std::abs(std::sin(q[2])) > 0.1;
    if (regular) {
      ++regular_poses;
      found_own += own ? 1 : 0;
    }
  }
  EXPECT_EQ(found_own, regular_poses);
  EXPECT_GT(regular_poses, poses * 3 / 4);
}

TEST(Chain, IkOnUrdfChainIsExact) {
  ExpectIkReaches(RobotFromProto(testing::LoadUrRobot("ur5")), 1e-9, 300, 3);
  ExpectIkReaches(RobotFromProto(testing::LoadUrRobot("ur10")), 1e-9, 300, 4);
}

// A calibrated UR: every joint origin moved by a few tenths of a millimetre and turned by a few
// milliradians, as the controller's calibration yaml does.
TEST(Chain, CalibratedUrIsRefinedToTheTrueChain) {
  v1::RobotModel msg = testing::LoadUrRobot("ur5");
  RobotModel robot = RobotFromProto(msg);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> mm(-0.0004, 0.0004), mrad(-0.003, 0.003);
  for (int i = 0; i < kDof; ++i) {
    Eigen::Isometry3d& o = robot.chain.joints[i].origin;
    o.translation() += Eigen::Vector3d(mm(rng), mm(rng), mm(rng));
    o.linear() = o.linear() * (Eigen::AngleAxisd(mrad(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(mrad(rng), Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
  }
  ConfigureUrIk(&robot, "robot.chain");
  ASSERT_EQ(robot.ik_solver, IkSolverKind::kUrClosedFormRefined);
  const UrFit fit = FitUrGeometry(robot.chain, "robot.chain");
  EXPECT_GT(fit.max_position_error, 1e-5);  // the nominal table alone misses by far more than 1e-9
  ExpectIkReaches(robot, 1e-9, 300, 6);
  // The same through the wire.
  ChainToProto(robot.chain, msg.mutable_chain());
  EXPECT_EQ(RobotFromProto(msg).ik_solver, IkSolverKind::kUrClosedFormRefined);
}

TEST(Chain, NonUrChainIsAnErrorNamingTheJoints) {
  RobotModel robot = MakePresetRobot("ur5");
  robot.chain.joints[2].origin.linear() =
      robot.chain.joints[2].origin.linear() *
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  try {
    ConfigureUrIk(&robot, "robot.chain");
    FAIL() << "expected an error";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.chain");
    EXPECT_NE(e.status().message.find("joint 2 and joint 3"), std::string::npos) << e.status().message;
  }
}

TEST(Chain, WireRoundTripKeepsFk) {
  const v1::RobotModel msg = testing::LoadUrRobot("ur5");
  const RobotModel a = RobotFromProto(msg);
  v1::RobotModel again = msg;
  ChainToProto(a.chain, again.mutable_chain());
  const RobotModel b = RobotFromProto(again);
  std::mt19937_64 rng(7);
  for (int k = 0; k < 100; ++k) {
    const Joints q = RandomJoints(rng);
    EXPECT_LE(ComparePoses(FlangeInBase(a, q), FlangeInBase(b, q)).position, 1e-12);
  }
}

TEST(Chain, BadChainMessagesNameTheField) {
  v1::RobotModel msg = testing::LoadUrRobot("ur5");
  msg.mutable_chain()->mutable_joints(3)->set_axis(0, 2.0);
  try {
    RobotFromProto(msg);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.chain.joints[3].axis");
  }
  msg = testing::LoadUrRobot("ur5");
  msg.mutable_chain()->mutable_joints()->RemoveLast();
  try {
    RobotFromProto(msg);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.chain.joints");
  }
  msg = testing::LoadUrRobot("ur5");
  msg.set_preset("ur5");
  try {
    RobotFromProto(msg);
    FAIL();
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "robot.preset");
  }
}

}  // namespace
}  // namespace cellplan::kinematics
