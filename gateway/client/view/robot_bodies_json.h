#pragma once
// The robot's bodies as the page draws them: each body the collision checker tests ("collision":
// arm links, gripper, held workpieces, posed in a sample frame) and, where the robot has link
// meshes, those meshes in place of the checker's shapes ("visual").
#include <nlohmann/json.hpp>
#include <vector>

#include "common/collision/cell_model.h"
#include "common/collision/collision_model.h"
#include "gateway/client/view/shape_json.h"

namespace cellplan::client::view {

nlohmann::json RobotBodiesJson(const collision::CollisionModel& checker,
                               const std::vector<collision::LinkMesh>& link_meshes,
                               MeshTable* meshes);

}  // namespace cellplan::client::view
