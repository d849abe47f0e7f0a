#include "gateway/plan/world_state.h"

#include <algorithm>
#include <cmath>

#include "gateway/plan/tray_blockers.h"
#include "gateway/pose_math.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;

WorldState::WorldState(const PickGraph& graph, const pb::CellModel& cell) : graph_(&graph) {
  const pb::Task& task = graph.task();
  offset_.assign(graph.workpieces(), Eigen::Matrix4d::Identity());
  pieces_.resize(graph.workpieces());
  for (int i = 0; i < graph.workpieces(); ++i) {
    offset_[i] = TypeGraspOffset(cell, graph.Type(i));
    const auto& w = task.workpieces(i);
    if (w.grasp_poses_size() > 0) pieces_[i].pose = posemath::FromProto(w.grasp_poses(0)) * offset_[i];
  }
  UpdateKey();
}

Eigen::Matrix4d WorldState::PieceAt(const NodeId& n) const {
  const auto& w = graph_->task().workpieces(n.workpiece);
  const auto& poses = n.kind == pb::SeqNode::GRASP ? w.grasp_poses() : w.putaway_poses();
  const pb::IkCandidate& c = graph_->Candidate(n);
  const uint32_t sym = std::max<uint32_t>(1, w.symmetry());
  const int idx = std::min<int>(c.pose_index(), poses.size() - 1);
  return posemath::FromProto(poses[idx]) *
         posemath::RotZ(2 * M_PI * (c.symmetry_step() % sym) / sym) * offset_[n.workpiece];
}

void WorldState::Apply(const Arc& move) {
  const NodeId& to = move.to;
  if (to.kind == pb::SeqNode::GRASP) {
    Piece& p = pieces_[to.workpiece];
    p.where = Where::kHeld;
    p.candidate = to.candidate;
    held_ = to.workpiece;
  } else if (to.kind == pb::SeqNode::PUTAWAY) {
    Piece& p = pieces_[to.workpiece];
    p.where = Where::kPlaced;
    p.candidate = to.candidate;
    p.pose = PieceAt(to);
    if (held_ == to.workpiece) held_ = -1;
  }
  UpdateKey();
}

void WorldState::PutBack() {
  if (held_ < 0) return;
  Piece& p = pieces_[held_];
  p.where = Where::kPutBack;
  p.pose = PieceAt(NodeId::Grasp(held_, p.candidate));
  held_ = -1;
  UpdateKey();
}

std::vector<pb::PresentWorkpiece> WorldState::PresentDuring(const Arc& move,
                                                            pb::SegmentKind kind) const {
  std::vector<pb::PresentWorkpiece> out;
  const auto add = [&](int i, const Eigen::Matrix4d& pose) {
    pb::PresentWorkpiece w;
    w.set_id(graph_->Id(i));
    w.set_type(graph_->Type(i));
    posemath::ToProto(pose, w.mutable_pose());
    out.push_back(std::move(w));
  };
  const NodeId& to = move.to;
  int leaving = -1;  // the piece being grasped: not an obstacle from its approach on
  if (to.kind == pb::SeqNode::GRASP) {
    const std::vector<pb::SegmentKind> kinds = LinearKinds(*graph_, to);
    const bool approach =
        std::find(kinds.begin(), kinds.end(), pb::SEGMENT_KIND_GRASP_APPROACH) != kinds.end();
    if (kind != pb::SEGMENT_KIND_TRANSFER || !approach) leaving = to.workpiece;
  }
  for (int i = 0; i < static_cast<int>(pieces_.size()); ++i) {
    const Piece& p = pieces_[i];
    if (p.where == Where::kHeld || i == leaving) continue;
    add(i, p.pose);
  }
  // Released: the piece just put down lies beside the opening fingers.
  if (to.kind == pb::SeqNode::PUTAWAY && kind == pb::SEGMENT_KIND_PUT_RETREAT) add(to.workpiece, PieceAt(to));
  return out;
}

void WorldState::UpdateKey() {
  key_.clear();
  for (const Piece& p : pieces_) {
    key_ += static_cast<char>(p.where);
    if (p.where != Where::kTray) key_ += std::to_string(p.candidate) + ",";
  }
}

}  // namespace cellplan::gateway::plan
