#include "common/collision/collision_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <random>
#include <set>

#include "common/collision/convex_parts.h"
#include "common/collision/mesh_bvh.h"
#include "common/collision/sphere_checker.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"

namespace cellplan::collision {
namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

// How a body's geometry reaches the margin: primitives are inflated (exact for spheres, capsules
// and the sides of cylinders; conservative at box corners), meshes are not.
struct BodyGeometry {
  Shape shape;    // as given, uninflated (RobotBodies)
  Geometry half;  // inflated by margin/2 (primitives); the raw mesh otherwise
  Geometry full;  // inflated by the whole margin (primitives); the raw mesh otherwise
  bool is_mesh = false;
  // Against a mesh, capsules, boxes and spheres skip FCL: an own AABB tree over the triangles and
  // exact segment-triangle / box-triangle tests (same inflation by the whole margin).
  enum class Prim { kOther, kCapsule, kBox, kSphere } prim = Prim::kOther;
  Eigen::Vector3d prim_half = Eigen::Vector3d::Zero();  // box half extents, raw
  double prim_radius = 0;                               // capsule / sphere radius, raw
  double prim_half_length = 0;                          // capsule half length along local z
  std::shared_ptr<const MeshBvh> bvh;                   // meshes only
  // A robot link mesh's covering spheres (mesh frame, pinned on the wire): they contain the mesh
  // surface, so when they are apart from the other body by more than the margin, so is the mesh.
  std::shared_ptr<const CoveringSpheres> spheres;
  // Its convex parts (convex_parts.h): the check between the spheres and the exact mesh for robot
  // pairs; fitted from the mesh when the spheres are given.
  std::shared_ptr<const ConvexParts> parts;
  // Raw shape's bounding box in its own frame.
  Eigen::Vector3d aabb_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d aabb_half = Eigen::Vector3d::Zero();
};

struct Aabb {
  Eigen::Vector3d lo, hi;
};

// Longest triangle edge in a robot link's tree (MeshBvh max_edge), metres.
constexpr double kLinkBvhEdge = 0.02;
// Convex parts per robot link mesh (convex_parts.h), at most.
constexpr int kLinkConvexParts = 8;

Geometry MakeMeshGeometry(const TriangleMesh& mesh) {
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> points(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) tris.emplace_back(t.x(), t.y(), t.z());
  bvh->beginModel(static_cast<int>(tris.size()), static_cast<int>(points.size()));
  bvh->addSubModel(points, tris);
  bvh->endModel();
  return bvh;
}

// A primitive shape inflated by `d` (d = 0: the shape itself).
Geometry MakePrimitive(const Shape& s, double d) {
  switch (s.kind) {
    case Shape::Kind::kBox:
      return std::make_shared<fcl::Boxd>(s.box_size.x() + 2 * d, s.box_size.y() + 2 * d,
                                         s.box_size.z() + 2 * d);
    case Shape::Kind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(s.radius + d, s.length + 2 * d);
    case Shape::Kind::kSphere:
      return std::make_shared<fcl::Sphered>(s.radius + d);
    case Shape::Kind::kCapsule:
      return std::make_shared<fcl::Capsuled>(s.radius + d, s.length);
    case Shape::Kind::kMesh:
      break;
  }
  return nullptr;
}

BodyGeometry MakeGeometry(const Shape& s, double margin) {
  BodyGeometry g;
  g.shape = s;
  if (s.kind == Shape::Kind::kMesh) {
    g.is_mesh = true;
    g.half = g.full = MakeMeshGeometry(s.mesh);
    g.bvh = std::make_shared<const MeshBvh>(s.mesh.vertices, s.mesh.triangles);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (const auto& v : s.mesh.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    g.aabb_center = (lo + hi) / 2;
    g.aabb_half = (hi - lo) / 2;
    return g;
  }
  g.half = MakePrimitive(s, margin / 2);
  g.full = MakePrimitive(s, margin);
  switch (s.kind) {
    case Shape::Kind::kBox:
      g.aabb_half = s.box_size / 2;
      g.prim = BodyGeometry::Prim::kBox;
      g.prim_half = s.box_size / 2;
      break;
    case Shape::Kind::kCylinder: g.aabb_half = {s.radius, s.radius, s.length / 2}; break;
    case Shape::Kind::kSphere:
      g.aabb_half = Eigen::Vector3d::Constant(s.radius);
      g.prim = BodyGeometry::Prim::kSphere;
      g.prim_radius = s.radius;
      break;
    case Shape::Kind::kCapsule:
      g.aabb_half = {s.radius, s.radius, s.length / 2 + s.radius};
      g.prim = BodyGeometry::Prim::kCapsule;
      g.prim_radius = s.radius;
      g.prim_half_length = s.length / 2;
      break;
    case Shape::Kind::kMesh: break;
  }
  return g;
}

// A capsule along local z (radius, axis length), centred on its frame.
BodyGeometry MakeCapsule(double radius, double length, double margin) {
  Shape s;
  s.kind = Shape::Kind::kCapsule;
  s.radius = radius;
  s.length = std::max(length, 1e-6);
  return MakeGeometry(s, margin);
}

// Pose of a z-aligned shape whose axis runs from p0 to p1.
Eigen::Isometry3d SegmentPose(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = (p0 + p1) / 2;
  const Eigen::Vector3d dir = p1 - p0;
  if (dir.norm() > 1e-12) {
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), dir.normalized())
                        .toRotationMatrix();
  }
  return pose;
}

Aabb WorldAabb(const BodyGeometry& g, const Eigen::Isometry3d& tf) {
  const Eigen::Vector3d c = tf * g.aabb_center;
  const Eigen::Vector3d h = tf.linear().cwiseAbs() * g.aabb_half;
  return {c - h, c + h};
}

bool Overlap(const Aabb& a, const Aabb& b, double margin) {
  return (a.lo.array() <= b.hi.array() + margin).all() &&
         (b.lo.array() <= a.hi.array() + margin).all();
}

// A primitive (capsule, box, sphere) inflated by `margin` against a mesh with its own BVH.
bool PrimitiveVsMesh(const BodyGeometry& p, const Eigen::Isometry3d& tp, const BodyGeometry& mesh,
                     const Eigen::Isometry3d& tm, double margin) {
  const Eigen::Isometry3d rel = tm.inverse() * tp;  // primitive frame -> mesh frame
  switch (p.prim) {
    case BodyGeometry::Prim::kCapsule: {
      const Eigen::Vector3d axis = rel.linear().col(2) * p.prim_half_length;
      return mesh.bvh->CapsuleHits(rel.translation() - axis, rel.translation() + axis,
                                   p.prim_radius + margin);
    }
    case BodyGeometry::Prim::kSphere:
      return mesh.bvh->SphereHits(rel.translation(), p.prim_radius + margin);
    case BodyGeometry::Prim::kBox:
      return mesh.bvh->BoxHits(rel.linear(), rel.translation(),
                               p.prim_half + Eigen::Vector3d::Constant(margin));
    case BodyGeometry::Prim::kOther:
      break;
  }
  return false;
}

// False only when the spheres of `a` (which contain its mesh) are farther than `margin` from `b`
// (sphere_checker.h; `b`'s own spheres when it has them, else its exact shape).
bool SpheresMayTouch(const BodyGeometry& a, const Eigen::Isometry3d& ta, const BodyGeometry& b,
                     const Eigen::Isometry3d& tb, double margin) {
  const CoveringSpheres& s = *a.spheres;
  const Eigen::Isometry3d b_from_a = tb.inverse(Eigen::Isometry) * ta;  // a's frame -> b's frame
  if (b.spheres) return SpheresTouchSpheres(s, b_from_a, *b.spheres, margin);
  if (b.is_mesh && b.bvh) return SpheresTouchMesh(s, b_from_a, *b.bvh, margin);
  const Shape& o = b.shape;
  switch (o.kind) {
    case Shape::Kind::kBox: return SpheresTouchBox(s, b_from_a, o.box_size / 2, margin);
    case Shape::Kind::kSphere: return SpheresTouchSphere(s, b_from_a, o.radius, margin);
    case Shape::Kind::kCapsule:
      return SpheresTouchCapsule(s, b_from_a, o.length / 2, o.radius, margin);
    case Shape::Kind::kCylinder:
      return SpheresTouchCylinder(s, b_from_a, o.length / 2, o.radius, margin);
    case Shape::Kind::kMesh: break;
  }
  return true;  // no sphere test: leave it to the exact check
}

// `s`'s spheres placed by `tf` (centres as columns, radii; padding entries keep radius -1e30).
void PlaceSpheres(const CoveringSpheres& s, const Eigen::Isometry3d& tf, Eigen::Matrix3Xd* centres,
                  Eigen::ArrayXd* radii) {
  constexpr int kB = CoveringSpheres::kBlock;
  const auto& blocks = s.blocks();
  centres->resize(3, kB * static_cast<Eigen::Index>(blocks.size()));
  radii->resize(centres->cols());
  const Eigen::Matrix3d rot = tf.linear();
  for (size_t b = 0; b < blocks.size(); ++b) {
    centres->middleCols<kB>(kB * b) = (rot * blocks[b].c).colwise() + tf.translation();
    radii->segment<kB>(kB * b) = blocks[b].r.transpose();
  }
}

// True when `a` has convex parts, `b` is a box, and the parts' hulls are farther than the margin
// from it (convex_parts.h): then a's mesh is too.
bool PartsApartFromBox(const BodyGeometry& a, const Eigen::Isometry3d& ta, const BodyGeometry& b,
                       const Eigen::Isometry3d& tb, double margin) {
  if (!a.parts || b.prim != BodyGeometry::Prim::kBox) return false;
  return ConvexPartsApartFromBox(*a.parts, ta.inverse(Eigen::Isometry) * tb, b.prim_half, margin);
}

// True when the two bodies are closer than the margin (or intersect).
// `spheres_final`: a body's covering spheres decide against the cell (kSpheres), refined by its
// convex parts against a box; otherwise a touch is confirmed on the exact mesh (kExact, and every
// robot-robot pair, where the convex parts come first).
bool NarrowPhase(const BodyGeometry& a, const Eigen::Isometry3d& ta, const BodyGeometry& b,
                 const Eigen::Isometry3d& tb, double margin, bool spheres_final) {
  // Covering spheres first: apart means apart (they contain the mesh); a touch is final or is
  // confirmed exactly below (FCL's mesh-mesh distance costs milliseconds).
  if (a.spheres || b.spheres) {
    const bool touch = a.spheres ? SpheresMayTouch(a, ta, b, tb, margin) : SpheresMayTouch(b, tb, a, ta, margin);
    if (!touch) return false;
    // A link's convex parts against a box (the cell's obstacles, the held piece): apart is final.
    if (PartsApartFromBox(a, ta, b, tb, margin) || PartsApartFromBox(b, tb, a, ta, margin)) return false;
    if (spheres_final) return true;
    // Two meshes whose spheres touch: each side's spheres against the other's exact mesh first
    // (one padding instead of two; the spheres contain their mesh, so apart is final), then the
    // exact mesh pair only when both still touch.
    // The exact pair: the own BVH pair traversal with exact triangle distances (FCL's mesh-mesh
    // distance costs ~1 ms here; meshes without spheres still go to FCL below).
    if (a.spheres && b.spheres && a.bvh && b.bvh) {
      const Eigen::Isometry3d a_from_b = ta.inverse(Eigen::Isometry) * tb;
      // Hulls of the convex parts apart: the meshes they contain are apart.
      if (a.parts && b.parts && ConvexPartsApart(*a.parts, a_from_b, *b.parts, margin)) return false;
      if (!SpheresTouchMesh(*a.spheres, a_from_b.inverse(Eigen::Isometry), *b.bvh, margin)) return false;
      if (!SpheresTouchMesh(*b.spheres, a_from_b, *a.bvh, margin)) return false;
      return a.bvh->MeshWithin(*b.bvh, a_from_b, margin);
    }
  }
  if (a.is_mesh && a.bvh && !b.is_mesh && b.prim != BodyGeometry::Prim::kOther) {
    return PrimitiveVsMesh(b, tb, a, ta, margin);
  }
  if (b.is_mesh && b.bvh && !a.is_mesh && a.prim != BodyGeometry::Prim::kOther) {
    return PrimitiveVsMesh(a, ta, b, tb, margin);
  }
  fcl::CollisionRequestd request;  // one contact, no contact points: a yes/no answer
  fcl::CollisionResultd result;
  fcl::detail::GJKSolver_libccd<double> solver;
  const fcl::CollisionGeometryd* ga;
  const fcl::CollisionGeometryd* gb;
  if (!a.is_mesh && !b.is_mesh) {
    ga = a.half.get();
    gb = b.half.get();
  } else if (a.is_mesh && !b.is_mesh) {
    ga = a.half.get();
    gb = b.full.get();
  } else if (!a.is_mesh && b.is_mesh) {
    ga = a.full.get();
    gb = b.half.get();
  } else {
    ga = a.half.get();
    gb = b.half.get();
  }
  // libccd: ~7x faster than FCL's GJKSolver_indep on capsule-vs-10k-triangle mesh (collision_bench).
  if (fcl::collide(ga, ta, gb, tb, &solver, request, result) > 0) return true;
  if (a.is_mesh && b.is_mesh && margin > 0) {
    fcl::DistanceRequestd drequest;
    fcl::DistanceResultd dresult;
    const double d = fcl::distance(ga, ta, gb, tb, &solver, drequest, dresult);
    return d < margin;
  }
  return false;
}

// The present pieces' cheap exact rejection before NarrowPhase (issue #15): true when the
// inflated primitive body (capsule, box, sphere, each by margin/2 as NarrowPhase inflates them)
// is farther from the piece box's circumscribed sphere (of the box inflated by margin/2) than a
// micrometre, so the inflated shapes are apart and NarrowPhase would say free.
bool PieceClearlyApart(const BodyGeometry& body, const Eigen::Isometry3d& tb,
                       const BodyGeometry& piece, const Eigen::Isometry3d& tp, double margin) {
  if (piece.prim != BodyGeometry::Prim::kBox || body.is_mesh) return false;
  constexpr double kSlack = 1e-6;  // m, FCL's contact tolerance and rounding
  const Eigen::Vector3d c = tp.translation();
  const double r = (piece.prim_half + Eigen::Vector3d::Constant(margin / 2)).norm() + kSlack;
  switch (body.prim) {
    case BodyGeometry::Prim::kCapsule: {
      const Eigen::Vector3d axis = tb.linear().col(2) * body.prim_half_length;
      const Eigen::Vector3d p0 = tb.translation() - axis, d = 2 * axis;
      const double len2 = d.squaredNorm();
      const double t = len2 > 0 ? std::clamp((c - p0).dot(d) / len2, 0.0, 1.0) : 0.0;
      return (c - (p0 + t * d)).norm() > r + body.prim_radius + margin / 2;
    }
    case BodyGeometry::Prim::kSphere:
      return (c - tb.translation()).norm() > r + body.prim_radius + margin / 2;
    case BodyGeometry::Prim::kBox: {
      const Eigen::Vector3d local = tb.inverse(Eigen::Isometry) * c;
      const Eigen::Vector3d half = body.prim_half + Eigen::Vector3d::Constant(margin / 2);
      return (local - local.cwiseMax(-half).cwiseMin(half)).norm() > r;
    }
    case BodyGeometry::Prim::kOther: break;
  }
  return false;
}

struct MovingBody {
  std::string name;
  int frame = 0;  // index into LinkFrames: 0 root .. 6 links, 7 flange, 8 TCP
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();         // gripper open / default
  Eigen::Isometry3d local_closed = Eigen::Isometry3d::Identity();  // gripper closed (holding)
  Eigen::Isometry3d local_released = Eigen::Isometry3d::Identity();  // at release_width (issue #15)
  BodyGeometry geometry;
  int link = -1;  // 0..6 for arm links, 7 for gripper parts, 8 for held pieces
};

struct StaticBody {
  std::string name;
  Eigen::Isometry3d pose;
  BodyGeometry geometry;
  Aabb aabb;
};

const char* const kLinkNames[7] = {"base",   "shoulder", "upper_arm", "forearm",
                                   "wrist1", "wrist2",   "wrist3"};

bool NameMatches(const std::string& pattern, const std::string& body) {
  if (pattern == body) return true;
  if (body.size() > pattern.size() && body.compare(0, pattern.size(), pattern) == 0) {
    const char c = body[pattern.size()];
    return c == '.' || c == ':';
  }
  return false;
}

}  // namespace

struct CollisionModel::Impl {
  kinematics::RobotModel robot;
  CellModel cell;
  double margin = 0;
  bool urdf = false;  // bodies from the URDF's links (no capsules, no sampled "always" pairs)
  bool spheres_final = true;  // covering spheres decide (else: confirmed on the exact mesh)
  std::vector<MovingBody> moving;  // links, gripper parts, then one held body per workpiece type
  std::vector<StaticBody> statics;
  int first_held = 0;

  // Per context (0 = empty-handed, 1 + k = holding type k): which moving bodies exist, the
  // self-collision pairs to test and the (moving, static) pairs to test.
  struct Context {
    std::vector<int> bodies;
    std::vector<std::pair<int, int>> self_pairs;
    std::vector<std::pair<int, int>> cell_pairs;
    // The same with the phase-limited pairs of the kinds in mask m also allowed (CheckOptions).
    std::array<std::vector<std::pair<int, int>>, kPhaseMasks> phase_self_pairs, phase_cell_pairs;
  };
  std::vector<Context> contexts;

  bool Allowed(const std::string& a, const std::string& b) const {
    for (const auto& [pa, pb] : cell.allowed_collisions) {
      if ((NameMatches(pa, a) && NameMatches(pb, b)) || (NameMatches(pa, b) && NameMatches(pb, a))) {
        return true;
      }
    }
    return false;
  }

  bool PhaseAllowed(const std::string& a, const std::string& b, uint32_t mask) const {
    for (const PhasedPair& p : cell.phased_collisions) {
      if (!(p.kinds & mask)) continue;
      if ((NameMatches(p.a, a) && NameMatches(p.b, b)) || (NameMatches(p.a, b) && NameMatches(p.b, a))) {
        return true;
      }
    }
    return false;
  }

  static bool Adjacent(const MovingBody& a, const MovingBody& b) {
    if (a.link >= 0 && a.link <= 6 && b.link >= 0 && b.link <= 6) return std::abs(a.link - b.link) <= 1;
    const auto adj_gripper = [](const MovingBody& g, const MovingBody& o) {
      return g.link == 7 && (o.link == 6 || o.link == 7 || o.link == 8);
    };
    return adj_gripper(a, b) || adj_gripper(b, a);
  }

  const Eigen::Isometry3d& Local(const MovingBody& b, bool holding) const {
    return holding ? b.local_closed : b.local;
  }
};

CollisionModel::CollisionModel(const kinematics::RobotModel& robot, const CellModel& cell)
    : CollisionModel(robot, cell, RobotGeometry{}) {}

CollisionModel::CollisionModel(const kinematics::RobotModel& robot, const CellModel& cell,
                               const std::vector<LinkMesh>& link_meshes)
    : CollisionModel(robot, cell, RobotGeometry{{}, link_meshes}) {}

CollisionModel::CollisionModel(const kinematics::RobotModel& robot, const CellModel& cell,
                               const RobotGeometry& geometry)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.robot = robot;
  m.cell = cell;
  if (!std::isfinite(cell.safety_margin) || cell.safety_margin < 0) {
    ThrowInvalidArgument("cell.safety_margin", "must be a finite value >= 0");
  }
  m.margin = cell.safety_margin;
  m.urdf = !geometry.links.empty();
  m.spheres_final = geometry.check == RobotGeometry::CollisionCheck::kSpheres;
  // A URDF robot's bodies: one per collision element, named by the link ("link#k" for the k-th of
  // several), fixed in its link frame; adjacency follows the link frames.
  const auto AddUrdfLinks = [&m](const std::vector<RobotLink>& links) {
    for (const RobotLink& link : links) {
      for (size_t k = 0; k < link.shapes.size(); ++k) {
        MovingBody b;
        b.name = link.shapes.size() == 1 ? link.name : link.name + "#" + std::to_string(k);
        b.frame = link.frame;
        b.link = link.frame;
        b.geometry = MakeGeometry(link.shapes[k].shape, m.margin);
        // Pinned covering spheres (never fitted here); a mesh without them is checked exactly.
        if (b.geometry.is_mesh && link.shapes[k].spheres.size() > 0) {
          b.geometry.spheres = std::make_shared<const CoveringSpheres>(link.shapes[k].spheres);
          // The exact confirmation of near robot pairs traverses this tree: slivers split to 20 mm
          // (MeshWithin on the UR5's near pairs: ~0.7 ms unsplit, ~0.27 ms split).
          b.geometry.bvh = std::make_shared<const MeshBvh>(link.shapes[k].shape.mesh.vertices,
                                                           link.shapes[k].shape.mesh.triangles, kLinkBvhEdge);
          b.geometry.parts = std::make_shared<const ConvexParts>(
              link.shapes[k].shape.mesh.vertices, link.shapes[k].shape.mesh.triangles, kLinkConvexParts);
        }
        b.local = b.local_closed = link.shapes[k].origin;
        m.moving.push_back(std::move(b));
      }
    }
  };

  // --- Arm links. Link frames (the chain's) at q = 0, and the DH frames of the closed-form model
  // in which the capsules are laid out and link_meshes offsets are given.
  const auto frames0 = kinematics::LinkFrames(robot, kinematics::Joints::Zero());
  std::array<Eigen::Isometry3d, 7> dh0;
  dh0[0] = robot.base * robot.dh_base;
  for (int i = 0; i < kinematics::kDof; ++i) dh0[i + 1] = dh0[i] * kinematics::DhTransform(robot.dh[i], 0);
  if (!geometry.links.empty()) AddUrdfLinks(geometry.links);
  const double d4 = robot.dh[3].d;
  // Sideways offsets (along the parallel joint axes) of the upper arm and forearm tubes, in UR
  // proportions: the upper arm sits outboard of the wrist line, the forearm close to the arm plane.
  const double upper_off = 1.2 * d4, fore_off = 0.2 * d4;
  const double scale = std::max(std::abs(robot.dh[1].a), 0.1);
  std::array<double, 7> radius{};
  for (int i = 0; i < 7; ++i) {
    radius[i] = robot.link_radius[i] > 0 ? robot.link_radius[i] : (i < 3 ? 0.15 : 0.1) * scale;
  }
  const auto origin = [&](int i) -> Eigen::Vector3d { return dh0[i].translation(); };
  const auto zaxis = [&](int i) -> Eigen::Vector3d { return dh0[i].linear().col(2); };
  // World segment endpoints at q = 0 for links 1..6.
  std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 7> seg;
  seg[1] = {origin(1), origin(1) + upper_off * zaxis(1)};
  seg[2] = {origin(1) + upper_off * zaxis(1), origin(2) + upper_off * zaxis(2)};
  seg[3] = {origin(2) + fore_off * zaxis(2), origin(3) + fore_off * zaxis(3)};
  seg[4] = {origin(3) + fore_off * zaxis(3), origin(4)};
  seg[5] = {origin(4), origin(5)};
  seg[6] = {origin(5), origin(6)};

  std::vector<const LinkMesh*> mesh_for(7, nullptr);
  for (const auto& lm : geometry.link_meshes) {
    if (lm.link < 0 || lm.link > 6) {
      ThrowInvalidArgument("robot.link_meshes", "link index must be 0..6");
    }
    mesh_for[lm.link] = &lm;
  }
  for (int i = 0; i < 7 && geometry.links.empty(); ++i) {
    const Eigen::Isometry3d dh_in_link = frames0[i].inverse(Eigen::Isometry) * dh0[i];
    MovingBody b;
    b.name = kLinkNames[i];
    b.frame = i;
    b.link = i;
    if (mesh_for[i]) {
      Shape s;
      s.kind = Shape::Kind::kMesh;
      s.mesh = mesh_for[i]->mesh;
      b.geometry = MakeGeometry(s, m.margin);
      b.local = dh_in_link * mesh_for[i]->offset;
    } else if (i == 0) {
      // The base: a cylinder from the mounting face up to the shoulder axis.
      Shape s;
      s.kind = Shape::Kind::kCylinder;
      s.radius = radius[0];
      s.length = std::max(robot.dh[0].d, 1e-3);
      b.geometry = MakeGeometry(s, m.margin);
      b.local = dh_in_link * Eigen::Translation3d(0, 0, s.length / 2);
    } else {
      const Eigen::Isometry3d inv = frames0[i].inverse();
      const Eigen::Vector3d p0 = inv * seg[i].first, p1 = inv * seg[i].second;
      b.geometry = MakeCapsule(radius[i], (p1 - p0).norm(), m.margin);
      b.local = SegmentPose(p0, p1);
    }
    b.local_closed = b.local;
    m.moving.push_back(std::move(b));
  }

  // --- Gripper: a palm box on the flange and two fingers closing along the tool y axis.
  const Gripper& g = cell.gripper;
  if (g.length > 0) {
    const double len = g.length;
    Eigen::Vector3d finger = g.finger_size;
    if (finger.x() <= 0) finger = {0.15 * len, len / 15, 0.4 * len};
    finger.z() = std::min(finger.z(), len);
    Eigen::Vector3d body = g.body_size;
    if (body.x() <= 0) {
      body = {0.4 * len, g.open_width + 2 * finger.y() + 0.01, std::max(len - finger.z(), 1e-3)};
    }
    body.z() = std::min(body.z(), len);
    MovingBody palm;
    palm.name = "gripper.body";
    palm.frame = kinematics::kFlangeFrame;
    palm.link = 7;
    Shape s;
    s.kind = Shape::Kind::kBox;
    s.box_size = body;
    palm.geometry = MakeGeometry(s, m.margin);
    palm.local.translation() = Eigen::Vector3d(0, 0, body.z() / 2);
    palm.local_closed = palm.local;
    m.moving.push_back(std::move(palm));
    for (int side : {+1, -1}) {
      MovingBody f;
      f.name = side > 0 ? "gripper.finger_left" : "gripper.finger_right";
      f.frame = kinematics::kFlangeFrame;
      f.link = 7;
      s.box_size = finger;
      f.geometry = MakeGeometry(s, m.margin);
      // Fingertips end at the TCP; the jaw opening is the gap between the inner faces.
      const double z = len - finger.z() / 2;
      f.local.translation() = Eigen::Vector3d(0, side * (g.open_width + finger.y()) / 2, z);
      f.local_closed.translation() = Eigen::Vector3d(0, side * (g.closed_width + finger.y()) / 2, z);
      f.local_released.translation() =
          Eigen::Vector3d(0, side * (std::max(g.release_width, g.closed_width) + finger.y()) / 2, z);
      m.moving.push_back(std::move(f));
    }
  }

  // --- Held pieces, one per workpiece type, at the TCP.
  m.first_held = static_cast<int>(m.moving.size());
  for (const auto& type : cell.workpiece_types) {
    MovingBody h;
    h.name = "held:" + type.name;
    h.frame = kinematics::kTcpFrame;
    h.link = 8;
    h.geometry = MakeGeometry(type.shape, m.margin);
    h.local = h.local_closed = type.grasp_offset;
    m.moving.push_back(std::move(h));
  }

  for (MovingBody& b : m.moving) {
    if (b.name.rfind("gripper.finger_", 0) != 0) b.local_released = b.local;
  }

  // --- Obstacles.
  for (const auto& o : cell.obstacles) {
    StaticBody s;
    s.name = o.name;
    s.pose = o.pose;
    s.geometry = MakeGeometry(o.shape, m.margin);
    s.aabb = WorldAabb(s.geometry, o.pose);
    m.statics.push_back(std::move(s));
  }

  // Every allowed-pair name must name something, so that a typo is not silently ignored.
  const size_t n_static = cell.allowed_collisions.size();
  for (size_t i = 0; i < n_static + cell.phased_collisions.size(); ++i) {
    for (int side = 0; side < 2; ++side) {
      const PhasedPair* phased = i < n_static ? nullptr : &cell.phased_collisions[i - n_static];
      const std::string& name =
          phased ? (side == 0 ? phased->a : phased->b)
                 : (side == 0 ? cell.allowed_collisions[i].first : cell.allowed_collisions[i].second);
      bool found = false;
      for (const auto& b : m.moving) found = found || NameMatches(name, b.name);
      for (const auto& b : m.statics) found = found || NameMatches(name, b.name);
      found = found || name == "held" || name == "gripper";
      if (!found) {
        ThrowInvalidArgument(
            "cell.allowed_collisions[" + std::to_string(phased ? phased->index : static_cast<int>(i)) +
                "]." + (side == 0 ? "a" : "b"),
            "unknown body '" + name + "' (known: " + [&] {
              std::string all;
              for (const auto& n : BodyNames()) all += (all.empty() ? "" : ", ") + n;
              return all;
            }() + ", held, gripper)");
      }
    }
  }

  // --- Pair lists per context.
  const int n_contexts = 1 + static_cast<int>(cell.workpiece_types.size());
  m.contexts.resize(n_contexts);
  for (int c = 0; c < n_contexts; ++c) {
    Impl::Context& ctx = m.contexts[c];
    for (int i = 0; i < m.first_held; ++i) ctx.bodies.push_back(i);
    if (c > 0) ctx.bodies.push_back(m.first_held + c - 1);
    for (size_t x = 0; x < ctx.bodies.size(); ++x) {
      for (size_t y = x + 1; y < ctx.bodies.size(); ++y) {
        const MovingBody& a = m.moving[ctx.bodies[x]];
        const MovingBody& b = m.moving[ctx.bodies[y]];
        if (Impl::Adjacent(a, b) || m.Allowed(a.name, b.name)) continue;
        ctx.self_pairs.emplace_back(ctx.bodies[x], ctx.bodies[y]);
        for (uint32_t k = 0; k < kPhaseMasks; ++k) {
          if (!m.PhaseAllowed(a.name, b.name, k)) ctx.phase_self_pairs[k].emplace_back(ctx.bodies[x], ctx.bodies[y]);
        }
      }
      for (size_t s = 0; s < m.statics.size(); ++s) {
        const std::string& a = m.moving[ctx.bodies[x]].name;
        if (m.Allowed(a, m.statics[s].name)) continue;
        ctx.cell_pairs.emplace_back(ctx.bodies[x], static_cast<int>(s));
        for (uint32_t k = 0; k < kPhaseMasks; ++k) {
          if (!m.PhaseAllowed(a, m.statics[s].name, k)) ctx.phase_cell_pairs[k].emplace_back(ctx.bodies[x], static_cast<int>(s));
        }
      }
    }
  }

  // Pairs of links that collide in every sampled configuration touch by construction (their
  // primitives overlap at a shared joint housing): treat them as adjacent, as MoveIt's setup
  // assistant does. Fixed seed, so the model is deterministic. A URDF robot's pairs are not guessed
  // here: they come pinned from the cell (see SelfCollisionPairs, computed once per robot).
  if (!m.urdf) {
    std::mt19937_64 rng(12345);
    constexpr int kSamples = 64;
    std::vector<std::pair<int, int>>& pairs = m.contexts[0].self_pairs;
    std::vector<int> hits(pairs.size(), 0);
    for (int k = 0; k < kSamples; ++k) {
      kinematics::Joints q;
      for (int j = 0; j < kinematics::kDof; ++j) {
        const double lo = std::max(robot.lower[j], -M_PI), hi = std::min(robot.upper[j], M_PI);
        q[j] = lo < hi ? std::uniform_real_distribution<double>(lo, hi)(rng) : lo;
      }
      const auto frames = kinematics::LinkFrames(robot, q);
      for (size_t p = 0; p < pairs.size(); ++p) {
        const MovingBody& a = m.moving[pairs[p].first];
        const MovingBody& b = m.moving[pairs[p].second];
        if (NarrowPhase(a.geometry, frames[a.frame] * a.local, b.geometry,
                        frames[b.frame] * b.local, m.margin, m.spheres_final)) {
          ++hits[p];
        }
      }
    }
    std::set<std::pair<int, int>> always;
    for (size_t p = 0; p < pairs.size(); ++p) {
      if (hits[p] == kSamples && m.moving[pairs[p].first].link <= 7 &&
          m.moving[pairs[p].second].link <= 7) {
        always.insert(pairs[p]);
      }
    }
    for (auto& ctx : m.contexts) {
      std::erase_if(ctx.self_pairs, [&](const auto& p) { return always.count(p) > 0; });
      for (auto& pairs : ctx.phase_self_pairs) {
        std::erase_if(pairs, [&](const auto& p) { return always.count(p) > 0; });
      }
    }
  }
}

CollisionModel::~CollisionModel() = default;

CollisionResult CollisionModel::Check(const kinematics::Joints& q, const std::string& holding) const {
  CheckOptions options;
  options.holding = holding;
  return Check(q, options);
}

CollisionResult CollisionModel::Check(const kinematics::Joints& q, const CheckOptions& options) const {
  const Impl& m = *impl_;
  const std::string& holding = options.holding;
  int context = 0;
  if (!holding.empty()) {
    for (size_t k = 0; k < m.cell.workpiece_types.size(); ++k) {
      if (m.cell.workpiece_types[k].name == holding) context = 1 + static_cast<int>(k);
    }
    if (context == 0) ThrowInvalidArgument("holding", "unknown workpiece type '" + holding + "'");
  }
  const bool closed = context > 0;
  const bool released = !closed && options.released;
  const Impl::Context& ctx = m.contexts[context];
  const uint32_t phases = options.allow_phases;
  if (phases >= kPhaseMasks) ThrowInvalidArgument("allow_phases", "unknown segment kind");
  const auto frames = kinematics::LinkFrames(m.robot, q);

  // World poses and boxes of this context's moving bodies (indexed by body id; few bodies).
  constexpr int kMaxBodies = 64;
  thread_local std::vector<Eigen::Isometry3d> tf;
  thread_local std::vector<Aabb> box;
  if (tf.size() < m.moving.size()) {
    tf.resize(std::max<size_t>(m.moving.size(), kMaxBodies));
    box.resize(tf.size());
  }
  for (int i : ctx.bodies) {
    const MovingBody& b = m.moving[i];
    tf[i] = frames[b.frame] * (released ? b.local_released : m.Local(b, closed));
    box[i] = WorldAabb(b.geometry, tf[i]);
  }

  CollisionResult out;
  const auto& self_pairs = phases ? ctx.phase_self_pairs[phases] : ctx.self_pairs;
  const auto& cell_pairs = phases ? ctx.phase_cell_pairs[phases] : ctx.cell_pairs;
  if (options.pieces) {
    // The workpieces lying in the cell: each is its type's held body, placed at its pose. The
    // first colliding (piece, body) in list order is the answer, with or without the index.
    const std::vector<PresentPiece>& pieces = *options.pieces;
    // `quick`: the cheap rejection first (with the index; the plain loop is the reference).
    const auto narrow = [&](int k, int i, bool quick) {
      const PresentPiece& p = pieces[k];
      const BodyGeometry& g = m.moving.at(m.first_held + p.type).geometry;
      if (quick && PieceClearlyApart(m.moving[i].geometry, tf[i], g, p.pose, m.margin)) return false;
      if (!NarrowPhase(m.moving[i].geometry, tf[i], g, p.pose, m.margin, m.spheres_final)) return false;
      out.in_collision = true;
      out.body_a = m.moving[i].name;
      out.body_b = "workpiece:" + p.id;
      return true;
    };
    if (const PieceIndex* index = options.piece_index) {
      if (index->size() != pieces.size()) ThrowInvalidArgument("piece_index", "not built for these pieces");
      // (piece, position in ctx.bodies) pairs whose boxes overlap, then in the loop's order.
      thread_local std::vector<int> hits;
      thread_local std::vector<std::pair<int, int>> pairs;
      pairs.clear();
      for (size_t x = 0; x < ctx.bodies.size(); ++x) {
        hits.clear();
        const int i = ctx.bodies[x];
        index->Query({box[i].lo, box[i].hi}, m.margin, &hits);
        if (hits.empty()) continue;
        // A body with covering spheres (a URDF link): only the pieces its spheres come near. The
        // others would end in NarrowPhase's first test, the spheres against the piece, which
        // lies in its box (PieceIndex::SpheresNear): dropping them changes no answer.
        if (const CoveringSpheres* s = m.moving[i].geometry.spheres.get()) {
          thread_local Eigen::Matrix3Xd centres;
          thread_local Eigen::ArrayXd radii;
          PlaceSpheres(*s, tf[i], &centres, &radii);
          std::erase_if(hits, [&](int k) { return !index->SpheresNear(k, centres, radii, m.margin); });
        }
        for (int k : hits) pairs.emplace_back(k, static_cast<int>(x));
      }
      std::sort(pairs.begin(), pairs.end());
      for (const auto& [k, x] : pairs) {
        if (narrow(k, ctx.bodies[x], true)) return out;
      }
    } else {
      for (size_t k = 0; k < pieces.size(); ++k) {
        const Aabb pbox = WorldAabb(m.moving.at(m.first_held + pieces[k].type).geometry, pieces[k].pose);
        for (int i : ctx.bodies) {
          if (Overlap(box[i], pbox, m.margin) && narrow(static_cast<int>(k), i, false)) return out;
        }
      }
    }
  }
  if (options.skip_cell) return out;
  for (const auto& [i, s] : cell_pairs) {
    const StaticBody& o = m.statics[s];
    if (!Overlap(box[i], o.aabb, m.margin)) continue;
    if (NarrowPhase(m.moving[i].geometry, tf[i], o.geometry, o.pose, m.margin, m.spheres_final)) {
      out.in_collision = true;
      out.body_a = m.moving[i].name;
      out.body_b = o.name;
      return out;
    }
  }
  // Robot-robot pairs last: a touch of their spheres is confirmed on the exact pair, the costly
  // step, which a configuration already colliding with the cell never reaches.
  for (const auto& [i, j] : self_pairs) {
    if (!Overlap(box[i], box[j], m.margin)) continue;
    if (NarrowPhase(m.moving[i].geometry, tf[i], m.moving[j].geometry, tf[j], m.margin, false)) {
      out.in_collision = true;
      out.self_collision = true;
      out.body_a = m.moving[i].name;
      out.body_b = m.moving[j].name;
      return out;
    }
  }
  return out;
}

int CollisionModel::FirstCollision(std::span<const kinematics::Joints> qs, const std::string& holding,
                                   CollisionResult* hit) const {
  // One configuration after the other for now; the batch is the seam for FK in SIMD lanes across
  // configurations (issue #17).
  for (size_t k = 0; k < qs.size(); ++k) {
    CollisionResult r = Check(qs[k], holding);
    if (r.in_collision) {
      if (hit) *hit = std::move(r);
      return static_cast<int>(k);
    }
  }
  return -1;
}

bool CollisionModel::SamePairs(const std::string& holding, uint32_t a, uint32_t b) const {
  const Impl& m = *impl_;
  int context = 0;
  for (size_t k = 0; k < m.cell.workpiece_types.size(); ++k) {
    if (m.cell.workpiece_types[k].name == holding) context = 1 + static_cast<int>(k);
  }
  if (!holding.empty() && context == 0) ThrowInvalidArgument("holding", "unknown workpiece type '" + holding + "'");
  if (a >= kPhaseMasks || b >= kPhaseMasks) ThrowInvalidArgument("allow_phases", "unknown segment kind");
  const Impl::Context& ctx = m.contexts[context];
  // As Check picks them: mask 0 is the unconditional list.
  const auto self = [&](uint32_t k) -> const auto& { return k ? ctx.phase_self_pairs[k] : ctx.self_pairs; };
  const auto cell = [&](uint32_t k) -> const auto& { return k ? ctx.phase_cell_pairs[k] : ctx.cell_pairs; };
  return self(a) == self(b) && cell(a) == cell(b);
}

PieceIndex CollisionModel::IndexPieces(const std::vector<PresentPiece>& pieces) const {
  const Impl& m = *impl_;
  std::vector<AxisBox> boxes;
  boxes.reserve(pieces.size());
  for (const PresentPiece& p : pieces) {
    const Aabb b = WorldAabb(m.moving.at(m.first_held + p.type).geometry, p.pose);
    boxes.push_back({b.lo, b.hi});
  }
  return PieceIndex(std::move(boxes));
}

const kinematics::RobotModel& CollisionModel::robot() const { return impl_->robot; }
const CellModel& CollisionModel::cell() const { return impl_->cell; }

std::vector<std::string> CollisionModel::BodyNames() const {
  std::vector<std::string> names;
  for (const auto& b : impl_->moving) names.push_back(b.name);
  for (const auto& b : impl_->statics) names.push_back(b.name);
  return names;
}

std::vector<RobotBody> CollisionModel::RobotBodies() const {
  std::vector<RobotBody> out;
  for (const auto& b : impl_->moving) {
    out.push_back({b.name, b.frame, b.geometry.shape, b.local, b.local_closed});
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> CollisionModel::CheckedSelfPairs(
    const std::string& holding) const {
  const Impl& m = *impl_;
  int context = 0;
  for (size_t k = 0; k < m.cell.workpiece_types.size(); ++k) {
    if (m.cell.workpiece_types[k].name == holding) context = 1 + static_cast<int>(k);
  }
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [i, j] : m.contexts[context].self_pairs) {
    out.emplace_back(m.moving[i].name, m.moving[j].name);
  }
  return out;
}

std::vector<CollisionModel::ArmPrimitive> CollisionModel::ArmPrimitives(const kinematics::Joints& q) const {
  const Impl& m = *impl_;
  const auto frames = kinematics::LinkFrames(m.robot, q);
  std::vector<ArmPrimitive> out;
  for (const MovingBody& b : m.moving) {
    if (b.link > 6 || b.geometry.is_mesh) continue;
    ArmPrimitive p;
    p.name = b.name;
    p.pose = frames[b.frame] * b.local;
    if (b.geometry.prim == BodyGeometry::Prim::kCapsule) {
      p.radius = b.geometry.prim_radius;
      p.half_length = b.geometry.prim_half_length;
    } else {
      p.capsule = false;  // the base cylinder
      p.radius = b.geometry.aabb_half.x();
      p.half_length = b.geometry.aabb_half.z();
    }
    out.push_back(p);
  }
  return out;
}

std::vector<CollisionModel::LinkPair> CollisionModel::LinkPairs() const {
  const Impl& m = *impl_;
  std::vector<LinkPair> out;
  for (size_t i = 0; i < m.moving.size(); ++i) {
    for (size_t j = i + 1; j < m.moving.size(); ++j) {
      const MovingBody& a = m.moving[i];
      const MovingBody& b = m.moving[j];
      if (a.link > 6 || b.link > 6) continue;
      out.push_back({a.name, b.name, Impl::Adjacent(a, b)});
    }
  }
  return out;
}

void CollisionModel::LinkPairsInContact(const kinematics::Joints& q, std::vector<char>* contact) const {
  const Impl& m = *impl_;
  const auto frames = kinematics::LinkFrames(m.robot, q);
  contact->clear();
  for (size_t i = 0; i < m.moving.size(); ++i) {
    for (size_t j = i + 1; j < m.moving.size(); ++j) {
      const MovingBody& a = m.moving[i];
      const MovingBody& b = m.moving[j];
      if (a.link > 6 || b.link > 6) continue;
      const Eigen::Isometry3d ta = frames[a.frame] * a.local, tb = frames[b.frame] * b.local;
      const bool near = Overlap(WorldAabb(a.geometry, ta), WorldAabb(b.geometry, tb), m.margin) &&
                        NarrowPhase(a.geometry, ta, b.geometry, tb, m.margin, false);
      contact->push_back(near ? 1 : 0);
    }
  }
}

std::vector<CollisionModel::PairVerdict> CollisionModel::CheckEveryPair(const kinematics::Joints& q,
                                                                        const std::string& holding) const {
  const Impl& m = *impl_;
  int context = 0;
  for (size_t k = 0; k < m.cell.workpiece_types.size(); ++k) {
    if (m.cell.workpiece_types[k].name == holding) context = 1 + static_cast<int>(k);
  }
  if (!holding.empty() && context == 0) ThrowInvalidArgument("holding", "unknown workpiece type '" + holding + "'");
  const bool closed = context > 0;
  const Impl::Context& ctx = m.contexts[context];
  const auto frames = kinematics::LinkFrames(m.robot, q);
  const auto pose = [&](int i) { return frames[m.moving[i].frame] * m.Local(m.moving[i], closed); };
  std::vector<PairVerdict> out;
  for (const auto& [i, j] : ctx.self_pairs) {
    const Eigen::Isometry3d ti = pose(i), tj = pose(j);
    const bool hit = Overlap(WorldAabb(m.moving[i].geometry, ti), WorldAabb(m.moving[j].geometry, tj), m.margin) &&
                     NarrowPhase(m.moving[i].geometry, ti, m.moving[j].geometry, tj, m.margin, false);
    out.push_back({m.moving[i].name, m.moving[j].name, true, hit});
  }
  for (const auto& [i, s] : ctx.cell_pairs) {
    const StaticBody& o = m.statics[s];
    const Eigen::Isometry3d ti = pose(i);
    const bool hit = Overlap(WorldAabb(m.moving[i].geometry, ti), o.aabb, m.margin) &&
                     NarrowPhase(m.moving[i].geometry, ti, o.geometry, o.pose, m.margin, m.spheres_final);
    out.push_back({m.moving[i].name, o.name, false, hit});
  }
  return out;
}

std::vector<DisabledPair> ComputeDisabledPairs(const CollisionModel& model, int samples,
                                               uint64_t seed) {
  const std::vector<CollisionModel::LinkPair> pairs = model.LinkPairs();
  std::vector<int> hits(pairs.size(), 0);
  std::mt19937_64 rng(seed);
  const kinematics::RobotModel& robot = model.robot();
  std::vector<char> contact;
  model.LinkPairsInContact(kinematics::Joints::Zero(), &contact);
  const std::vector<char> at_default = contact;
  for (int k = 0; k < samples; ++k) {
    kinematics::Joints q;
    for (int j = 0; j < kinematics::kDof; ++j) {
      const double lo = std::max(robot.lower[j], -M_PI), hi = std::min(robot.upper[j], M_PI);
      q[j] = lo < hi ? std::uniform_real_distribution<double>(lo, hi)(rng) : lo;
    }
    model.LinkPairsInContact(q, &contact);
    for (size_t p = 0; p < pairs.size(); ++p) hits[p] += contact[p];
  }
  std::vector<DisabledPair> out;
  for (size_t p = 0; p < pairs.size(); ++p) {
    const char* reason = pairs[p].adjacent      ? "adjacent"
                         : at_default[p]        ? "default"
                         : hits[p] == 0         ? "never"
                         : hits[p] >= 0.95 * samples ? "always"
                                                : nullptr;
    if (reason) out.push_back({pairs[p].a, pairs[p].b, reason});
  }
  return out;
}

std::unique_ptr<CollisionModel> CollisionModelFromProto(const v1::RobotModel& robot_msg,
                                                        const v1::CellModel& cell_msg) {
  const kinematics::RobotModel robot = kinematics::RobotFromProto(robot_msg, "robot");
  const CellModel cell = CellFromProto(cell_msg, "cell");
  const RobotGeometry geometry = RobotGeometryFromProto(robot_msg, "robot");
  return std::make_unique<CollisionModel>(robot, cell, geometry);
}

}  // namespace cellplan::collision
