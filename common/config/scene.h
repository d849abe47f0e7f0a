#pragma once
// How a request names its scene (robot and cell): carried in full, or by scene_hash alone. See
// SceneStatus in proto/cellplan/v1/types.proto for the protocol.
#include <string>

#include "cellplan/v1/types.pb.h"

namespace cellplan::config {

struct SceneRef {
  std::string hash;     // CellContentHash of the scene
  bool carried = true;  // the request holds the robot and cell; else only the hash names them
};

// The request carries its scene when it sets robot or cell (or gives no scene_hash at all, so that
// a missing robot is reported as before); a scene_hash given with them must be theirs.
// Throws StatusError INVALID_ARGUMENT "scene_hash" when it is not the hash of the robot and cell
// sent, or when it is not 16 hex digits.
SceneRef ResolveSceneRef(bool has_robot, const cellplan::v1::RobotModel& robot, bool has_cell,
                         const cellplan::v1::CellModel& cell, const std::string& scene_hash);

template <class Request>
SceneRef ResolveSceneRef(const Request& request) {
  return ResolveSceneRef(request.has_robot(), request.robot(), request.has_cell(), request.cell(),
                         request.scene_hash());
}

}  // namespace cellplan::config
