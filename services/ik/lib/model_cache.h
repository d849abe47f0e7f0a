#pragma once
// The robot, cell and collision model built from one (robot, cell) pair of wire messages, cached by
// content hash: building the collision model (meshes, FCL objects) costs far more than a request.
#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>

#include "cellplan/v1/types.pb.h"
#include "common/collision/cell_model.h"
#include "common/collision/collision_model.h"
#include "common/kinematics/robot_model.h"

namespace cellplan::ik {

struct CellContext {
  std::string hash;  // config::CellContentHash of the robot and cell messages
  kinematics::RobotModel robot;
  collision::CellModel cell;
  std::unique_ptr<collision::CollisionModel> collision;
};

// Thread-safe LRU cache. Entries are shared because a request may still use an entry that a
// concurrent request evicts.
class ModelCache {
 public:
  explicit ModelCache(size_t capacity = 4) : capacity_(capacity == 0 ? 1 : capacity) {}

  // Validates and builds on a miss (StatusError INVALID_ARGUMENT naming "robot..." / "cell...").
  // Two threads missing the same key at once may both build; one result is kept.
  std::shared_ptr<const CellContext> Get(const cellplan::v1::RobotModel& robot,
                                         const cellplan::v1::CellModel& cell);

  size_t size() const;
  size_t hits() const;
  size_t misses() const;

 private:
  const size_t capacity_;
  mutable std::mutex mu_;
  std::list<std::shared_ptr<const CellContext>> lru_;  // most recent first
  size_t hits_ = 0;
  size_t misses_ = 0;
};

}  // namespace cellplan::ik
