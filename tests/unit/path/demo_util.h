#pragma once
// Demo-cell helpers shared by the path tests and the path benchmark: the real deploy/demo/cell.yaml,
// and task-like configurations (tray grasps, fixture put-downs) by IK, nearest the home pose.
#include <optional>
#include <string>

#include "common/collision/collision_model.h"
#include "common/config/cell_file.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"

namespace cellplan::path::testing {

inline config::CellFile LoadDemoCell() {
  return config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml");
}

inline kinematics::Joints Home() {
  kinematics::Joints q;
  q << M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0;
  return q;
}

// The TCP at (x, y, z), tool z down, rotated by yaw: the collision-free IK solution nearest `near`.
inline std::optional<kinematics::Joints> TopDownConfig(const kinematics::RobotModel& robot,
                                                       const collision::CollisionModel& model,
                                                       double x, double y, double z, double yaw,
                                                       const std::string& holding,
                                                       const kinematics::Joints& near) {
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.translation() = Eigen::Vector3d(x, y, z);
  tcp.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())).toRotationMatrix();
  std::optional<kinematics::Joints> best;
  double best_d = 1e18;
  for (const auto& s : kinematics::SolveIk(robot, tcp).solutions) {
    // Holding a piece, the configuration is a rest pose (a grasp or a put-down): the held piece
    // rests on its support there (the phase-limited pairs of issue #15).
    collision::CheckOptions o;
    o.holding = holding;
    if (!holding.empty()) {
      o.allow_phases = collision::PhaseBit(v1::SEGMENT_KIND_GRASP_RETREAT) |
                       collision::PhaseBit(v1::SEGMENT_KIND_PUT_APPROACH);
    }
    if (model.Check(s.q, o).in_collision) continue;
    const double d = (s.q - near).cwiseAbs().maxCoeff();
    if (d < best_d) {
      best_d = d;
      best = s.q;
    }
  }
  return best;
}

}  // namespace cellplan::path::testing
