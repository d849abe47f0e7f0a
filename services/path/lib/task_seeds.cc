#include "services/path/lib/task_seeds.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "common/kinematics/inverse_kinematics.h"

namespace cellplan::path {

double TaskSeedReach(const kinematics::RobotModel& robot) {
  return std::abs(robot.dh[1].a) + std::abs(robot.dh[2].a);
}

std::vector<Joints> TopDownSeeds(const kinematics::RobotModel& robot,
                                 const collision::CellModel& cell, int max_seeds, uint64_t seed) {
  std::vector<Joints> seeds;
  const Eigen::Vector3d base = robot.base.translation();
  const double reach = TaskSeedReach(robot);
  for (const collision::Obstacle& o : cell.obstacles) {
    if (o.shape.kind != collision::Shape::Kind::kBox) continue;
    const Eigen::Vector3d half = o.shape.box_size / 2;
    for (int ix = 0; ix < 5; ++ix) {
      for (int iy = 0; iy < 5; ++iy) {
        const Eigen::Vector3d local(-half.x() + (ix + 0.5) * 2 * half.x() / 5,
                                    -half.y() + (iy + 0.5) * 2 * half.y() / 5, half.z());
        const Eigen::Vector3d top = o.pose * local;
        if ((top - base).head<2>().norm() > reach) continue;
        for (double h : {0.02, 0.10, 0.25}) {
          for (double yaw : {0.0, M_PI / 2}) {
            Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
            tcp.translation() = top + Eigen::Vector3d(0, 0, h);
            tcp.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())).toRotationMatrix();
            for (const auto& s : kinematics::SolveIk(robot, tcp).solutions) seeds.push_back(s.q);
          }
        }
      }
    }
  }
  std::mt19937_64 rng(seed);
  std::shuffle(seeds.begin(), seeds.end(), rng);
  if (static_cast<int>(seeds.size()) > max_seeds) seeds.resize(max_seeds);
  return seeds;
}

}  // namespace cellplan::path
