#include "common/kinematics/forward_kinematics.h"

#include <cmath>

namespace cellplan::kinematics {
namespace {

// origin * Rot(axis, q). The axis is z for DH chains and for every UR description: a cheap path.
Eigen::Isometry3d JointTransform(const ChainJoint& j, double q) {
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  if (j.axis.x() == 0 && j.axis.y() == 0 && j.axis.z() == 1) {
    const double c = std::cos(q), s = std::sin(q);
    r.linear() << c, -s, 0, s, c, 0, 0, 0, 1;
  } else {
    r.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
  }
  return j.origin * r;
}

}  // namespace

Eigen::Isometry3d DhTransform(const DhRow& row, double q) {
  // Standard DH: Rz(theta) * Tz(d) * Tx(a) * Rx(alpha), theta = q + theta_offset.
  const double theta = q + row.theta_offset;
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  Eigen::Isometry3d t;
  Eigen::Matrix4d& m = t.matrix();
  m << ct, -st * ca, st * sa, row.a * ct,  //
      st, ct * ca, -ct * sa, row.a * st,   //
      0, sa, ca, row.d,                    //
      0, 0, 0, 1;
  return t;
}

Eigen::Isometry3d FlangeInBase(const RobotModel& robot, const Joints& q) {
  Eigen::Isometry3d t = robot.chain.root;
  for (int i = 0; i < kDof; ++i) t = t * JointTransform(robot.chain.joints[i], q[i]);
  return t * robot.chain.tip;
}

Eigen::Isometry3d ForwardKinematics(const RobotModel& robot, const Joints& q) {
  return robot.base * FlangeInBase(robot, q) * Eigen::Translation3d(0, 0, robot.tcp_offset_z);
}

std::array<Eigen::Isometry3d, kDof + 3> LinkFrames(const RobotModel& robot, const Joints& q) {
  std::array<Eigen::Isometry3d, kDof + 3> frames;
  frames[0] = robot.base * robot.chain.root;
  for (int i = 0; i < kDof; ++i) frames[i + 1] = frames[i] * JointTransform(robot.chain.joints[i], q[i]);
  frames[kFlangeFrame] = frames[kDof] * robot.chain.tip;
  frames[kTcpFrame] = frames[kFlangeFrame] * Eigen::Translation3d(0, 0, robot.tcp_offset_z);
  return frames;
}

Eigen::Matrix<double, 6, kDof> FlangeJacobian(const RobotModel& robot, const Joints& q) {
  std::array<Eigen::Isometry3d, kDof + 1> f;
  f[0] = robot.chain.root;
  for (int i = 0; i < kDof; ++i) f[i + 1] = f[i] * JointTransform(robot.chain.joints[i], q[i]);
  const Eigen::Vector3d p = (f[kDof] * robot.chain.tip).translation();
  Eigen::Matrix<double, 6, kDof> j;
  for (int i = 0; i < kDof; ++i) {
    // Joint i turns link i+1 about its axis, fixed in the child frame f[i + 1].
    const Eigen::Vector3d w = f[i + 1].linear() * robot.chain.joints[i].axis;
    j.block<3, 1>(0, i) = w.cross(p - f[i + 1].translation());
    j.block<3, 1>(3, i) = w;
  }
  return j;
}

}  // namespace cellplan::kinematics
