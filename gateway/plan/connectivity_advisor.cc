#include "gateway/plan/connectivity_advisor.h"

#include <algorithm>
#include <condition_variable>
#include <memory>
#include <mutex>

#include "common/concurrency/task_pool.h"

namespace cellplan::gateway::plan {

namespace pb = cellplan::v1;

void ConnectivityAdvisor::DropRules() {
  rules_ = Rules();
  off_ = true;
}

uint32_t ConnectivityAdvisor::ComponentOf(const NodeId& node, const std::string& holding) const {
  const auto it = located_.find(Placement{node, holding});
  return it == located_.end() ? 0 : it->second;
}

// Asks the path service where the configurations join its roadmaps, each placement once per
// plan. A failed call or an incomplete roadmap leaves them unknown.
void ConnectivityAdvisor::Locate(const PlanContext& ctx, const PickGraph& graph,
                                 const std::vector<Placement>& wanted) {
  std::map<std::string, std::vector<NodeId>> by_holding;
  for (const Placement& p : wanted)
    if (located_.emplace(p, 0).second) by_holding[p.holding].push_back(p.node);
  // One LocateConfigs call; its job writes only `status` and `response`, read once all are done.
  struct Call {
    std::string holding;
    std::vector<NodeId> nodes;
    pb::LocateConfigsResponse response;
    Status status;
  };
  std::vector<std::unique_ptr<Call>> calls;
  const size_t parts = static_cast<size_t>(std::max(1, ctx.options.locate_parallel_calls));
  for (auto& [h, nodes] : by_holding) {
    const size_t per = (nodes.size() + parts - 1) / parts;
    for (size_t b = 0; b < nodes.size(); b += per) {
      auto c = std::make_unique<Call>();
      c->holding = h;
      c->nodes.assign(nodes.begin() + b, nodes.begin() + std::min(nodes.size(), b + per));
      calls.push_back(std::move(c));
    }
  }
  if (calls.empty()) return;
  std::mutex mu;
  std::condition_variable cv;
  size_t left = calls.size();
  {
    concurrency::TaskPool pool(static_cast<int>(calls.size()));
    for (auto& c : calls) {
      pool.Submit([&, call = c.get()] {
        pb::LocateConfigsRequest request;
        ctx.scene.Fill(&request);
        request.set_holding(call->holding);
        for (const NodeId& n : call->nodes) *request.add_configs() = graph.Config(n);
        call->status = ctx.backends.LocateConfigs(request, &call->response, ctx.deadline);
        std::lock_guard<std::mutex> lock(mu);
        --left;
        cv.notify_all();
      });
    }
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return left == 0; });
  }
  for (const auto& c : calls) {
    if (!c->status.ok() || c->response.locations_size() != static_cast<int>(c->nodes.size()) ||
        !c->response.roadmap_complete())
      continue;
    // Labels of differently built roadmaps (replicas with other options) are not comparable:
    // the first complete answer of a context fixes which roadmap this plan's labels come from.
    const auto fp = roadmap_of_.emplace(c->holding, c->response.roadmap_fingerprint()).first;
    if (fp->second != c->response.roadmap_fingerprint()) continue;
    for (size_t k = 0; k < c->nodes.size(); ++k) {
      const auto& loc = c->response.locations(static_cast<int>(k));
      if (loc.status() == pb::LOCATION_LOCATED &&
          loc.component_size() >= ctx.options.min_component_nodes)
        located_[Placement{c->nodes[k], c->holding}] = loc.component();
    }
  }
}

// Leaves a candidate out of later orders, unless it is the last of its workpiece's stage.
bool ConnectivityAdvisor::Exclude(const PickGraph& graph, const NodeId& n) {
  if (!n.IsCandidate()) return false;
  int usable = 0;
  for (uint32_t c = 0; c < graph.Candidates(n.kind, n.workpiece); ++c)
    usable += rules_.excluded.count(NodeId{n.kind, n.workpiece, c}) ? 0 : 1;
  if (usable <= 1) return false;
  return rules_.excluded.insert(n).second;
}

Advice ConnectivityAdvisor::Check(const PlanContext& ctx, const PickGraph& graph,
                                  const std::vector<NodeId>& path, const std::optional<NodeId>& pin,
                                  const std::vector<Arc>& verdicts,
                                  const std::function<bool(const Arc&)>& covered) {
  Advice advice;
  std::vector<Placement> wanted{{NodeId::Start(), ""}};
  std::vector<size_t> moves;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    if (path[k] == path[k + 1] || covered(Arc{path[k], path[k + 1]})) continue;
    moves.push_back(k);
  }
  for (size_t k : moves) {
    const std::string h = graph.CarriedType(path[k], path[k + 1]);
    wanted.push_back({path[k], h});
    wanted.push_back({path[k + 1], h});
  }
  Locate(ctx, graph, wanted);
  const auto is_forbidden = [&](const Arc& arc) {
    return std::find(verdicts.begin(), verdicts.end(), arc) != verdicts.end() ||
           std::find(rules_.forbidden.begin(), rules_.forbidden.end(), arc) !=
               rules_.forbidden.end();
  };
  const uint32_t main = ComponentOf(NodeId::Start(), "");
  for (size_t k : moves) {
    const NodeId& from = path[k];
    const NodeId& to = path[k + 1];
    const std::string h = graph.CarriedType(from, to);
    const uint32_t a = ComponentOf(from, h), b = ComponentOf(to, h);
    if (a == 0 || b == 0 || a == b) continue;
    bool acted = false;
    if (h.empty() && main != 0) {
      // Every empty-handed move stays in the start's component.
      for (const NodeId* n : {&from, &to}) {
        if (ComponentOf(*n, "") == main) continue;
        const bool fixed = *n == path.front() || (pin && *n == *pin);
        if (!fixed && Exclude(graph, *n)) {
          acted = true;
          ++advice.excluded;
        }
      }
    }
    if (!acted && from.IsCandidate() && to.IsCandidate() && !is_forbidden(Arc{from, to})) {
      rules_.forbidden.push_back({from, to});
      ++advice.forbidden;
      acted = true;
    }
    advice.changed |= acted;
  }
  return advice;
}

SequenceQuery WithRules(SequenceQuery base, const std::vector<Arc>& verdicts,
                        const ConnectivityAdvisor& advisor) {
  base.forbidden = verdicts;
  base.forbidden.insert(base.forbidden.end(), advisor.rules().forbidden.begin(),
                        advisor.rules().forbidden.end());
  base.excluded = advisor.rules().excluded;
  return base;
}

ConnectedChoice ChooseConnected(const PlanContext& ctx, const PickGraph& graph,
                                const PlanInput& input, ConnectivityAdvisor advisor,
                                const SequenceQuery& base, const std::vector<Arc>& verdicts,
                                SequenceChoice current, SequencerStats stats,
                                const std::function<bool(const Arc&)>& covered,
                                const std::atomic<bool>* stop) {
  ConnectedChoice out;
  out.choice = std::move(current);
  const auto finish = [&] {
    out.advisor = std::move(advisor);
    out.stats = std::move(stats);
    return std::move(out);
  };
  for (int c = 0; c < ctx.options.connectivity_rounds && !advisor.off(); ++c) {
    if ((stop && stop->load()) || Clock::now() >= ctx.deadline) return finish();
    const ConnectivityAdvisor::Rules before = advisor.rules();
    if (!advisor.Check(ctx, graph, out.choice.path, base.first, verdicts, covered).changed)
      return finish();
    SequenceChoice again;
    if (!ChooseSequence(ctx, graph, input, WithRules(base, verdicts, advisor), &again, &stats)
             .ok() ||
        (base.held >= 0 && !DropHeldZeroMove(&again.path, base.at))) {
      advisor.Restore(before);
      return finish();
    }
    out.choice = std::move(again);
    out.changed = true;
    ++out.rounds;
  }
  return finish();
}

}  // namespace cellplan::gateway::plan
