#include "common/kinematics/robot_proto.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "common/kinematics/forward_kinematics.h"
#include "common/status/status.h"

namespace cellplan::kinematics {
namespace {

using cellplan::v1::Pose;

Pose IdentityPose() {
  Pose p;
  PoseToProto(Eigen::Isometry3d::Identity(), &p);
  return p;
}

// Runs fn, expects INVALID_ARGUMENT naming `field`.
void ExpectInvalid(const std::function<void()>& fn, const std::string& field) {
  try {
    fn();
    ADD_FAILURE() << "no error, expected one naming " << field;
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument) << e.what();
    EXPECT_EQ(e.status().field, field) << e.what();
    EXPECT_FALSE(e.status().message.empty());
  }
}

void ExpectRobotInvalid(const cellplan::v1::RobotModel& msg, const std::string& field) {
  ExpectInvalid([&] { RobotFromProto(msg); }, field);
}

cellplan::v1::RobotModel Ur5Msg() {
  cellplan::v1::RobotModel m;
  m.set_preset("ur5");
  return m;
}

TEST(RobotProto, PresetDefaults) {
  const RobotModel r = RobotFromProto(Ur5Msg());
  EXPECT_EQ(r.model, "ur5");
  EXPECT_DOUBLE_EQ(r.dh[1].a, -0.425);
  EXPECT_TRUE(r.base.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(r.tcp_offset_z, 0);
}

TEST(RobotProto, OverridesApplied) {
  auto m = Ur5Msg();
  for (int i = 0; i < 6; ++i) {
    auto* l = m.add_limits();
    l->set_lower(-1.0 - i);
    l->set_upper(1.0 + i);
    m.add_v_max(1.0 + i);
    m.add_a_max(2.0 + i);
    m.add_joint_names("j" + std::to_string(i));
  }
  m.set_tcp_offset_z(0.15);
  PoseToProto(Eigen::Isometry3d(Eigen::Translation3d(0.1, 0.2, 0.3)), m.mutable_base_pose());
  const RobotModel r = RobotFromProto(m);
  EXPECT_EQ(r.lower[3], -4.0);
  EXPECT_EQ(r.upper[5], 6.0);
  EXPECT_EQ(r.v_max[2], 3.0);
  EXPECT_EQ(r.a_max[0], 2.0);
  EXPECT_EQ(r.joint_names[4], "j4");
  EXPECT_EQ(r.tcp_offset_z, 0.15);
  EXPECT_NEAR(r.base.translation().z(), 0.3, 1e-15);
}

TEST(RobotProto, CustomDh) {
  cellplan::v1::RobotModel m;
  const auto table = UrDhTable(0.2, -0.5, -0.4, 0.11, 0.09, 0.08);
  for (const DhRow& row : table) {
    auto* d = m.add_dh();
    d->set_d(row.d);
    d->set_a(row.a);
    d->set_alpha(row.alpha);
    d->set_theta_offset(row.theta_offset);
  }
  const RobotModel r = RobotFromProto(m);
  EXPECT_EQ(r.model, "custom");
  EXPECT_EQ(r.dh[2].a, -0.4);
  EXPECT_NEAR(r.upper[2], M_PI, 1e-12);
}

TEST(RobotProto, BadFieldsAreNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  {
    auto m = Ur5Msg();
    m.set_preset("ur42");
    ExpectRobotInvalid(m, "robot.preset");
  }
  ExpectRobotInvalid(cellplan::v1::RobotModel(), "robot.preset");
  {
    auto m = Ur5Msg();
    m.add_dh();
    m.add_dh();
    ExpectRobotInvalid(m, "robot.dh");
  }
  {
    auto m = Ur5Msg();
    for (const DhRow& row : MakePresetRobot("ur5").dh) {
      auto* d = m.add_dh();
      d->set_d(row.d);
      d->set_a(row.a);
      d->set_alpha(row.alpha);
    }
    m.mutable_dh(2)->set_a(nan);
    ExpectRobotInvalid(m, "robot.dh[2].a");
    m.mutable_dh(2)->set_a(-0.39);
    m.mutable_dh(0)->set_a(0.1);
    ExpectRobotInvalid(m, "robot.dh[0].a");
  }
  {
    auto m = Ur5Msg();
    m.add_limits()->set_upper(1);
    ExpectRobotInvalid(m, "robot.limits");
  }
  {
    auto m = Ur5Msg();
    for (int i = 0; i < 6; ++i) {
      m.add_limits()->set_lower(-1);
      m.mutable_limits(i)->set_upper(1);
    }
    m.mutable_limits(4)->set_lower(2);
    ExpectRobotInvalid(m, "robot.limits[4]");
    m.mutable_limits(4)->set_lower(-1);
    m.mutable_limits(1)->set_upper(inf);
    ExpectRobotInvalid(m, "robot.limits[1].upper");
    m.mutable_limits(1)->set_upper(100);
    ExpectRobotInvalid(m, "robot.limits[1].upper");
  }
  {
    auto m = Ur5Msg();
    for (int i = 0; i < 6; ++i) m.add_v_max(1);
    m.set_v_max(2, -1);
    ExpectRobotInvalid(m, "robot.v_max[2]");
    m.set_v_max(2, 0);
    ExpectRobotInvalid(m, "robot.v_max[2]");
    m.set_v_max(2, nan);
    ExpectRobotInvalid(m, "robot.v_max[2]");
  }
  {
    auto m = Ur5Msg();
    m.add_v_max(1);
    ExpectRobotInvalid(m, "robot.v_max");
  }
  {
    auto m = Ur5Msg();
    for (int i = 0; i < 6; ++i) m.add_a_max(1);
    m.set_a_max(5, -3);
    ExpectRobotInvalid(m, "robot.a_max[5]");
  }
  {
    auto m = Ur5Msg();
    m.set_tcp_offset_z(nan);
    ExpectRobotInvalid(m, "robot.tcp_offset_z");
    m.set_tcp_offset_z(-0.1);
    ExpectRobotInvalid(m, "robot.tcp_offset_z");
  }
  {
    auto m = Ur5Msg();
    m.mutable_base_pose()->add_m(1);
    ExpectRobotInvalid(m, "robot.base_pose");
  }
  {
    auto m = Ur5Msg();
    m.add_joint_names("a");
    ExpectRobotInvalid(m, "robot.joint_names");
  }
}

TEST(PoseProto, RoundTripAndValidation) {
  const Eigen::Isometry3d t = Eigen::Translation3d(0.1, -0.2, 0.3) *
                              Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  Pose p;
  PoseToProto(t, &p);
  ASSERT_EQ(p.m_size(), 16);
  EXPECT_EQ(p.m(3), 0.1);  // row-major: translation in the last column
  EXPECT_TRUE(PoseFromProto(p, "pose").isApprox(t, 1e-14));

  ExpectInvalid([] { PoseFromProto(Pose(), "g"); }, "g");
  EXPECT_TRUE(PoseFromProto(Pose(), "g", true).isApprox(Eigen::Isometry3d::Identity()));

  Pose bad = IdentityPose();
  bad.set_m(5, std::numeric_limits<double>::quiet_NaN());
  ExpectInvalid([&] { PoseFromProto(bad, "workpieces[3].grasp_poses[0]"); },
                "workpieces[3].grasp_poses[0]");
  bad = IdentityPose();
  bad.set_m(7, std::numeric_limits<double>::infinity());
  ExpectInvalid([&] { PoseFromProto(bad, "p"); }, "p");
  bad = IdentityPose();
  bad.set_m(0, 1.001);  // scaled
  ExpectInvalid([&] { PoseFromProto(bad, "p"); }, "p");
  bad = IdentityPose();
  bad.set_m(1, 0.01);  // sheared
  ExpectInvalid([&] { PoseFromProto(bad, "p"); }, "p");
  bad = IdentityPose();
  bad.set_m(0, -1);  // reflection
  ExpectInvalid([&] { PoseFromProto(bad, "p"); }, "p");
  bad = IdentityPose();
  bad.set_m(12, 0.5);  // last row
  ExpectInvalid([&] { PoseFromProto(bad, "p"); }, "p");
  bad = IdentityPose();
  bad.add_m(0);  // 17 numbers
  ExpectInvalid([&] { PoseFromProto(bad, "p"); }, "p");

  // Within 1e-6 of orthonormal is accepted and snapped to an exact rotation.
  Pose near = IdentityPose();
  near.set_m(0, 1 + 2e-7);
  const Eigen::Isometry3d snapped = PoseFromProto(near, "p");
  EXPECT_NEAR((snapped.linear().transpose() * snapped.linear() - Eigen::Matrix3d::Identity()).norm(),
              0, 1e-14);
}

TEST(JointsProto, Validation) {
  cellplan::v1::JointConfig c;
  for (int i = 0; i < 6; ++i) c.add_q(0.1 * i);
  EXPECT_DOUBLE_EQ(JointsFromProto(c, "start")[5], 0.5);
  cellplan::v1::JointConfig back;
  JointsToProto(JointsFromProto(c, "start"), &back);
  EXPECT_EQ(back.q_size(), 6);
  c.set_q(3, std::numeric_limits<double>::quiet_NaN());
  ExpectInvalid([&] { JointsFromProto(c, "start"); }, "start.q[3]");
  c.add_q(1);
  ExpectInvalid([&] { JointsFromProto(c, "start"); }, "start");
}

}  // namespace
}  // namespace cellplan::kinematics
