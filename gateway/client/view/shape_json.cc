#include "gateway/client/view/shape_json.h"

#include <cmath>
#include <vector>

#include "common/status/status.h"
#include "gateway/client/view/float32_base64.h"

namespace cellplan::client::view {
namespace {

using nlohmann::json;

json Vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

}  // namespace

json PoseJson(const Eigen::Isometry3d& pose) {
  json a = json::array();
  const Eigen::Matrix4d& m = pose.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(std::round(m(r, c) * 1e6) / 1e6);
  return a;
}

int MeshTable::Add(const collision::TriangleMesh& mesh, const std::string& owner) {
  triangles_ += mesh.triangles.size();
  if (triangles_ > static_cast<size_t>(max_triangles_)) {
    ThrowInvalidArgument(owner, "the meshes have more than " + std::to_string(max_triangles_) +
                                    " triangles together (" + owner + " brings the total to " +
                                    std::to_string(triangles_) + "); the viewer page embeds at most that");
  }
  std::vector<float> pos;
  pos.reserve(mesh.vertices.size() * 3);
  for (const auto& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) pos.push_back(static_cast<float>(v[k]));
  std::vector<float> idx;  // float32 holds indices exactly below 2^24
  if (mesh.vertices.size() >= (1u << 24)) ThrowInvalidArgument(owner, "mesh has too many vertices");
  idx.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) idx.push_back(static_cast<float>(t[k]));
  meshes_.push_back({{"owner", owner},
                     {"vertices", mesh.vertices.size()},
                     {"triangles", mesh.triangles.size()},
                     {"positions", Float32Base64(pos)},
                     {"indices", Float32Base64(idx)}});
  return static_cast<int>(meshes_.size()) - 1;
}

json ShapeJson(const collision::Shape& s, const Eigen::Isometry3d& pose, MeshTable* meshes,
               const std::string& owner) {
  using collision::Shape;
  json j;
  switch (s.kind) {
    case Shape::Kind::kBox: j = {{"kind", "box"}, {"size", Vec3(s.box_size)}}; break;
    case Shape::Kind::kCylinder:
      j = {{"kind", "cylinder"}, {"radius", s.radius}, {"length", s.length}};
      break;
    case Shape::Kind::kSphere: j = {{"kind", "sphere"}, {"radius", s.radius}}; break;
    case Shape::Kind::kCapsule:
      j = {{"kind", "capsule"}, {"radius", s.radius}, {"length", s.length}};
      break;
    case Shape::Kind::kMesh: j = {{"kind", "mesh"}, {"mesh", meshes->Add(s.mesh, owner)}}; break;
  }
  j["pose"] = PoseJson(pose);
  return j;
}

}  // namespace cellplan::client::view
