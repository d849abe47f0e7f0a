#pragma once
// Where every workpiece lies at one moment of a plan (issue #15), and so which of them are
// obstacles for a move: the path service gets them per segment (SegmentSpec.present).
//
// For a move (a transfer into node `to` and that node's linear moves), the present workpieces are
//   - the pieces still on the tray, except the one being grasped from its grasp_approach on (the
//     open fingers close around it; with the approach off, already during the transfer into it);
//   - the pieces already put down, at their put-down poses, and the ones put back at their grasp;
//     the piece being put down from its put_retreat on (the fingers open beside it);
//   - not the held piece: the path service attaches it to the gripper.
// The simplest correct rule: a placed piece is an obstacle for every later move.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "cellplan/v1/path.pb.h"
#include "cellplan/v1/types.pb.h"
#include "gateway/plan/linear_moves.h"
#include "gateway/plan/pick_graph.h"

namespace cellplan::gateway::plan {

// A value: copy it to look ahead along an order. Not thread-safe to mutate; const use is.
class WorldState {
 public:
  // Every workpiece on the tray, at its first grasp pose times its type's grasp offset.
  WorldState(const PickGraph& graph, const cellplan::v1::CellModel& cell);

  // The state after `move`: a move to a grasp takes that piece into the gripper, a move to a
  // put-down places the held one there. Other moves change nothing.
  void Apply(const Arc& move);
  // The held piece goes back to the pose it was grasped from (TrajectoryStream::PutBack).
  void PutBack();

  // The present workpieces during the segment of `move` of `kind` (the transfer or one of the
  // linear moves of move.to), the move starting in this state (see the header comment).
  std::vector<cellplan::v1::PresentWorkpiece> PresentDuring(const Arc& move,
                                                             cellplan::v1::SegmentKind kind) const;
  // Identifies the state: equal keys, equal worlds (the dispatcher's cache key).
  const std::string& Key() const { return key_; }
  int held() const { return held_; }

 private:
  enum class Where : char { kTray = 't', kHeld = 'h', kPlaced = 'p', kPutBack = 'b' };
  struct Piece {
    Where where = Where::kTray;
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();  // where it rests (not while held)
    uint32_t candidate = 0;  // the grasp (held, put back) or put-down (placed) candidate
  };
  // The workpiece frame at the TCP pose of candidate `n`.
  Eigen::Matrix4d PieceAt(const NodeId& n) const;
  void UpdateKey();

  const PickGraph* graph_;
  std::vector<Eigen::Matrix4d> offset_;  // per workpiece: its type's grasp offset
  std::vector<Piece> pieces_;
  int held_ = -1;
  std::string key_;
};

}  // namespace cellplan::gateway::plan
