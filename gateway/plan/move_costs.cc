#include "gateway/plan/move_costs.h"

#include <algorithm>
#include <map>
#include <string>

#include "common/motion/motion_time.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;

namespace {

kinematics::Joints ToJoints(const pb::JointConfig& c) {
  kinematics::Joints q{};
  for (int j = 0; j < kinematics::kDof && j < c.q_size(); ++j) q[j] = c.q(j);
  return q;
}

// One EstimateMoves call: the moves of one collision context over their distinct configurations.
// A move is the transfer the dispatcher plans: from the retreat end of `from` (PickGraph::Exit) to
// the approach start of `to` (Entry), not between the rest poses, which the linear moves join.
struct ContextCall {
  pb::EstimateMovesRequest request;
  std::vector<Arc> moves;  // request.moves(k) is moves[k]
  // By the graph's config (Exit / Entry return the candidate's own messages, or Config(n) when
  // the linear move is off): each configuration once.
  std::unordered_map<const pb::JointConfig*, uint32_t> index;

  uint32_t IndexOf(const pb::JointConfig& q) {
    const auto [it, added] = index.emplace(&q, static_cast<uint32_t>(index.size()));
    if (added) *request.add_configs() = q;
    return it->second;
  }
};

}  // namespace

Status MoveCosts::Estimate(const PlanContext& ctx, const PickGraph& graph,
                           const std::vector<Arc>& moves, Clock::time_point deadline,
                           EstimateReport* report) {
  const Clock::time_point t0 = Clock::now();
  *report = {};
  // By held type ("" = empty-handed), in chunks called in the order of their first move: a
  // deadline between two calls keeps what the calls before it answered, and the caller's first
  // moves (the most useful) go first.
  std::vector<std::pair<std::string, ContextCall>> chunks;
  std::map<std::string, size_t> open;  // the chunk each context fills
  std::unordered_set<Arc, ArcHash> sent;
  for (const Arc& a : moves) {
    if (a.from == a.to || asked_.count(a) || !sent.insert(a).second) continue;
    const std::string holding = graph.CarriedType(a.from, a.to);
    auto it = open.find(holding);
    if (it == open.end() || chunks[it->second].second.moves.size() >= kEstimateChunk) {
      chunks.emplace_back(holding, ContextCall{});
      it = open.insert_or_assign(holding, chunks.size() - 1).first;
    }
    ContextCall& c = chunks[it->second].second;
    pb::MoveIndexPair* m = c.request.add_moves();
    m->set_from(c.IndexOf(graph.Exit(a.from)));
    m->set_to(c.IndexOf(graph.Entry(a.to)));
    c.moves.push_back(a);
  }
  Status status = Status::Ok();
  for (auto& [holding, c] : chunks) {
    *c.request.mutable_robot() = ctx.request.robot();
    *c.request.mutable_cell() = ctx.request.cell();
    c.request.set_holding(holding);
    report->asked += c.moves.size();
    pb::EstimateMovesResponse response;
    status = ctx.backends.EstimateMoves(c.request, &response, std::min(deadline, ctx.deadline));
    if (!status.ok()) break;
    if (response.estimates_size() != static_cast<int>(c.moves.size())) {
      status = {StatusCode::kInternal,
                "EstimateMoves answered " + std::to_string(response.estimates_size()) +
                    " estimates for " + std::to_string(c.moves.size()) + " moves",
                ""};
      break;
    }
    for (size_t k = 0; k < c.moves.size(); ++k) {
      const pb::MoveTimeEstimate& e = response.estimates(static_cast<int>(k));
      switch (e.source()) {
        case pb::ESTIMATE_STRAIGHT:
        case pb::ESTIMATE_ROADMAP:
          estimates_[c.moves[k]] = e.time_s();
          asked_.insert(c.moves[k]);
          ++report->estimated;
          break;
        case pb::ESTIMATE_NO_PATH:
          // Not a verdict: the coarse roadmap may miss a path the planner finds. The connectivity
          // advisor and the planner judge such moves; the sequencer keeps the straight cost.
          asked_.insert(c.moves[k]);
          ++report->no_path;
          break;
        default:  // ESTIMATE_UNKNOWN: the roadmap is being built; ask again later
          report->roadmap_unknown = true;
          break;
      }
    }
  }
  report->ms = MsBetween(t0, Clock::now());
  return status;
}

const double* MoveCosts::Find(const Arc& move) const {
  const auto it = estimates_.find(move);
  return it == estimates_.end() ? nullptr : &it->second;
}

std::vector<std::pair<Arc, double>> MoveCosts::With(
    const std::vector<std::pair<Arc, double>>& planned) const {
  std::vector<std::pair<Arc, double>> out = planned;
  std::unordered_set<Arc, ArcHash> known;
  for (const auto& [a, t] : planned) known.insert(a);
  const size_t first_estimate = out.size();
  for (const auto& [a, t] : estimates_)
    if (!known.count(a)) out.emplace_back(a, t);
  // A fixed order, so the same knowledge gives the same request (the sequencer is seeded).
  const auto key = [](const Arc& a) {
    return std::make_tuple(a.from.kind, a.from.workpiece, a.from.IsCandidate() ? a.from.candidate : 0,
                           a.to.kind, a.to.workpiece, a.to.IsCandidate() ? a.to.candidate : 0);
  };
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first_estimate), out.end(),
            [&](const auto& x, const auto& y) { return key(x.first) < key(y.first); });
  return out;
}

KeptCandidates KeepCandidates(const PickGraph& graph, const std::vector<NodeId>& path,
                              const std::vector<int>& remaining, const NodeSet& excluded,
                              int extra) {
  KeptCandidates kept;
  const auto add = [](std::vector<uint32_t>* list, uint32_t c) {
    if (std::find(list->begin(), list->end(), c) == list->end()) list->push_back(c);
  };
  for (int wp : remaining) {
    kept.grasp[wp];
    kept.putaway[wp];
  }
  for (const NodeId& n : path) {
    if (!n.IsCandidate() || !kept.grasp.count(n.workpiece)) continue;
    add(n.kind == pb::SeqNode::GRASP ? &kept.grasp[n.workpiece] : &kept.putaway[n.workpiece],
        n.candidate);
  }
  for (int wp : remaining) {
    for (const NodeKind kind : {pb::SeqNode::GRASP, pb::SeqNode::PUTAWAY}) {
      std::vector<uint32_t>& list = kind == pb::SeqNode::GRASP ? kept.grasp[wp] : kept.putaway[wp];
      int added = 0;
      for (uint32_t c = 0; c < graph.Candidates(kind, wp) && added < extra; ++c) {
        const NodeId n{kind, wp, c};
        if (excluded.count(n) || std::find(list.begin(), list.end(), c) != list.end()) continue;
        list.push_back(c);
        ++added;
      }
    }
  }
  return kept;
}

std::vector<Arc> KeptMoves(const NodeId& at, const std::vector<int>& remaining,
                           const KeptCandidates& kept) {
  std::vector<Arc> out;
  const auto grasps = [&](int wp) -> const std::vector<uint32_t>& { return kept.grasp.at(wp); };
  const auto puts = [&](int wp) -> const std::vector<uint32_t>& { return kept.putaway.at(wp); };
  for (int j : remaining)
    for (uint32_t g : grasps(j)) out.push_back({at, NodeId::Grasp(j, g)});
  for (int i : remaining) {
    for (uint32_t p : puts(i)) {
      const NodeId from = NodeId::Putaway(i, p);
      for (uint32_t g : grasps(i)) out.push_back({NodeId::Grasp(i, g), from});
      for (int j : remaining) {
        if (j == i) continue;
        for (uint32_t g : grasps(j)) out.push_back({from, NodeId::Grasp(j, g)});
      }
      out.push_back({from, NodeId::End()});
    }
  }
  return out;
}

NodeSet LeftOut(const PickGraph& graph, const std::vector<int>& remaining,
                const KeptCandidates& kept) {
  NodeSet out;
  for (int wp : remaining) {
    for (const NodeKind kind : {pb::SeqNode::GRASP, pb::SeqNode::PUTAWAY}) {
      const std::vector<uint32_t>& list =
          kind == pb::SeqNode::GRASP ? kept.grasp.at(wp) : kept.putaway.at(wp);
      for (uint32_t c = 0; c < graph.Candidates(kind, wp); ++c)
        if (std::find(list.begin(), list.end(), c) == list.end()) out.insert(NodeId{kind, wp, c});
    }
  }
  return out;
}

namespace {
double Straight(const PickGraph& graph, const PlanInput& input, const Arc& a) {
  return motion::MoveTime(ToJoints(graph.Exit(a.from)), ToJoints(graph.Entry(a.to)),
                          input.robot.v_max, input.robot.a_max);
}
}  // namespace

std::vector<std::pair<Arc, double>> ScaledStraight(const PickGraph& graph, const PlanInput& input,
                                                   const std::vector<Arc>& moves,
                                                   const std::unordered_map<Arc, double, ArcHash>& known) {
  double sum_known[2] = {0, 0}, sum_straight[2] = {0, 0};  // [carry]
  std::vector<std::pair<Arc, double>> out;
  std::unordered_set<Arc, ArcHash> seen;
  for (const Arc& a : moves) {
    if (a.from == a.to || !seen.insert(a).second) continue;
    const int carry = a.to.kind == pb::SeqNode::PUTAWAY ? 1 : 0;
    const double straight = Straight(graph, input, a);
    const auto it = known.find(a);
    if (it != known.end()) {
      sum_known[carry] += it->second;
      sum_straight[carry] += straight;
    } else {
      out.emplace_back(a, straight);
    }
  }
  for (auto& [a, t] : out) {
    const int carry = a.to.kind == pb::SeqNode::PUTAWAY ? 1 : 0;
    if (sum_straight[carry] > 0) t *= std::max(1.0, sum_known[carry] / sum_straight[carry]);
  }
  return out;
}

double PathMotionTime(const PickGraph& graph, const PlanInput& input,
                      const std::vector<NodeId>& path,
                      const std::unordered_map<Arc, double, ArcHash>& costs) {
  double t = 0;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    const Arc a{path[k], path[k + 1]};
    if (a.from == a.to) continue;
    const auto it = costs.find(a);
    t += it != costs.end() ? it->second : Straight(graph, input, a);
  }
  return t;
}

}  // namespace cellplan::gateway::plan
