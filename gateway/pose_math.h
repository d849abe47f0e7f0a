#pragma once
// Small pose helpers shared by the client and the gateway: 16 doubles row-major <-> Isometry3d,
// roll-pitch-yaw, the rigidity check (common/kinematics/robot_proto.h).
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <string>

#include "cellplan/v1/types.pb.h"
#include "common/kinematics/robot_proto.h"

namespace cellplan::posemath {

inline Eigen::Matrix4d FromRowMajor(const double* m) {
  Eigen::Matrix4d out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out(r, c) = m[4 * r + c];
  return out;
}

inline void ToProto(const Eigen::Matrix4d& m, cellplan::v1::Pose* pose) {
  pose->clear_m();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) pose->add_m(m(r, c));
}

// An unset pose (no numbers) is the identity.
inline Eigen::Matrix4d FromProto(const cellplan::v1::Pose& pose) {
  if (pose.m_size() != 16) return Eigen::Matrix4d::Identity();
  return FromRowMajor(pose.m().data());
}

// R = Rz(yaw) * Ry(pitch) * Rx(roll), the URDF / ROS convention.
inline Eigen::Matrix3d RpyToMatrix(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

inline Eigen::Matrix4d RotZ(double angle) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return m;
}

// Empty string when `m` is a rigid transform; otherwise why not. The kinematics library's check,
// so the client accepts exactly the poses the services accept.
inline std::string RigidError(const Eigen::Matrix4d& m) { return kinematics::RigidTransformError(m); }

}  // namespace cellplan::posemath
