#pragma once
// The cell as the page draws it: its obstacles (posed shapes) and its workpiece types (shapes in
// the workpiece's frame).
#include <nlohmann/json.hpp>

#include "common/collision/cell_model.h"
#include "gateway/client/view/shape_json.h"

namespace cellplan::client::view {

nlohmann::json ObstaclesJson(const collision::CellModel& cell, MeshTable* meshes);
nlohmann::json WorkpieceTypesJson(const collision::CellModel& cell, MeshTable* meshes);

}  // namespace cellplan::client::view
