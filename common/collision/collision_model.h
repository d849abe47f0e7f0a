#pragma once
// Collision checking of the arm, its gripper and what it holds against itself and the cell (FCL).
//
// Bodies: for a URDF robot, its links by their URDF names (one body per <collision>, "link#k" when a
// link has several), meshes and primitives as given; for a preset, the links "base", "shoulder",
// "upper_arm", "forearm", "wrist1", "wrist2", "wrist3" (capsules along the DH offsets, radii
// RobotModel::link_radius; or an STL mesh per link); the
// gripper "gripper.body" (palm box on the flange) and "gripper.finger_left"/"_right" (boxes whose
// tips end at the TCP, closing along the tool y axis: open_width apart when empty-handed,
// closed_width when holding); the held piece "held:<type>" at TCP * grasp_offset; the obstacles by
// their names. Allowed pairs match a body by its name or a group prefix ("gripper" matches
// "gripper.finger_left", "held" matches "held:box").
// Margin: two bodies closer than cell.safety_margin collide. Primitives are inflated by half the
// margin each (by the whole margin against a mesh); mesh-mesh pairs use FCL distance.
// A URDF link mesh with covering spheres (RobotGeometry, pinned on the wire) is checked by its
// spheres grown by the margin (sphere_checker.h), then by the hulls of its convex parts against a
// box or a link (convex_parts.h; hulls apart is final). kSpheres: against the cell, the spheres' and
// hulls' verdict (free when spheres, hulls or bounding boxes are apart); two robot bodies: a touch of
// both is confirmed on the exact pair (each side's spheres against the other's mesh, then the meshes;
// two paddings make near links' spheres overlap where the meshes do not). kExact: all exactly.
// Both are conservative against the exact meshes. A mesh without spheres is checked exactly.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/collision/cell_model.h"
#include "common/collision/piece_index.h"
#include "common/collision/present_piece.h"
#include "common/kinematics/robot_model.h"

namespace cellplan::collision {

struct CollisionResult {
  bool in_collision = false;
  bool self_collision = false;  // both bodies belong to the robot (links, gripper, held piece)
  std::string body_a;           // e.g. "forearm", "gripper.finger_left", "held:box", "post"
  std::string body_b;
};

// One moving body as Check models it (for viewers and diagnostics).
struct RobotBody {
  std::string name;  // "base" .. "wrist3", "gripper.body", "gripper.finger_left", "held:<type>"
  int frame = 0;     // index into kinematics::LinkFrames: 0 base .. 6 flange, 7 TCP
  Shape shape;       // uninflated
  Eigen::Isometry3d local_open = Eigen::Isometry3d::Identity();    // in the frame; gripper open
  Eigen::Isometry3d local_closed = Eigen::Isometry3d::Identity();  // gripper closed (holding)
};

// v1::SegmentKind values (transfer .. put_retreat), and the sets of them (bit k = kind k).
inline constexpr int kSegmentKinds = 5;
inline constexpr uint32_t kPhaseMasks = 1u << kSegmentKinds;
inline constexpr uint32_t PhaseBit(int kind) { return 1u << kind; }

// What one check adds to the static cell (services/path QueryWorld builds it per segment).
struct CheckOptions {
  std::string holding;    // as in Check(q, holding)
  bool released = false;  // empty-handed with the fingers at gripper.release_width, not open_width
  // The v1::SegmentKinds (PhaseBit) whose phase-limited pairs (CellModel.phased_collisions) may
  // touch now; 0: none, only the unconditional pairs. The caller decides when (the contact zone).
  uint32_t allow_phases = 0;
  const std::vector<PresentPiece>* pieces = nullptr;  // obstacles besides the cell; not owned
  // Optional broad phase over `pieces` (IndexPieces(*pieces)), with cheap exact rejections
  // before the narrow phase (a primitive body's bounding sphere, a link's covering spheres against
  // each piece's box: PieceIndex::SpheresNear); not owned. The same answer without it (the reference loop: one box
  // test per piece and body).
  const PieceIndex* piece_index = nullptr;
  bool skip_cell = false;  // the pieces only: the cell and self pairs were checked already
};

class CollisionModel {
 public:
  // Throws StatusError(INVALID_ARGUMENT) on bad geometry.
  CollisionModel(const kinematics::RobotModel& robot, const CellModel& cell);
  // With STL meshes replacing the primitive model of some links (see LinkMeshesFromProto).
  CollisionModel(const kinematics::RobotModel& robot, const CellModel& cell,
                 const std::vector<LinkMesh>& link_meshes);
  // The general form: the URDF's links (then no capsules), or link meshes over the capsules.
  CollisionModel(const kinematics::RobotModel& robot, const CellModel& cell,
                 const RobotGeometry& geometry);
  ~CollisionModel();
  CollisionModel(const CollisionModel&) = delete;
  CollisionModel& operator=(const CollisionModel&) = delete;

  // `holding`: empty = gripper open, nothing held; otherwise a workpiece type name, attached at the
  // TCP with the gripper closed. Throws StatusError(INVALID_ARGUMENT, "holding") for an unknown type.
  // Safe to call concurrently from several threads.
  CollisionResult Check(const kinematics::Joints& q, const std::string& holding = "") const;
  // The general form (issue #15): present workpieces, released fingers, phase-limited pairs.
  // Safe to call concurrently. A piece's type must index cell().workpiece_types.
  CollisionResult Check(const kinematics::Joints& q, const CheckOptions& options) const;
  bool IsFree(const kinematics::Joints& q, const std::string& holding = "") const {
    return !Check(q, holding).in_collision;
  }
  // Whether a check holding `holding` tests the same pairs with the phase-limited pairs of the kinds
  // in mask `a` allowed as with those of mask `b` (CheckOptions.allow_phases): then its answer at
  // any configuration is the same under both (e.g. the open gripper, which no held-piece pair
  // concerns). Throws like Check for an unknown type or mask.
  bool SamePairs(const std::string& holding, uint32_t a, uint32_t b) const;
  // The broad phase over `pieces` for CheckOptions.piece_index (their boxes at their poses).
  PieceIndex IndexPieces(const std::vector<PresentPiece>& pieces) const;
  // The batched form (e.g. every interpolated state of an edge): the index of the first colliding
  // configuration, its result in *hit (when not null); -1 when all are free. Stops at the first hit.
  int FirstCollision(std::span<const kinematics::Joints> qs, const std::string& holding = "",
                     CollisionResult* hit = nullptr) const;

  const kinematics::RobotModel& robot() const;
  const CellModel& cell() const;
  std::vector<std::string> BodyNames() const;
  // The arm links, gripper parts and held pieces (one per workpiece type), in that order.
  std::vector<RobotBody> RobotBodies() const;
  // The robot-robot pairs Check tests in a context (after adjacency, allowed pairs and pairs that
  // touch in every configuration were removed); for tests and diagnostics.
  std::vector<std::pair<std::string, std::string>> CheckedSelfPairs(
      const std::string& holding = "") const;

  // For reports (padding of today's capsule model): each arm link's primitive in the cell frame at
  // q. Capsules: radius and half length along local z; cylinders likewise. Mesh links are skipped.
  struct ArmPrimitive {
    std::string name;
    bool capsule = true;  // false: a cylinder
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    double radius = 0, half_length = 0;
  };
  std::vector<ArmPrimitive> ArmPrimitives(const kinematics::Joints& q) const;

  // Every pair of the robot's link bodies (adjacent and allowed ones included) and, at `q`, whether
  // each is closer than the margin: for ComputeDisabledPairs.
  struct LinkPair {
    std::string a, b;
    bool adjacent = false;
  };
  std::vector<LinkPair> LinkPairs() const;
  void LinkPairsInContact(const kinematics::Joints& q, std::vector<char>* contact) const;

  // Every pair Check tests in a context and its verdict at `q`, without Check's early exit: for
  // accuracy reports comparing two models pair by pair (tests/bench/collision/sphere_accuracy).
  struct PairVerdict {
    std::string a, b;
    bool self = false;
    bool in_collision = false;
  };
  std::vector<PairVerdict> CheckEveryPair(const kinematics::Joints& q,
                                          const std::string& holding = "") const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A robot-robot pair the self-collision check may skip, and why: "adjacent" (parent and child link
// frames, or one frame), "default" (in contact at the zero configuration, the URDF's default pose),
// "never" (apart in every sampled configuration) or "always" (in contact in at least 95 % of them,
// MoveIt's default threshold), as MoveIt's setup assistant decides them. "default" matters for a coarse model (covering spheres): a pair
// whose spheres overlap at rest (the UR5 base and upper-arm housing pass closer than two paddings) cannot be
// decided by them, and the self-collision file says so instead of failing every configuration.
struct DisabledPair {
  std::string a, b;
  std::string reason;
};

// Samples `samples` configurations uniformly in the joint limits (clipped to +-pi; fixed seed) and
// classifies every pair of the robot's own bodies (its links; not the cell's gripper block, not
// held pieces) at the model's margin. Deterministic. Written to a file the cell pins
// (robot.self_collision), never recomputed by a service.
std::vector<DisabledPair> ComputeDisabledPairs(const CollisionModel& model, int samples,
                                               uint64_t seed);

// The one constructor of the collision model from the wire, used by every service (IK and path
// check the same robot): RobotFromProto, CellFromProto, RobotGeometryFromProto, then the model.
// StatusError(INVALID_ARGUMENT) names the field ("robot...", "cell...").
std::unique_ptr<CollisionModel> CollisionModelFromProto(const cellplan::v1::RobotModel& robot,
                                                        const cellplan::v1::CellModel& cell);

}  // namespace cellplan::collision
