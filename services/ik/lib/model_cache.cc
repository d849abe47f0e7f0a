#include "services/ik/lib/model_cache.h"

#include "common/config/cell_file.h"
#include "common/kinematics/robot_proto.h"

namespace cellplan::ik {

std::shared_ptr<const CellContext> ModelCache::Get(const cellplan::v1::RobotModel& robot_msg,
                                                   const cellplan::v1::CellModel& cell_msg) {
  const std::string hash = config::CellContentHash(robot_msg, cell_msg);
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = lru_.begin(); it != lru_.end(); ++it) {
      if ((*it)->hash == hash) {
        lru_.splice(lru_.begin(), lru_, it);
        ++hits_;
        return lru_.front();
      }
    }
    ++misses_;
  }
  // Build outside the lock: it may take milliseconds (meshes) and other cells must not wait.
  auto ctx = std::make_shared<CellContext>();
  ctx->hash = hash;
  ctx->collision = collision::CollisionModelFromProto(robot_msg, cell_msg);
  ctx->robot = ctx->collision->robot();
  ctx->cell = ctx->collision->cell();

  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& e : lru_) {
    if (e->hash == hash) return e;  // a concurrent miss won the race
  }
  lru_.push_front(std::move(ctx));
  while (lru_.size() > capacity_) lru_.pop_back();
  return lru_.front();
}

size_t ModelCache::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return lru_.size();
}
size_t ModelCache::hits() const {
  std::lock_guard<std::mutex> lock(mu_);
  return hits_;
}
size_t ModelCache::misses() const {
  std::lock_guard<std::mutex> lock(mu_);
  return misses_;
}

}  // namespace cellplan::ik
