#pragma once
// Demo-cell workpieces for the IK tests and benchmarks (issue 3's cell facts): pieces lying on the
// tray centred at (0.40, -0.30) with top z = 0.03, grasped with the TCP at their centre (z = 0.04),
// tool z down, turned by the piece's yaw; put down into the fixture slots x = 0.30..0.50,
// y = 0.175..0.525 (step 0.05) with the TCP at z = 0.06, tool z down. Symmetry 2.
#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "cellplan/v1/ik.pb.h"
#include "common/kinematics/robot_proto.h"

namespace cellplan::ik::testing {

// Tool z pointing down (rotation by pi about x), then turned by `yaw` about the world z.
inline Eigen::Isometry3d ToolDownPose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

inline cellplan::v1::WorkpieceRequest MakeWorkpiece(const std::string& id,
                                                    const Eigen::Isometry3d& grasp,
                                                    const Eigen::Isometry3d& putaway) {
  cellplan::v1::WorkpieceRequest wp;
  wp.set_id(id);
  wp.set_type("box");
  wp.set_symmetry(2);
  kinematics::PoseToProto(grasp, wp.add_grasp_poses());
  kinematics::PoseToProto(putaway, wp.add_putaway_poses());
  return wp;
}

// The i-th of up to 40 demo workpieces: an 8 x 5 grid on the tray with varied yaw, slot i of the
// 5 x 8 fixture grid.
inline cellplan::v1::WorkpieceRequest DemoWorkpiece(int i) {
  const int gx = i % 8, gy = (i / 8) % 5;
  const double x = 0.26 + 0.04 * gx;   // 0.26 .. 0.54 on the tray (0.20 .. 0.60)
  const double y = -0.40 + 0.05 * gy;  // -0.40 .. -0.20 on the tray (-0.45 .. -0.15)
  const double yaw = -1.2 + 0.3 * (i % 9);
  const int sx = i % 5, sy = (i / 5) % 8;
  const Eigen::Isometry3d grasp = ToolDownPose(x, y, 0.04, yaw);
  const Eigen::Isometry3d putaway = ToolDownPose(0.30 + 0.05 * sx, 0.175 + 0.05 * sy, 0.06, 0);
  return MakeWorkpiece("wp" + std::to_string(i), grasp, putaway);
}

}  // namespace cellplan::ik::testing
