#include "common/config/scene.h"

#include <cctype>

#include "common/config/cell_file.h"
#include "common/status/status.h"

namespace cellplan::config {

SceneRef ResolveSceneRef(bool has_robot, const v1::RobotModel& robot, bool has_cell,
                         const v1::CellModel& cell, const std::string& scene_hash) {
  if (!scene_hash.empty()) {
    bool hex = scene_hash.size() == 16;
    for (char c : scene_hash) hex = hex && std::isxdigit(static_cast<unsigned char>(c));
    if (!hex) {
      ThrowInvalidArgument("scene_hash", "'" + scene_hash.substr(0, 40) +
                                             "' is not a scene hash (16 hex digits)");
    }
  }
  SceneRef ref;
  ref.carried = has_robot || has_cell || scene_hash.empty();
  if (!ref.carried) {
    ref.hash = scene_hash;
    return ref;
  }
  ref.hash = CellContentHash(robot, cell);
  if (!scene_hash.empty() && scene_hash != ref.hash) {
    ThrowInvalidArgument("scene_hash", "is " + scene_hash + " but the robot and cell sent hash to " +
                                           ref.hash);
  }
  return ref;
}

}  // namespace cellplan::config
