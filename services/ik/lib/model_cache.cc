#include "services/ik/lib/model_cache.h"

#include "common/config/cell_file.h"
#include "common/kinematics/robot_proto.h"

namespace cellplan::ik {
namespace {

// What an entry holds beyond its messages: FCL objects and BVHs of every mesh, a few times the
// STL bytes, plus the primitive shapes. An estimate for the cache's byte bound, not an account.
size_t EstimatedBytes(const cellplan::v1::RobotModel& robot, const cellplan::v1::CellModel& cell) {
  return (size_t{64} << 10) + 4 * (robot.ByteSizeLong() + cell.ByteSizeLong());
}

}  // namespace

ModelCache::ModelCache(size_t capacity, size_t max_bytes)
    : lru_(cache::LruLimits{.max_entries = capacity == 0 ? 1 : capacity, .max_bytes = max_bytes}) {}

std::shared_ptr<const CellContext> ModelCache::Get(const cellplan::v1::RobotModel& robot_msg,
                                                   const cellplan::v1::CellModel& cell_msg,
                                                   const std::string& known_hash) {
  const std::string hash =
      known_hash.empty() ? config::CellContentHash(robot_msg, cell_msg) : known_hash;
  if (auto hit = lru_.Get(hash)) return hit;
  // Build outside the lock: it may take milliseconds (meshes) and other cells must not wait.
  auto ctx = std::make_shared<CellContext>();
  ctx->hash = hash;
  ctx->collision = collision::CollisionModelFromProto(robot_msg, cell_msg);
  ctx->robot = ctx->collision->robot();
  ctx->cell = ctx->collision->cell();
  return lru_.Insert(hash, std::move(ctx), EstimatedBytes(robot_msg, cell_msg));
}

std::shared_ptr<const CellContext> ModelCache::Find(const std::string& hash) { return lru_.Get(hash); }

size_t ModelCache::size() const { return lru_.stats().entries; }
size_t ModelCache::hits() const { return lru_.stats().hits; }
size_t ModelCache::misses() const { return lru_.stats().misses; }

}  // namespace cellplan::ik
