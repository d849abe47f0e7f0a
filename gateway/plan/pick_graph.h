#pragma once
// The pick graph: its nodes are the start, the end and every IK candidate (a grasp or a put-down
// configuration of one workpiece); a move is an arc between two of them. Nodes and arcs are typed
// values with hashes, so sets and maps of them need no string keys.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cellplan/v1/gateway.pb.h"
#include "cellplan/v1/ik.pb.h"
#include "cellplan/v1/sequencing.pb.h"

namespace cellplan::gateway::plan {

using NodeKind = cellplan::v1::SeqNode::Kind;

struct NodeId {
  NodeKind kind = cellplan::v1::SeqNode::START;
  int workpiece = -1;      // index into the task's workpieces; -1 for the start and the end
  uint32_t candidate = 0;  // index into that workpiece's grasp or put-down candidates

  static NodeId Start() { return {}; }
  static NodeId End() { return {cellplan::v1::SeqNode::END, -1, 0}; }
  static NodeId Grasp(int wp, uint32_t c) { return {cellplan::v1::SeqNode::GRASP, wp, c}; }
  static NodeId Putaway(int wp, uint32_t c) { return {cellplan::v1::SeqNode::PUTAWAY, wp, c}; }
  bool IsCandidate() const { return workpiece >= 0; }
  bool operator==(const NodeId& o) const {
    return kind == o.kind && workpiece == o.workpiece && (workpiece < 0 || candidate == o.candidate);
  }
};

struct Arc {
  NodeId from, to;
  bool operator==(const Arc& o) const { return from == o.from && to == o.to; }
};

struct NodeIdHash {
  size_t operator()(const NodeId& n) const {
    const uint64_t c = n.workpiece < 0 ? 0 : n.candidate;
    const uint64_t v = (static_cast<uint64_t>(n.kind) << 56) ^
                       (static_cast<uint64_t>(static_cast<uint32_t>(n.workpiece)) << 24) ^ c;
    return std::hash<uint64_t>()(v);
  }
};
struct ArcHash {
  size_t operator()(const Arc& a) const {
    const size_t h = NodeIdHash()(a.from);
    return h ^ (NodeIdHash()(a.to) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2));
  }
};

// The task and its IK answers, seen as a graph. Immutable once built: any thread may read it.
class PickGraph {
 public:
  // `types[i]`: the type workpiece i is held as (the cell's first type when the task names none).
  PickGraph(const cellplan::v1::Task& task, std::vector<std::string> types,
            std::vector<cellplan::v1::WorkpieceSolution> solutions);

  const cellplan::v1::Task& task() const { return task_; }
  int workpieces() const { return static_cast<int>(solutions_.size()); }
  const std::string& Id(int wp) const { return task_.workpieces(wp).id(); }
  const std::string& Type(int wp) const { return types_[wp]; }
  const cellplan::v1::WorkpieceSolution& Solution(int wp) const { return solutions_[wp]; }
  // Candidates of one workpiece's grasp (kind GRASP) or put-down (PUTAWAY) stage.
  uint32_t Candidates(NodeKind kind, int wp) const;
  const cellplan::v1::IkCandidate& Candidate(const NodeId& n) const;

  const cellplan::v1::JointConfig& Config(const NodeId& n) const;
  // Where a free move arrives at n (its approach start) and leaves it from (its retreat end):
  // the candidate's approach_config / retreat_config, or Config(n) when that move is off.
  const cellplan::v1::JointConfig& Entry(const NodeId& n) const;
  const cellplan::v1::JointConfig& Exit(const NodeId& n) const;
  // "start", "end", "grasp:ID", "putaway:ID": the names segments carry on the wire.
  std::string Label(const NodeId& n) const;
  // The type held on the move from -> to: the workpiece's on a carry move, else "".
  std::string CarriedType(const NodeId& from, const NodeId& to) const;

 private:
  const cellplan::v1::Task& task_;
  std::vector<std::string> types_;
  std::vector<cellplan::v1::WorkpieceSolution> solutions_;
};

}  // namespace cellplan::gateway::plan
