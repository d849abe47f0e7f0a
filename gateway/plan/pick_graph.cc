#include "gateway/plan/pick_graph.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;

PickGraph::PickGraph(const pb::Task& task, std::vector<std::string> types,
                     std::vector<pb::WorkpieceSolution> solutions)
    : task_(task), types_(std::move(types)), solutions_(std::move(solutions)) {}

uint32_t PickGraph::Candidates(NodeKind kind, int wp) const {
  const auto& s = solutions_[wp];
  return static_cast<uint32_t>(kind == pb::SeqNode::GRASP ? s.grasp_size() : s.putaway_size());
}

const pb::IkCandidate& PickGraph::Candidate(const NodeId& n) const {
  const auto& s = solutions_[n.workpiece];
  return n.kind == pb::SeqNode::GRASP ? s.grasp(static_cast<int>(n.candidate))
                                      : s.putaway(static_cast<int>(n.candidate));
}

const pb::JointConfig& PickGraph::Config(const NodeId& n) const {
  switch (n.kind) {
    case pb::SeqNode::START: return task_.start();
    case pb::SeqNode::END: return task_.end();
    default: return Candidate(n).config();
  }
}

const pb::JointConfig& PickGraph::Entry(const NodeId& n) const {
  if (!n.IsCandidate() || !Candidate(n).has_approach_config()) return Config(n);
  return Candidate(n).approach_config();
}

const pb::JointConfig& PickGraph::Exit(const NodeId& n) const {
  if (!n.IsCandidate() || !Candidate(n).has_retreat_config()) return Config(n);
  return Candidate(n).retreat_config();
}

std::string PickGraph::Label(const NodeId& n) const {
  switch (n.kind) {
    case pb::SeqNode::START: return "start";
    case pb::SeqNode::END: return "end";
    case pb::SeqNode::GRASP: return "grasp:" + Id(n.workpiece);
    default: return "putaway:" + Id(n.workpiece);
  }
}

std::string PickGraph::CarriedType(const NodeId&, const NodeId& to) const {
  return to.kind == pb::SeqNode::PUTAWAY ? types_[to.workpiece] : std::string();
}

}  // namespace cellplan::gateway::plan
