#pragma once
// The cell as the collision checker sees it: named obstacles, the gripper, the workpiece types that
// can be held, allowed pairs and the safety margin. Plain data; FCL stays inside collision_model.cc.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "cellplan/v1/types.pb.h"
#include "common/collision/sphere_set.h"

namespace cellplan::collision {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

struct Shape {
  // kCapsule: the robot's primitive link model only (no cell-file or wire form).
  enum class Kind { kBox, kCylinder, kSphere, kCapsule, kMesh };
  Kind kind = Kind::kBox;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  // full edge lengths
  double radius = 0;
  double length = 0;  // cylinder: its height; capsule: its axis segment; both along local z
  TriangleMesh mesh;
};

struct Obstacle {
  std::string name;
  Shape shape;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // in the cell frame
};

struct Gripper {
  double length = 0;        // flange to TCP, m
  double open_width = 0;    // m
  double closed_width = 0;  // m
  double release_width = 0;  // m; jaw opening after a put-down (CellFromProto fills the default)
  Eigen::Vector3d body_size = Eigen::Vector3d::Zero();
  Eigen::Vector3d finger_size = Eigen::Vector3d::Zero();
};

struct WorkpieceType {
  std::string name;
  Shape shape;
  Eigen::Isometry3d grasp_offset = Eigen::Isometry3d::Identity();  // in the TCP frame
};

// An allowed pair limited to segment kinds (v1::AllowedPair.during): e.g. the held piece and the
// tray during the grasp retreat. Used only within the contact zone of the rest pose (QueryWorld).
struct PhasedPair {
  std::string a, b;
  uint32_t kinds = 0;  // bit k set: allowed during v1::SegmentKind k
  int index = 0;       // its index in v1::CellModel.allowed_collisions (for error fields)
};

struct CellModel {
  std::string name;
  std::vector<Obstacle> obstacles;
  Gripper gripper;
  std::vector<WorkpieceType> workpiece_types;
  // Pairs that may touch in every segment (static pairs such as base/table).
  std::vector<std::pair<std::string, std::string>> allowed_collisions;
  std::vector<PhasedPair> phased_collisions;
  double safety_margin = 0.005;  // m
  double contact_zone = 0.005;   // m; see v1::CellModel.contact_zone
};

// A mesh replacing the primitive model of one robot link (from v1::RobotModel.link_meshes).
struct LinkMesh {
  int link = 0;  // 0 = base, 1..6 = the link after joint i
  TriangleMesh mesh;
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  // mesh frame in the link's DH frame
};

// One rigid body of a robot read from a URDF (v1::RobotLink): its collision shapes, fixed in link
// frame `frame` (kinematics::LinkFrames index 0 = root .. 6).
struct LinkShape {
  Shape shape;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // shape frame in the link frame
  SphereSet spheres;  // covering spheres in the shape frame (mesh shapes); empty = checked exactly
};
struct RobotLink {
  std::string name;
  int frame = 0;
  std::vector<LinkShape> shapes;
};

// Everything the robot message says about the robot's own collision geometry: either the URDF's
// links (revision 2), or optional STL meshes replacing some of the preset's capsules.
struct RobotGeometry {
  std::vector<RobotLink> links;
  std::vector<LinkMesh> link_meshes;
  // How a link mesh with covering spheres is checked (v1::RobotModel.collision_check): the spheres'
  // verdict alone, or a sphere touch confirmed on the exact mesh. Spheres are never fitted here:
  // they come pinned (cellplan-fit-spheres, the cell file's robot.spheres).
  enum class CollisionCheck { kSpheres, kExact };
  CollisionCheck check = CollisionCheck::kSpheres;
};

// Validates v1::RobotModel.links and .link_meshes (`field` names the RobotModel, e.g. "robot"):
// frames 0..6, unique non-empty names, shapes as ShapeFromProto, not both lists; covering spheres
// on mesh shapes only, finite, radius > 0, counts within common/limits/count_limits.h.
RobotGeometry RobotGeometryFromProto(const cellplan::v1::RobotModel& msg,
                                     const std::string& field = "robot");

// Validates and converts. Never opens a file: a mesh `path` is INVALID_ARGUMENT naming it (e.g.
// "cell.obstacles[2].shape.mesh.path"); meshes come as bytes. Errors are StatusError naming the field.
CellModel CellFromProto(const cellplan::v1::CellModel& msg, const std::string& field = "cell");

// Parses STL bytes (ASCII or binary). Throws StatusError(INVALID_ARGUMENT, field) if not a mesh.
TriangleMesh LoadStlBytes(const std::string& bytes, double scale, const std::string& field);
// Parses mesh bytes of any format assimp reads (`format_hint`: "stl", "dae", "obj", ...).
TriangleMesh LoadMeshBytes(const std::string& bytes, const std::string& format_hint, double scale,
                           const std::string& field);
// Binary STL bytes of a triangle mesh (how the cell loader puts DAE/OBJ meshes on the wire).
std::string ToBinaryStl(const TriangleMesh& mesh);

// Converts a Shape message (box/cylinder/sphere/mesh), validating sizes. `field` names the Shape.
Shape ShapeFromProto(const cellplan::v1::Shape& msg, const std::string& field);

// The robot's optional link meshes (v1::RobotModel.link_meshes), validated: link 0..6, each at most
// once. `field` names the RobotModel (e.g. "robot").
std::vector<LinkMesh> LinkMeshesFromProto(const cellplan::v1::RobotModel& msg,
                                          const std::string& field = "robot");

}  // namespace cellplan::collision
