#include "common/collision/cell_model.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <set>
#include <sstream>

#include "common/kinematics/robot_proto.h"
#include "common/limits/count_limits.h"
#include "common/status/status.h"

namespace cellplan::collision {
namespace {

std::string Num(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// A strictly positive, finite length.
double PositiveLength(double v, const std::string& field) {
  if (!std::isfinite(v)) ThrowInvalidArgument(field, "must be finite, got " + Num(v));
  if (v <= 0) ThrowInvalidArgument(field, "must be > 0 m, got " + Num(v));
  return v;
}

double NonNegativeLength(double v, const std::string& field) {
  if (!std::isfinite(v)) ThrowInvalidArgument(field, "must be finite, got " + Num(v));
  if (v < 0) ThrowInvalidArgument(field, "must be >= 0 m, got " + Num(v));
  return v;
}

double MeshScale(double scale, const std::string& field) {
  if (!std::isfinite(scale)) ThrowInvalidArgument(field, "must be finite, got " + Num(scale));
  if (scale < 0) ThrowInvalidArgument(field, "must be > 0 (0 means 1), got " + Num(scale));
  return scale == 0 ? 1.0 : scale;
}

// Flattens every mesh of the scene (with its node transforms) into one triangle list.
void AppendNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, double scale,
                TriangleMesh* out) {
  const aiMatrix4x4 tf = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const int base = static_cast<int>(out->vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = tf * mesh->mVertices[v];
      out->vertices.emplace_back(scale * p.x, scale * p.y, scale * p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points/lines left over after triangulation
      out->triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                  base + static_cast<int>(face.mIndices[1]),
                                  base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) AppendNode(scene, node->mChildren[c], tf, scale, out);
}

TriangleMesh FromScene(const aiScene* scene, double scale, const std::string& field,
                       const std::string& what) {
  TriangleMesh out;
  if (scene->mRootNode) AppendNode(scene, scene->mRootNode, aiMatrix4x4(), scale, &out);
  if (out.triangles.empty()) ThrowInvalidArgument(field, what + ": the mesh has no triangles");
  for (const auto& v : out.vertices) {
    if (!v.allFinite()) ThrowInvalidArgument(field, what + ": the mesh has a non-finite vertex");
  }
  return out;
}

constexpr unsigned kImportFlags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices;

}  // namespace

TriangleMesh LoadStlBytes(const std::string& bytes, double scale, const std::string& field) {
  scale = MeshScale(scale, field);
  if (bytes.empty()) ThrowInvalidArgument(field, "the inline STL is empty");
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFileFromMemory(bytes.data(), bytes.size(), kImportFlags, "stl");
  if (!scene) {
    ThrowInvalidArgument(field, std::string("the inline bytes are not an STL file (") +
                                    importer.GetErrorString() + ")");
  }
  return FromScene(scene, scale, field, "inline STL");
}

TriangleMesh LoadMeshBytes(const std::string& bytes, const std::string& format_hint, double scale,
                           const std::string& field) {
  scale = MeshScale(scale, field);
  if (bytes.empty()) ThrowInvalidArgument(field, "the mesh is empty");
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFileFromMemory(bytes.data(), bytes.size(), kImportFlags, format_hint.c_str());
  if (!scene) {
    ThrowInvalidArgument(field, "not a readable " + format_hint + " mesh (" +
                                    importer.GetErrorString() + ")");
  }
  return FromScene(scene, scale, field, format_hint + " mesh");
}

std::string ToBinaryStl(const TriangleMesh& mesh) {
  // 80-byte header, uint32 count, then per triangle: normal, 3 vertices (float32), uint16 0.
  std::string out(80, '\0');
  const auto put = [&out](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
  const uint32_t n = static_cast<uint32_t>(mesh.triangles.size());
  put(&n, 4);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t.x()];
    const Eigen::Vector3d& b = mesh.vertices[t.y()];
    const Eigen::Vector3d& c = mesh.vertices[t.z()];
    Eigen::Vector3d nrm = (b - a).cross(c - a);
    if (nrm.norm() > 0) nrm.normalize();
    for (const Eigen::Vector3d* v : std::initializer_list<const Eigen::Vector3d*>{&nrm, &a, &b, &c}) {
      const float f[3] = {static_cast<float>(v->x()), static_cast<float>(v->y()),
                          static_cast<float>(v->z())};
      put(f, sizeof f);
    }
    const uint16_t attr = 0;
    put(&attr, 2);
  }
  return out;
}

Shape ShapeFromProto(const v1::Shape& msg, const std::string& field) {
  Shape shape;
  switch (msg.kind_case()) {
    case v1::Shape::kBox:
      shape.kind = Shape::Kind::kBox;
      shape.box_size = {PositiveLength(msg.box().x(), field + ".box.x"),
                        PositiveLength(msg.box().y(), field + ".box.y"),
                        PositiveLength(msg.box().z(), field + ".box.z")};
      break;
    case v1::Shape::kCylinder:
      shape.kind = Shape::Kind::kCylinder;
      shape.radius = PositiveLength(msg.cylinder().radius(), field + ".cylinder.radius");
      shape.length = PositiveLength(msg.cylinder().length(), field + ".cylinder.length");
      break;
    case v1::Shape::kSphere:
      shape.kind = Shape::Kind::kSphere;
      shape.radius = PositiveLength(msg.sphere().radius(), field + ".sphere.radius");
      break;
    case v1::Shape::kMesh: {
      shape.kind = Shape::Kind::kMesh;
      const v1::Mesh& mesh = msg.mesh();
      const double scale = MeshScale(mesh.scale(), field + ".mesh.scale");
      // Services never open files a request names (issue 13): the path is refused before anything
      // touches the file system; the client's cell loader embeds the bytes.
      if (!mesh.path().empty()) {
        ThrowInvalidArgument(field + ".mesh.path",
                             "file paths are not accepted on the wire: send the mesh bytes in "
                             "'stl' (the cell file loader embeds them)");
      }
      if (mesh.stl().empty()) ThrowInvalidArgument(field + ".mesh.stl", "needs the mesh bytes (STL)");
      shape.mesh = LoadStlBytes(mesh.stl(), scale, field + ".mesh.stl");
      break;
    }
    case v1::Shape::KIND_NOT_SET:
      ThrowInvalidArgument(field, "missing shape: set one of box, cylinder, sphere, mesh");
  }
  return shape;
}

namespace {

// A link shape's covering spheres (geometry revision 3), validated: mesh shapes only, finite
// centres, finite radii > 0, at most kMaxCoveringSpheresPerShape. `field` names the list.
SphereSet CoveringSpheresFromProto(const v1::LinkShape& msg, const Shape& shape, const std::string& field) {
  SphereSet out;
  if (msg.spheres_size() == 0) return out;
  if (shape.kind != Shape::Kind::kMesh) {
    ThrowInvalidArgument(field, "covering spheres are for mesh shapes (a primitive is checked exactly)");
  }
  if (static_cast<size_t>(msg.spheres_size()) > limits::kMaxCoveringSpheresPerShape) {
    ThrowInvalidArgument(field, std::to_string(msg.spheres_size()) + " spheres is above the maximum of " +
                                    std::to_string(limits::kMaxCoveringSpheresPerShape) + " per shape");
  }
  for (int i = 0; i < msg.spheres_size(); ++i) {
    const v1::CoveringSphere& c = msg.spheres(i);
    const std::string f = field + "[" + std::to_string(i) + "]";
    if (!std::isfinite(c.x()) || !std::isfinite(c.y()) || !std::isfinite(c.z())) {
      ThrowInvalidArgument(f, "the centre must be finite");
    }
    if (!std::isfinite(c.radius()) || !(c.radius() > 0)) {
      ThrowInvalidArgument(f + ".radius", "must be finite and > 0");
    }
    out.Add(c.x(), c.y(), c.z(), c.radius());
  }
  return out;
}

}  // namespace

std::vector<LinkMesh> LinkMeshesFromProto(const v1::RobotModel& msg, const std::string& field) {
  std::vector<LinkMesh> out;
  std::set<int> seen;
  for (int i = 0; i < msg.link_meshes_size(); ++i) {
    const v1::LinkMesh& lm = msg.link_meshes(i);
    const std::string f = field + ".link_meshes[" + std::to_string(i) + "]";
    if (lm.link() > 6) {
      ThrowInvalidArgument(f + ".link", "must be 0 (base) .. 6, got " + std::to_string(lm.link()));
    }
    if (!seen.insert(static_cast<int>(lm.link())).second) {
      ThrowInvalidArgument(f + ".link", "link " + std::to_string(lm.link()) + " has two meshes");
    }
    LinkMesh link;
    link.link = static_cast<int>(lm.link());
    v1::Shape shape;
    *shape.mutable_mesh() = lm.mesh();
    link.mesh = ShapeFromProto(shape, f).mesh;
    link.offset = kinematics::PoseFromProto(lm.offset(), f + ".offset", /*empty_is_identity=*/true);
    out.push_back(std::move(link));
  }
  return out;
}

RobotGeometry RobotGeometryFromProto(const v1::RobotModel& msg, const std::string& field) {
  RobotGeometry out;
  switch (msg.collision_check()) {
    case v1::COLLISION_CHECK_SPHERES: out.check = RobotGeometry::CollisionCheck::kSpheres; break;
    case v1::COLLISION_CHECK_EXACT: out.check = RobotGeometry::CollisionCheck::kExact; break;
    default:
      ThrowInvalidArgument(field + ".collision_check",
                           "unknown value " + std::to_string(msg.collision_check()) +
                               " (COLLISION_CHECK_SPHERES or COLLISION_CHECK_EXACT)");
  }
  size_t total_spheres = 0;
  out.link_meshes = LinkMeshesFromProto(msg, field);
  if (msg.links_size() > 0 && msg.link_meshes_size() > 0) {
    ThrowInvalidArgument(field + ".link_meshes",
                         "must be empty when the robot has links (the URDF's collision geometry)");
  }
  std::set<std::string> names;
  for (int i = 0; i < msg.links_size(); ++i) {
    const v1::RobotLink& l = msg.links(i);
    const std::string f = field + ".links[" + std::to_string(i) + "]";
    if (l.name().empty()) ThrowInvalidArgument(f + ".name", "a robot link needs a name");
    if (!names.insert(l.name()).second) {
      ThrowInvalidArgument(f + ".name", "duplicate robot link '" + l.name() + "'");
    }
    if (l.frame() > 6) {
      ThrowInvalidArgument(f + ".frame", "must be 0 (root) .. 6, got " + std::to_string(l.frame()));
    }
    RobotLink link;
    link.name = l.name();
    link.frame = static_cast<int>(l.frame());
    for (int k = 0; k < l.collision_size(); ++k) {
      const std::string fk = f + ".collision[" + std::to_string(k) + "]";
      LinkShape shape;
      shape.shape = ShapeFromProto(l.collision(k).shape(), fk + ".shape");
      shape.origin = kinematics::PoseFromProto(l.collision(k).origin(), fk + ".origin",
                                               /*empty_is_identity=*/true);
      shape.spheres = CoveringSpheresFromProto(l.collision(k), shape.shape, fk + ".spheres");
      total_spheres += shape.spheres.r.size();
      if (total_spheres > limits::kMaxCoveringSpheresPerRobot) {
        ThrowInvalidArgument(fk + ".spheres", "the robot carries more than " +
                                                  std::to_string(limits::kMaxCoveringSpheresPerRobot) +
                                                  " covering spheres in all (the maximum)");
      }
      link.shapes.push_back(std::move(shape));
    }
    out.links.push_back(std::move(link));
  }
  return out;
}

CellModel CellFromProto(const v1::CellModel& msg, const std::string& field) {
  CellModel cell;
  cell.name = msg.name();

  std::set<std::string> names;
  for (int i = 0; i < msg.obstacles_size(); ++i) {
    const v1::Obstacle& o = msg.obstacles(i);
    const std::string f = field + ".obstacles[" + std::to_string(i) + "]";
    if (o.name().empty()) ThrowInvalidArgument(f + ".name", "an obstacle needs a name");
    if (!names.insert(o.name()).second) {
      ThrowInvalidArgument(f + ".name", "duplicate obstacle name '" + o.name() + "'");
    }
    Obstacle obstacle;
    obstacle.name = o.name();
    obstacle.shape = ShapeFromProto(o.shape(), f + ".shape");
    obstacle.pose = kinematics::PoseFromProto(o.pose(), f + ".pose", /*empty_is_identity=*/true);
    cell.obstacles.push_back(std::move(obstacle));
  }

  const v1::Gripper& g = msg.gripper();
  const std::string gf = field + ".gripper";
  cell.gripper.length = NonNegativeLength(g.length(), gf + ".length");
  cell.gripper.open_width = NonNegativeLength(g.open_width(), gf + ".open_width");
  cell.gripper.closed_width = NonNegativeLength(g.closed_width(), gf + ".closed_width");
  if (cell.gripper.closed_width > cell.gripper.open_width) {
    ThrowInvalidArgument(gf + ".closed_width", "must not exceed open_width (" +
                                                   Num(cell.gripper.open_width) + " m), got " +
                                                   Num(cell.gripper.closed_width));
  }
  if (g.has_body()) {
    cell.gripper.body_size = {PositiveLength(g.body().x(), gf + ".body.x"),
                              PositiveLength(g.body().y(), gf + ".body.y"),
                              PositiveLength(g.body().z(), gf + ".body.z")};
  }
  if (g.has_finger()) {
    cell.gripper.finger_size = {PositiveLength(g.finger().x(), gf + ".finger.x"),
                                PositiveLength(g.finger().y(), gf + ".finger.y"),
                                PositiveLength(g.finger().z(), gf + ".finger.z")};
  }
  if ((g.has_body() || g.has_finger()) && cell.gripper.length <= 0) {
    ThrowInvalidArgument(gf + ".length", "must be > 0 when the gripper has a body or fingers");
  }

  std::set<std::string> types;
  for (int i = 0; i < msg.workpiece_types_size(); ++i) {
    const v1::WorkpieceType& t = msg.workpiece_types(i);
    const std::string f = field + ".workpiece_types[" + std::to_string(i) + "]";
    if (t.name().empty()) ThrowInvalidArgument(f + ".name", "a workpiece type needs a name");
    if (!types.insert(t.name()).second) {
      ThrowInvalidArgument(f + ".name", "duplicate workpiece type '" + t.name() + "'");
    }
    WorkpieceType type;
    type.name = t.name();
    type.shape = ShapeFromProto(t.shape(), f + ".shape");
    type.grasp_offset =
        kinematics::PoseFromProto(t.grasp_offset(), f + ".grasp_offset", /*empty_is_identity=*/true);
    cell.workpiece_types.push_back(std::move(type));
  }

  for (int i = 0; i < msg.allowed_collisions_size(); ++i) {
    const v1::AllowedPair& p = msg.allowed_collisions(i);
    const std::string f = field + ".allowed_collisions[" + std::to_string(i) + "]";
    if (p.a().empty()) ThrowInvalidArgument(f + ".a", "empty body name");
    if (p.b().empty()) ThrowInvalidArgument(f + ".b", "empty body name");
    if (p.during().empty()) {
      cell.allowed_collisions.emplace_back(p.a(), p.b());
      continue;
    }
    PhasedPair phased{p.a(), p.b(), 0, i};
    for (int k = 0; k < p.during_size(); ++k) {
      const int kind = p.during(k);
      if (!v1::SegmentKind_IsValid(kind)) {
        ThrowInvalidArgument(f + ".during[" + std::to_string(k) + "]",
                             "unknown segment kind " + std::to_string(kind));
      }
      phased.kinds |= 1u << kind;
    }
    cell.phased_collisions.push_back(std::move(phased));
  }

  if (!std::isfinite(msg.safety_margin())) {
    ThrowInvalidArgument(field + ".safety_margin", "must be finite");
  }
  if (msg.safety_margin() < 0) {
    ThrowInvalidArgument(field + ".safety_margin",
                         "must be >= 0 m (0 = default 0.005), got " + Num(msg.safety_margin()));
  }
  if (msg.no_safety_margin()) {
    cell.safety_margin = 0;
  } else if (msg.safety_margin() > 0) {
    cell.safety_margin = msg.safety_margin();
  }

  // Checked after the margin, which both defaults depend on.
  const double release = g.release_width();
  if (!std::isfinite(release) || release < 0) {
    ThrowInvalidArgument(gf + ".release_width", "must be a finite length >= 0 (0 = default), got " +
                                                    Num(release));
  }
  if (release == 0) {
    cell.gripper.release_width = std::min(
        cell.gripper.open_width, cell.gripper.closed_width + 2 * cell.safety_margin + 0.005);
  } else if (release < cell.gripper.closed_width || release > cell.gripper.open_width) {
    ThrowInvalidArgument(gf + ".release_width",
                         "must lie between closed_width (" + Num(cell.gripper.closed_width) +
                             " m) and open_width (" + Num(cell.gripper.open_width) + " m), got " +
                             Num(release));
  } else {
    cell.gripper.release_width = release;
  }
  const double zone = msg.contact_zone();
  if (!std::isfinite(zone) || zone < 0) {
    ThrowInvalidArgument(field + ".contact_zone",
                         "must be a finite length >= 0 (0 = default 0.005), got " + Num(zone));
  }
  cell.contact_zone = zone > 0 ? zone : std::max(0.005, cell.safety_margin);
  if (cell.contact_zone < cell.safety_margin) {
    ThrowInvalidArgument(field + ".contact_zone",
                         "must be at least the safety margin (" + Num(cell.safety_margin) +
                             " m), got " + Num(cell.contact_zone));
  }
  return cell;
}

}  // namespace cellplan::collision
