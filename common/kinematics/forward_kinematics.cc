#include "common/kinematics/forward_kinematics.h"

#include <cmath>

namespace cellplan::kinematics {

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
  Eigen::Isometry3d t = DhTransform(robot.dh[0], q[0]);
  for (int i = 1; i < kDof; ++i) t = t * DhTransform(robot.dh[i], q[i]);
  return t;
}

Eigen::Isometry3d ForwardKinematics(const RobotModel& robot, const Joints& q) {
  return robot.base * FlangeInBase(robot, q) * Eigen::Translation3d(0, 0, robot.tcp_offset_z);
}

std::array<Eigen::Isometry3d, kDof + 2> LinkFrames(const RobotModel& robot, const Joints& q) {
  std::array<Eigen::Isometry3d, kDof + 2> frames;
  frames[0] = robot.base;
  for (int i = 0; i < kDof; ++i) frames[i + 1] = frames[i] * DhTransform(robot.dh[i], q[i]);
  frames[kDof + 1] = frames[kDof] * Eigen::Translation3d(0, 0, robot.tcp_offset_z);
  return frames;
}

}  // namespace cellplan::kinematics
