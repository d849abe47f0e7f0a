#include "gateway/client/view/cell_json.h"

#include <string>

namespace cellplan::client::view {

using nlohmann::json;

json ObstaclesJson(const collision::CellModel& cell, MeshTable* meshes) {
  json obstacles = json::array();
  for (size_t i = 0; i < cell.obstacles.size(); ++i) {
    const auto& o = cell.obstacles[i];
    obstacles.push_back({{"name", o.name},
                         {"shapes", json::array({ShapeJson(o.shape, o.pose, meshes,
                                                           "cell.obstacles[" + std::to_string(i) + "]")})}});
  }
  return obstacles;
}

json WorkpieceTypesJson(const collision::CellModel& cell, MeshTable* meshes) {
  json types = json::array();
  for (size_t i = 0; i < cell.workpiece_types.size(); ++i) {
    const auto& t = cell.workpiece_types[i];
    types.push_back({{"name", t.name},
                     {"shapes", json::array({ShapeJson(t.shape, Eigen::Isometry3d::Identity(), meshes,
                                                       "cell.workpiece_types[" + std::to_string(i) + "]")})}});
  }
  return types;
}

}  // namespace cellplan::client::view
