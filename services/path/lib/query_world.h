#pragma once
// The world of one segment query (issue #15): the static cell, whose roadmaps stay cached and
// shared, plus what the segment carries: the workpieces lying in the cell (SegmentSpec.present),
// the finger state, and which phase-limited pairs may touch where (the contact zone).
//
// Contact rules. A phase-limited pair (AllowedPair.during) applies only within the contact zone
// of the segment's rest pose: at the start of a retreat (grasp_retreat: held piece on the tray),
// at the end of an approach (put_approach: on the fixture). Every other configuration of the
// segment is checked with the unconditional pairs only, so a carry move never drags the held piece
// through its support.
//
// A transfer allows no contact with anything, with one exception: when a pick's linear move is
// off (approach or retreat 0), the transfer itself starts or ends at the rest pose. An end where
// the held piece touches a support it may touch only at that rest pose (a grasp_retreat or
// put_retreat pair at the start, a grasp_approach or put_approach pair at the goal) is such a rest
// pose and gets that kind's pairs within kTransferRestZone of it (at least the contact zone): a
// free joint-space move does not leave its support straight up as a linear retreat does, and
// within a 5 mm zone it would still be within the safety margin of the support when it leaves the
// zone. With the linear moves on, a transfer's ends are the approach start and the retreat end,
// clear of every support, so this allows nothing.
#include <string>
#include <vector>

#include "cellplan/v1/path.pb.h"
#include "common/collision/collision_model.h"
#include "services/path/lib/planning_space.h"

namespace cellplan::path {

inline constexpr double kTransferRestZone = 0.03;  // m; see the header comment

class QueryWorld {
 public:
  // `field` names the spec ("segment", "segments[2]"); throws StatusError(INVALID_ARGUMENT) for a
  // bad `present` (PresentPiecesFromProto) or kind. `start`/`goal` are the spec's, already checked.
  QueryWorld(const collision::CollisionModel& model, const v1::SegmentSpec& spec,
             const Joints& start, const Joints& goal, const std::string& field);

  // Nothing beyond the static context: no pieces, no contact zone (the old behaviour, no overlay).
  bool Trivial() const { return pieces_.empty() && zones_.empty(); }
  // The whole world at q: static cell (with the zone's pairs), pieces, held piece. Thread-safe.
  StateCheck Check(const Joints& q) const;
  // The present pieces only (the roadmap's overlay: its edges already passed the static cell).
  StateCheck PiecesOnly(const Joints& q) const;
  // `base` (the context's static space) with Check / PiecesOnly as its checker.
  PlanningSpace Space(const PlanningSpace& base) const;
  PlanningSpace PiecesSpace(const PlanningSpace& base) const;

  const std::vector<collision::PresentPiece>& pieces() const { return pieces_; }
  // The phases (collision::PhaseBit) whose pairs apply at q: the zones q lies in.
  uint32_t PhasesAt(const Joints& q) const;

 private:
  struct Zone {
    int phase = -1;
    Eigen::Isometry3d rest;  // the held piece's frame at the rest pose
    double radius = 0;       // m
  };
  Eigen::Isometry3d HeldPose(const Joints& q) const;

  const collision::CollisionModel& model_;
  std::string holding_;
  int held_type_ = -1;
  double held_radius_ = 0;  // the held shape's farthest point from its frame origin
  std::vector<collision::PresentPiece> pieces_;
  collision::PieceIndex index_;  // pieces_' broad phase, built once per query
  std::vector<Zone> zones_;
};

// For advice only (LocateConfigs, EstimateMoves), whose configurations holding a piece are grasps
// and put-downs, i.e. rest poses: `base` with the held piece allowed to touch its supports (the
// grasp_retreat and put_approach pairs) anywhere. Labels and estimates steer the choice of moves;
// every planned segment is still checked with its QueryWorld.
PlanningSpace RestPoseAdviceSpace(const collision::CollisionModel& model, const PlanningSpace& base,
                                  const std::string& holding);

}  // namespace cellplan::path
