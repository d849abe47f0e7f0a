#pragma once
// The robot, cell and collision model built from one (robot, cell) pair of wire messages, cached by
// content hash (the scene hash): building the collision model (meshes, FCL objects) costs far more
// than a request. A bounded LRU (common/cache/lru_cache.h) by count and by estimated bytes.
#include <cstddef>
#include <memory>
#include <string>

#include "cellplan/v1/types.pb.h"
#include "common/cache/lru_cache.h"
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

// Thread-safe (the LRU's one mutex; builds run outside it). Entries are shared because a request
// may still use an entry that a concurrent request evicts.
class ModelCache {
 public:
  explicit ModelCache(size_t capacity = 4, size_t max_bytes = size_t{512} << 20);

  // Validates and builds on a miss (StatusError INVALID_ARGUMENT naming "robot..." / "cell...").
  // `hash`: CellContentHash(robot, cell) when the caller has it already ("" = computed here).
  // Two threads missing the same key at once may both build; one result is kept.
  std::shared_ptr<const CellContext> Get(const cellplan::v1::RobotModel& robot,
                                         const cellplan::v1::CellModel& cell,
                                         const std::string& hash = "");
  // The scene with this hash if it is cached (a request naming it by scene_hash alone); else null.
  std::shared_ptr<const CellContext> Find(const std::string& hash);

  size_t size() const;
  size_t hits() const;
  size_t misses() const;
  cache::LruStats stats() const { return lru_.stats(); }

 private:
  cache::LruCache<std::string, const CellContext> lru_;
};

}  // namespace cellplan::ik
