#pragma once
// The hostile request of issue 13: a mesh given by a host path instead of bytes, on the robot's link
// geometry or on an added obstacle. Services must refuse it naming the field, without opening it.
#include <string>

#include "cellplan/v1/types.pb.h"
#include "common/config/cell_file.h"

namespace cellplan::testing {

// The real UR5 of the demo cell (deploy/demo/cell.yaml): a robot with link meshes.
inline cellplan::v1::RobotModel UrdfDemoRobot() {
  return config::LoadCellFile(std::string(CELLPLAN_SOURCE_DIR) + "/deploy/demo/cell.yaml")
      .robot;
}

// Puts `path` where a mesh's bytes belong; returns the field the refusal must name.
inline std::string PutMeshPath(const std::string& path, bool on_robot, cellplan::v1::RobotModel* robot,
                               cellplan::v1::CellModel* cell) {
  if (on_robot) {
    *robot = UrdfDemoRobot();
    auto* mesh = robot->mutable_links(0)->mutable_collision(0)->mutable_shape()->mutable_mesh();
    mesh->clear_stl();
    mesh->set_path(path);
    return "robot.links[0].collision[0].shape.mesh.path";
  }
  auto* o = cell->add_obstacles();
  o->set_name("scan");
  o->mutable_shape()->mutable_mesh()->set_path(path);
  return "cell.obstacles[" + std::to_string(cell->obstacles_size() - 1) + "].shape.mesh.path";
}

}  // namespace cellplan::testing
