#pragma once
// Geometry as the viewer data writes it: poses, shapes (box, cylinder, sphere, capsule, mesh)
// and the table of meshes they refer to, bounded in triangles.
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

#include "common/collision/cell_model.h"

namespace cellplan::client::view {

// Row-major 4x4 with 6 decimals (0.001 mm): small and exact enough for static geometry.
nlohmann::json PoseJson(const Eigen::Isometry3d& pose);

// The meshes of the page, each embedded once as base64 float32 positions and indices; Add throws
// StatusError(INVALID_ARGUMENT, owner) once all meshes together pass `max_triangles`.
class MeshTable {
 public:
  explicit MeshTable(int max_triangles) : max_triangles_(max_triangles) {}
  int Add(const collision::TriangleMesh& mesh, const std::string& owner);  // the mesh's index
  nlohmann::json Take() { return std::move(meshes_); }

 private:
  int max_triangles_;
  size_t triangles_ = 0;
  nlohmann::json meshes_ = nlohmann::json::array();
};

// One shape at `pose`; a mesh goes into `meshes` and is named by its index. `owner` names the
// shape's field for errors.
nlohmann::json ShapeJson(const collision::Shape& s, const Eigen::Isometry3d& pose, MeshTable* meshes,
                         const std::string& owner);

}  // namespace cellplan::client::view
