#pragma once
// Collision checking of the arm, its gripper and what it holds against itself and the cell (FCL).
#include <memory>
#include <string>
#include <vector>

#include "common/collision/cell_model.h"
#include "common/kinematics/robot_model.h"

namespace cellplan::collision {

struct CollisionResult {
  bool in_collision = false;
  bool self_collision = false;  // both bodies belong to the robot (links, gripper, held piece)
  std::string body_a;           // e.g. "forearm", "gripper.finger_left", "held:box", "post"
  std::string body_b;
};

class CollisionModel {
 public:
  // Throws StatusError(INVALID_ARGUMENT) on bad geometry.
  CollisionModel(const kinematics::RobotModel& robot, const CellModel& cell);
  ~CollisionModel();
  CollisionModel(const CollisionModel&) = delete;
  CollisionModel& operator=(const CollisionModel&) = delete;

  // `holding`: empty = gripper open, nothing held; otherwise a workpiece type name, attached at the
  // TCP with the gripper closed. Throws StatusError(INVALID_ARGUMENT, "holding") for an unknown type.
  // Safe to call concurrently from several threads.
  CollisionResult Check(const kinematics::Joints& q, const std::string& holding = "") const;
  bool IsFree(const kinematics::Joints& q, const std::string& holding = "") const {
    return !Check(q, holding).in_collision;
  }

  const kinematics::RobotModel& robot() const;
  const CellModel& cell() const;
  std::vector<std::string> BodyNames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellplan::collision
